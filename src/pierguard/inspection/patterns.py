"""Inspection patterns: the paper's figure-eight around two piles (Sec. V, Kwun Tong pier) and a lawnmower along a
row of piles at several depths, flown as continuous video, checked collision-free and scored like any mission.

:data:`PATTERNS` registers them beside ``coverage`` (:func:`~pierguard.inspection.survey.plan_inspection`), each
with one calling convention, so ``pierguard inspect --pattern`` asks the registry and nothing else.

Piles are those :func:`~pierguard.inspection.structure.find_structure` finds, numbered
by x then y (``pierguard inspect --list-piles`` lists them with the room around each).
Each loop keeps ``standoff`` metres from the pile's footprint (its :attr:`~pierguard.inspection.structure.Pile.reach`
plus the standoff from its centre). Depths are metres below the water surface.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from pierguard.collision.safemap import SafeMap
from pierguard.errors import PierGuardError
from pierguard.inspection.camera import Camera
from pierguard.inspection.report import coverage_report
from pierguard.inspection.structure import Pile, Structure
from pierguard.inspection.survey import DECIMALS, Inspection, Joiner, join_segments, plan_inspection, rescore
from pierguard.inspection.targets import Surface
from pierguard.registry import Registry

ARC_STEP = np.radians(15.0)
"""Angle between waypoints on a loop around a pile."""


def _two(structure: Structure, piles: tuple[int, int], camera: Camera) -> tuple[Pile, Pile]:
    known = structure.piles
    if len(known) < 2:
        raise PierGuardError("the map has fewer than two piles for this pattern")
    bad = [p for p in piles if not 0 <= p < len(known)]
    if bad or piles[0] == piles[1]:
        raise PierGuardError(f"--piles takes two different pile numbers from 0 to {len(known) - 1} (see --list-piles), "
                             f"got {piles[0]} and {piles[1]}")
    p, q = known[piles[0]], known[piles[1]]
    gap = float(np.linalg.norm(q.centre - p.centre)) - p.reach - q.reach
    if gap > 2 * camera.max_range:
        raise PierGuardError(f"piles {p.number} and {q.number} stand {gap:.1f} m apart, more than twice the camera's "
                             f"{camera.max_range:g} m range: a pattern between them sees neither on the way; "
                             "choose neighbouring piles (see --list-piles)")
    return p, q


def _heights(safe: SafeMap, depths, default: list[float]) -> list[float]:
    """Map z of each depth (metres below the surface), refused where it lies outside the water at the clearance."""
    grid = safe.grid
    lo = grid.bounds[0][2] + safe.clearance
    hi = grid.surface_z - safe.clearance
    chosen = list(depths) if depths else default
    heights = []
    for depth in chosen:
        z = grid.surface_z - float(depth)
        if not (np.isfinite(z) and lo < z < hi):
            raise PierGuardError(f"--depth {depth:g} m lies outside the water the clearance leaves: "
                                 f"{safe.clearance:g}..{grid.surface_z - lo:g} m below the surface")
        heights.append(z)
    return heights


def _mid_depths(safe: SafeMap, piles: tuple[Pile, Pile], levels: int) -> list[float]:
    """Depths (m below the surface) spreading ``levels`` passes over the shared span of two piles' shafts."""
    bottom = max(p.bottom for p in piles) + safe.clearance
    top = min(p.top for p in piles) - safe.clearance
    return [safe.grid.surface_z - z for z in np.linspace(bottom, top, levels + 2)[1:-1]]


def _finish(safe: SafeMap, surface: Surface, structure: Structure, camera: Camera, launch: np.ndarray, join: Joiner,
            loop: np.ndarray, facing: np.ndarray, jobs, name: str, began: float) -> Inspection:
    """Join launch -> the pattern's loop -> launch, check, and score it from its video legs."""
    loop, launch = np.round(loop, DECIMALS), np.round(launch, DECIMALS)  # as the mission writes them
    blocked = ~safe.points_free(loop)
    if blocked.any():
        where = ", ".join(f"{v:.2f}" for v in loop[np.flatnonzero(blocked)[0]])
        raise PierGuardError(f"the {name} reaches ({where}) m, within the {safe.clearance:g} m clearance of an obstacle; "
                             "change --standoff or --depth (--list-piles gives the room around each pile)")
    bad = np.flatnonzero(~safe.segments_free(loop[:-1], loop[1:]))
    if len(bad):
        raise PierGuardError(f"the {name} is not collision-free at {safe.clearance:g} m between its waypoints {bad[0]} "
                             f"and {bad[0] + 1}; change --standoff or --depth")
    ins = join_segments(safe, np.array([launch, loop[0]]), join, jobs)[0]
    out = join_segments(safe, np.array([loop[-1], launch]), join, jobs)[0]
    waypoints = np.vstack([ins, loop[1:], out[1:]])
    n_in = len(ins)
    travel = np.diff(waypoints, axis=0)
    heading = np.r_[np.arctan2(travel[:, 1], travel[:, 0]), 0.0]
    yaw = heading.copy()
    yaw[n_in - 1:n_in - 1 + len(loop)] = facing
    tilt = np.zeros(len(waypoints))
    video = np.zeros(len(waypoints) - 1, dtype=bool)
    video[n_in - 1:n_in - 2 + len(loop)] = True
    capture = np.zeros(len(waypoints), dtype=bool)
    if not safe.path_free(waypoints):
        raise PierGuardError(f"the {name} mission failed the exact collision re-check; it is not returned")
    seen = rescore(safe, surface, camera, waypoints, yaw, tilt, capture, video)
    legs = np.linalg.norm(travel, axis=1)
    report = {"mode": name, "coverage": coverage_report(surface, structure, seen, seen), "targets": len(surface),
              "seen": int(seen.sum()), "passes": 1, "stills": 0, "waypoint_count": len(waypoints),
              "video_m": round(float(legs[video].sum()), 3), "length_m": round(float(legs.sum()), 3),
              "clearance": safe.clearance, "camera": camera.__dict__,
              "planning_s": round(time.perf_counter() - began, 2)}
    return Inspection(waypoints, yaw, tilt, capture, video, [], surface, seen, seen.copy(), report)


def _arc(centre: np.ndarray, radius: float, start: float, sweep: float, z: float) -> tuple[np.ndarray, np.ndarray]:
    """Points (m, 3) on a horizontal arc from angle ``start`` through ``sweep`` (signed), both ends, and the yaw (m,)
    facing the centre from each."""
    count = max(2, int(np.ceil(abs(sweep) / ARC_STEP)) + 1)
    angles = start + np.linspace(0.0, sweep, count)
    points = np.column_stack([centre[0] + radius * np.cos(angles), centre[1] + radius * np.sin(angles),
                              np.full(count, z)])
    return points, angles + np.pi


def figure_eight(safe: SafeMap, surface: Surface, structure: Structure, piles: tuple[int, int], *, camera: Camera,
                 launch: np.ndarray, join: Joiner, standoff: float, depths=None, jobs=None) -> Inspection:
    """One continuous eight at each depth: around pile P clockwise, across between the piles along an inner tangent,
    around pile Q anticlockwise and back across along the other, crossing itself between them; the camera faces the
    pile it circles and records throughout."""
    began = time.perf_counter()
    p, q = _two(structure, piles, camera)
    rp, rq = p.reach + standoff, q.reach + standoff
    span = float(np.linalg.norm(q.centre - p.centre))
    if span <= rp + rq:
        raise PierGuardError(f"piles {p.number} and {q.number} are {span:.2f} m apart: loops {standoff:g} m off them "
                             f"overlap (they need more than {rp + rq:.2f} m); lower --standoff or choose other piles")
    axis = float(np.arctan2(*(q.centre - p.centre)[::-1]))
    # The inner tangents cross at X, dividing PQ as rp : rq; they touch the loop around P at axis -+ alpha and the
    # loop around Q at axis + pi +- beta (angles from each centre, axis pointing from P to Q).
    alpha = float(np.arccos(rp / (span * rp / (rp + rq))))
    beta = float(np.arccos(rq / (span * rq / (rp + rq))))
    loop, facing = [], []
    for z in _heights(safe, depths, _mid_depths(safe, (p, q), 1)):
        around_p, face_p = _arc(p.centre, rp, axis - alpha, -(2 * np.pi - 2 * alpha), z)  # clockwise, the long way
        around_q, face_q = _arc(q.centre, rq, axis + np.pi + beta, 2 * np.pi - 2 * beta, z)  # anticlockwise
        loop += [around_p, around_q, around_p[:1]]
        facing += [face_p, face_q, face_p[:1]]
    return _finish(safe, surface, structure, camera, np.asarray(launch, float), join, np.vstack(loop),
                   np.concatenate(facing), jobs, "figure-eight", began)


def lawnmower(safe: SafeMap, surface: Surface, structure: Structure, piles: tuple[int, int], *, camera: Camera,
              launch: np.ndarray, join: Joiner, standoff: float, depths=None, jobs=None) -> Inspection:
    """Back and forth along the row from pile P to pile Q, ``standoff`` beside their surfaces, one pass per depth
    (alternating direction); the camera faces the row and records along each pass."""
    began = time.perf_counter()
    p, q = _two(structure, piles, camera)
    direction = (q.centre - p.centre) / np.linalg.norm(q.centre - p.centre)
    side = np.array([-direction[1], direction[0]])
    offset = max(p.reach, q.reach) + standoff
    a = p.centre - direction * (p.reach + standoff) + side * offset
    b = q.centre + direction * (q.reach + standoff) + side * offset
    facing = float(np.arctan2(-side[1], -side[0]))
    rows = []
    for level, z in enumerate(_heights(safe, depths, _mid_depths(safe, (p, q), 3))):
        ends = (a, b) if level % 2 == 0 else (b, a)
        rows += [np.r_[ends[0], z], np.r_[ends[1], z]]
    loop = np.array(rows)
    return _finish(safe, surface, structure, camera, np.asarray(launch, float), join, loop,
                   np.full(len(loop), facing), jobs, "lawnmower", began)


@dataclass(frozen=True)
class PatternSpec:
    """A named inspection pattern.

    ``build(safe, surface, structure, *, camera, launch, join, piles, standoff, depths, jobs, **options) ->
    Inspection``: every pattern takes the same keywords (``options`` holds the coverage planner's ``mode``,
    ``coverage``, ``overlap``, ``speed``, ``rng`` and ``progress``) and ignores those it does not use;
    ``needs_piles`` says whether it needs ``piles`` (two pile numbers).
    """

    name: str
    description: str
    build: Callable[..., Inspection]
    needs_piles: bool = False


def _coverage(safe: SafeMap, surface: Surface, structure: Structure, *, piles=None, depths=None,
              **options) -> Inspection:
    return plan_inspection(safe, surface, structure=structure, **options)


def _between_piles(pattern: Callable[..., Inspection]) -> Callable[..., Inspection]:
    """``pattern`` (:func:`figure_eight`, :func:`lawnmower`) under the registry's calling convention."""

    def build(safe: SafeMap, surface: Surface, structure: Structure, *, piles: tuple[int, int], camera: Camera,
              launch: np.ndarray, join: Joiner, standoff: float, depths=None, jobs=None, **_) -> Inspection:
        return pattern(safe, surface, structure, piles, camera=camera, launch=launch, join=join, standoff=standoff,
                       depths=depths, jobs=jobs)

    return build


PATTERNS: Registry[PatternSpec] = Registry("inspection pattern", (
    PatternSpec("coverage", "video passes around every pile and under the deck, stills where passes cannot see",
                _coverage),
    PatternSpec("figure-eight", "one continuous eight around two piles at each depth, the camera on the pile it "
                "circles", _between_piles(figure_eight), needs_piles=True),
    PatternSpec("lawnmower", "back and forth along a pile row, one pass per depth", _between_piles(lawnmower),
                needs_piles=True),
))
"""The pattern registry: name -> :class:`PatternSpec`, listed by ``pierguard inspect --help`` and ``pierguard list``."""
