"""An inspection mission end to end: structure -> targets -> passes and viewpoints -> cover -> tour -> joined,
re-checked legs.

The default (``mode="video"``) is pile-centred continuous video: the vertical column
passes and deck lanes of :mod:`pierguard.inspection.passes`, with held stills beside
them, chosen together by weighted set cover on flight time per newly seen element (a
still's time is its hold and the detour to it, :data:`STILL_COST_S`), so a still is
flown only where it sees what passes would need much longer for; the ``"stills"``
mode keeps stop-and-shoot viewpoints alone. The passes and stills are
ordered by LKH (:func:`~pierguard.inspection.tour.order_passes`), each pass flown whole.
Consecutive stops are joined by the straight segment where it keeps the clearance and
otherwise by a planner (injected by the caller, so this package needs no network), in
parallel processes. Coverage is scored from the mission itself (:func:`rescore`): the
camera poses every :data:`~pierguard.inspection.passes.SAMPLE_STEP` metres along each
video leg and at each still. Every segment of the result is re-checked exactly; a
mission that fails is never returned.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field

import numpy as np

from pierguard.collision.safemap import SafeMap
from pierguard.errors import PierGuardError
from pierguard.inspection.camera import Camera
from pierguard.inspection.cover import weighted_cover
from pierguard.inspection.passes import Pass, Scorer, offer, still_passes
from pierguard.inspection.report import coverage_report
from pierguard.inspection.spec import (  # noqa: F401  (the defaults are read from here too)
    DEFAULT_COVERAGE,
    DEFAULT_OVERLAP,
    DEFAULT_SPEED,
    DEFAULT_STANDOFF,
    MODES,
    InspectionSpec,
)
from pierguard.inspection.structure import Structure
from pierguard.inspection.targets import Surface
from pierguard.inspection.tour import order_passes, pass_bound, transfer_costs
from pierguard.inspection.viewpoints import candidates
from pierguard.problems.problem import Problem
from pierguard.progress import Progress
from pierguard.world.arrays import open_water, water_top

Joiner = Callable[[Problem], np.ndarray]
"""Plans one segment: a solved path (k, 3) from ``problem.start`` to ``problem.goal``, or raises NoPathError."""
MISSION_KEYS = ("kind", "waypoints", "yaw", "tilt", "capture", "video", "surface", "surface_columns")
"""The mission JSON's own keys, which a report never overwrites."""
PASS_OVERHEAD_S = 6.0
"""s a pass costs besides its length: stopping at its ends, turning to the structure, the transfer's share."""
STILL_STANDOFFS = (0.75, 1.25, 2.0)
"""m from the surface at which held stills are offered."""
CLOSE_STANDOFFS = (0.6, 0.9, 1.4)
"""m: standoffs of the second round of stills, anchored on what the first round and the passes do not see."""
CLOSE_SPREAD = 0.8
"""Sideways jitter of the second round, times the standoff (oblique views past clutter)."""
CLOSE_REPEATS = 3
"""Candidates per standoff and anchor in the second round."""
CLOSE_ROUNDS = 2
"""Rounds of close stills, each anchored on what the rounds before do not see."""
STILL_HOLD_S = 5.0
"""s held at a still: turn, settle, shoot."""
STILL_COST_S = 15.0
"""s a still costs in the cover: its hold and the detour to it (a pass's detour is shared along its length)."""


@dataclass(frozen=True)
class Inspection:
    """A planned inspection.

    Attributes
    ----------
    waypoints : ndarray (k, 3)
        Map metres, from the launch point back to it.
    yaw : ndarray (k,)
        Map yaw (radians from +x, anticlockwise) held from each waypoint on: the pass's or still's along passes and at
        stills, the direction of travel elsewhere.
    tilt : ndarray (k,)
        Camera tilt (radians, up positive) held from each waypoint on.
    capture : ndarray (k,) of bool
        A still at the waypoint (held there).
    video : ndarray (k - 1,) of bool
        Recording on the leg from waypoint ``i`` to ``i + 1`` (a video pass).
    passes : list of Pass
        The passes and stills in the order flown.
    surface : Surface
    seen : ndarray (n,) bool
        Elements the mission's camera poses see (:func:`rescore`).
    reachable : ndarray (n,) bool
        Elements some candidate pose at the clearance sees.
    report : dict
    """

    waypoints: np.ndarray
    yaw: np.ndarray
    tilt: np.ndarray
    capture: np.ndarray
    video: np.ndarray
    passes: list
    surface: Surface
    seen: np.ndarray
    reachable: np.ndarray
    report: dict = field(default_factory=dict)

    def to_document(self) -> dict:
        """The mission JSON ``pierguard inspect`` writes: ``waypoints``, ``yaw``, ``tilt``, ``capture`` and ``video``
        (any tool can re-score it), the targets with their seen flags, and the report."""
        return {"kind": "inspection", "waypoints": np.round(self.waypoints, 6).tolist(),
                "yaw": np.round(self.yaw, 6).tolist(), "tilt": np.round(self.tilt, 6).tolist(),
                "capture": self.capture.tolist(), "video": self.video.tolist(),
                "surface": np.column_stack([np.round(self.surface.centres, 3), self.surface.faces, self.surface.owner,
                                            self.seen]).tolist(),
                "surface_columns": ["x", "y", "z", "face_x", "face_y", "face_z", "owner", "seen"],
                **{k: v for k, v in self.report.items() if k not in MISSION_KEYS}}


def seen_from_poses(safe: SafeMap, surface: Surface, camera: Camera, positions: np.ndarray, yaw: np.ndarray,
                    tilt: np.ndarray) -> np.ndarray:
    """Elements (n,) bool seen from any camera pose (``positions`` (m, 3) map metres, ``yaw`` and ``tilt`` (m,)), e.g.
    the poses a simulated flight recorded."""
    scorer = Scorer(safe, surface, camera)
    seen = np.zeros(len(surface), dtype=bool)
    for position, y, t in zip(np.asarray(positions).reshape(-1, 3), yaw, tilt):
        seen[scorer.sees(position[None], float(y), float(t))[0]] = True
    return seen


def rescore(safe: SafeMap, surface: Surface, camera: Camera, waypoints: np.ndarray, yaw: np.ndarray, tilt: np.ndarray,
            capture: np.ndarray, video: np.ndarray) -> np.ndarray:
    """Elements (n,) bool a mission's camera sees: from each still, and every :data:`SAMPLE_STEP` metres along each
    video leg with the yaw and tilt of the leg's first waypoint."""
    scorer = Scorer(safe, surface, camera)
    seen = np.zeros(len(surface), dtype=bool)
    for i in np.flatnonzero(capture):
        seen[scorer.sees(waypoints[i][None], yaw[i], tilt[i])[0]] = True
    for i in np.flatnonzero(video):
        leg = Pass("column", waypoints[i:i + 2], float(yaw[i]), float(tilt[i]), -9, waypoints[i, :2],
                   np.empty(0, np.int64))
        seen[scorer.sees(leg.samples(), yaw[i], tilt[i])[0]] = True
    return seen


def default_launch(safe: SafeMap) -> np.ndarray:
    """A launch point in open water: in the top free layer at least the clearance below the surface, in the column
    of water open to it (free at the clearance all the way up) nearest the map's origin corner (the map's sides keep
    their clearance: :class:`~pierguard.collision.safemap.SafeMap`).

    Raises
    ------
    PierGuardError
        When the map has no such water.
    """
    grid = safe.grid
    free = ~safe.blocked
    centres = grid.index_to_world(np.indices(grid.shape[:2] + (1,)).reshape(3, -1).T)
    heights = grid.origin[2] + grid.resolution * (np.arange(grid.shape[2]) + 0.5)
    top = water_top(free, heights, grid.surface_z - safe.clearance, 2 * grid.resolution + safe.clearance)
    if top < 0:
        raise PierGuardError("the map has no free water just under its surface for a launch point; give --launch X Y Z")
    columns = open_water(free, top)[:, :, top].reshape(-1)
    if not columns.any():
        raise PierGuardError("the map has no water open to the surface for a launch point; give --launch X Y Z")
    cells = np.flatnonzero(columns)
    lo = grid.bounds[0]
    nearest = cells[np.argmin(np.sum((centres[cells, :2] - lo[:2]) ** 2, axis=1))]
    return np.r_[centres[nearest, :2], heights[top]]


DECIMALS = 6
"""Decimals (micrometres) a mission's coordinates are written with; every check runs on the written values."""
ROUNDING = 0.015
"""m: how far an autopilot may move a waypoint when it stores it (ArduPilot keeps latitude and longitude in 1e-7
degrees, about 1.1 cm, and altitude in centimetres); every leg is kept free under such a shift."""


def _as_written(safe: SafeMap, path: np.ndarray, problem: Problem) -> np.ndarray:
    """``path`` rounded as it is written, re-checked, and kept free under the autopilot's :data:`ROUNDING`; where it is
    not, the grid path (voxel centres, far from every voxel face) instead.

    Raises
    ------
    PierGuardError
        When neither keeps the clearance once rounded.
    """
    for candidate in (path, problem.grid_path().path, problem.grid_path(shortcut_path=False).path):
        rounded = np.round(candidate, DECIMALS)
        rounded[0], rounded[-1] = problem.start, problem.goal
        if safe.robust_path_free(rounded, ROUNDING):
            return rounded
    raise PierGuardError(f"no path between tour stops {problem.start.round(2)} and {problem.goal.round(2)} keeps the "
                         "clearance once written to the micrometre")


def join_segments(safe: SafeMap, stops: np.ndarray, join: Joiner, jobs: int | None,
                  progress: Progress | None = None) -> list[np.ndarray]:
    """Paths (list of (k, 3)) between consecutive ``stops``: straight where free, else ``join`` (in processes), each
    as it is written (:data:`DECIMALS`) and re-checked."""
    if progress is not None:
        progress("segments", 0, len(stops) - 1)
    stops = np.round(stops, DECIMALS)
    straight = [safe.robust_path_free(np.array([a, b]), ROUNDING) for a, b in zip(stops[:-1], stops[1:])]
    paths: list[np.ndarray | None] = [np.array([a, b]) if ok else None for a, b, ok in zip(stops[:-1], stops[1:], straight)]
    todo = [i for i, p in enumerate(paths) if p is None]
    problems = [Problem.on(safe, stops[i], stops[i + 1]) for i in todo]
    if problems:
        workers = 1 if jobs == 1 or len(problems) < 4 else jobs
        if workers == 1:
            results = map(join, problems)
        else:
            pool = ProcessPoolExecutor(max_workers=workers)
            results = pool.map(join, problems, chunksize=max(1, len(problems) // (4 * (workers or 2))))
        try:
            for done, (i, path) in enumerate(zip(todo, results), start=1):
                paths[i] = _as_written(safe, np.asarray(path, dtype=np.float64), problems[done - 1])
                if progress is not None:
                    progress("segments", done, len(todo))
        finally:
            if workers != 1:
                pool.shutdown(cancel_futures=True)
    return paths  # type: ignore[return-value]


def _route(passes: list[Pass], order: list[int], owner: list[tuple[int, int]], points: np.ndarray):
    """The stops in tour order and, for each, its pass (or -1 for the launch) and end index."""
    stops, which = [], []
    for node in order + [order[0]]:
        stops.append(points[node])
        which.append(owner[node])
    return np.array(stops), which


def _assemble(paths: list[np.ndarray], which: list[tuple[int, int]], passes: list[Pass]):
    """Waypoints (k, 3), yaw (k,), tilt (k,), capture (k,), video (k - 1,) from the legs between consecutive stops."""
    waypoints, yaw, tilt, capture, video = [paths[0][:1]], [0.0], [0.0], [False], []
    for k, path in enumerate(paths):
        here, there = which[k], which[k + 1]
        inner = path[1:]
        same = here[0] >= 0 and here[0] == there[0]  # flying a pass from one end to the other
        if same:
            p = passes[here[0]]
            yaw[-1], tilt[-1] = p.yaw, p.tilt
            waypoints.append(inner)
            yaw.append(p.yaw)
            tilt.append(p.tilt)
            capture.append(False)
            video.append(True)
            continue
        travel = np.diff(path, axis=0)
        heading = np.arctan2(travel[:, 1], travel[:, 0])
        nxt = passes[there[0]] if there[0] >= 0 else None
        waypoints.append(inner)
        yaw.extend(list(heading[:-1]) + [nxt.yaw if nxt is not None else heading[-1]])
        tilt.extend([tilt[-1]] * (len(inner) - 1) + [nxt.tilt if nxt is not None else 0.0])
        capture.extend([False] * (len(inner) - 1) + [nxt is not None and nxt.kind == "still"])
        video.extend([False] * len(inner))
    return (np.vstack(waypoints), np.asarray(yaw), np.asarray(tilt), np.asarray(capture, dtype=bool),
            np.asarray(video, dtype=bool))


def _cover(candidates: list[Pass], universe: int, coverage: float, speed: float) -> list[Pass]:
    """Passes and stills chosen by time per newly seen element (:func:`~pierguard.inspection.cover.weighted_cover`)
    until they see ``coverage`` of what all of them can see, then any whose every element another chosen one sees
    dropped (the latest chosen first)."""
    costs = np.array([p.length / speed + (PASS_OVERHEAD_S if p.kind != "still" else STILL_COST_S) for p in candidates])
    picked = weighted_cover([p.sees for p in candidates], costs, universe, coverage)
    counts = np.zeros(universe, dtype=np.int64)
    for i in picked:
        counts[candidates[i].sees] += 1
    kept = []
    for i in reversed(picked):
        if np.all(counts[candidates[i].sees] > 1):
            counts[candidates[i].sees] -= 1
        else:
            kept.append(i)
    return [candidates[i] for i in sorted(kept)]


@dataclass(frozen=True)
class _Scene:
    """What every stage of one inspection looks at: the map, the targets, the camera, the piles and the water
    reachable from the launch point."""

    safe: SafeMap
    surface: Surface
    camera: Camera
    structure: Structure | None
    reach: np.ndarray


def _offered(scene: _Scene, spec: InspectionSpec, rng: np.random.Generator,
             progress: Progress | None) -> tuple[list[Pass], np.ndarray]:
    """The passes and stills the cover chooses from (video passes first), and the elements (n,) bool any candidate
    had in its frustum.

    After the first round of stills, more rounds are anchored on what nothing sees yet: closer, more oblique,
    several tries each.
    """
    safe, surface, camera, reach = scene.safe, scene.surface, scene.camera, scene.reach
    offered: list[Pass] = []
    framed = np.zeros(len(surface), dtype=bool)
    if spec.mode == "video" and scene.structure is not None:
        offered, frames = offer(safe, scene.structure, surface, camera, reach, spec.standoff, spec.overlap, progress)
        framed[frames] = True
    views = candidates(safe, surface, camera, reach, rng, STILL_STANDOFFS, progress)
    framed |= views.in_frustum
    stills = still_passes(views.positions, views.yaw, views.tilt, views.sees)
    seen_so_far = np.zeros(len(surface), dtype=bool)
    for p in offered + stills:
        seen_so_far[p.sees] = True
    for _ in range(CLOSE_ROUNDS):
        if not np.any(~seen_so_far):
            break
        more = candidates(safe, surface, camera, reach, rng, CLOSE_STANDOFFS, progress, among=np.flatnonzero(~seen_so_far),
                          spread=CLOSE_SPREAD, repeats=CLOSE_REPEATS)
        framed |= more.in_frustum
        found = still_passes(more.positions, more.yaw, more.tilt, more.sees)
        for p in found:
            seen_so_far[p.sees] = True
        stills += found
    if not offered + stills:
        raise PierGuardError("no pass or viewpoint keeps the clearance near the targets; lower --clearance or move "
                             "the targets")
    return offered + stills, framed


def _tour(safe: SafeMap, launch: np.ndarray, chosen: list[Pass], join: Joiner, jobs: int | None,
          progress: Progress | None):
    """The chosen passes ordered from and back to ``launch`` and joined: ``(waypoints, yaw, tilt, capture, video)``
    as :func:`_assemble` gives them, and each stop's pass and end (:func:`_route`)."""
    if progress is not None:
        progress("tour costs", 0, 1)
    points, owner, pairs = [launch], [(-1, 0)], []
    for index, p in enumerate(chosen):
        first = len(points)
        for end, point in enumerate(p.ends):
            points.append(point)
            owner.append((index, end))
        if len(p.ends) == 2:
            pairs.append((first, first + 1))
    points = np.array(points)
    tour_costs = transfer_costs(safe, points)
    order = order_passes(tour_costs, pairs, 0)
    if progress is not None:
        progress("tour costs", 1, 1)
    stops, which = _route(chosen, order, owner, points)
    paths = join_segments(safe, stops, join, jobs, progress)
    return _assemble(paths, which, chosen), which


def _report(scene: _Scene, spec: InspectionSpec, launch: np.ndarray, offered: list[Pass], chosen: list[Pass],
            mission: tuple, coverage: tuple[np.ndarray, np.ndarray, np.ndarray]) -> dict:
    """The inspection's figures: coverage (``(seen, reachable, framed)``, each (n,) bool), counts, lengths against the
    tour's lower bound, the flight time."""
    surface, speed = scene.surface, spec.speed
    waypoints, yaw, tilt, capture, video = mission
    seen, reachable, framed = coverage
    legs = np.linalg.norm(np.diff(waypoints, axis=0), axis=1)
    length = float(legs.sum())
    bound = pass_bound([launch[None]] + [p.ends for p in chosen], np.array([0.0] + [p.length for p in chosen]))
    passes = sum(p.kind != "still" for p in chosen)
    return {
        "mode": spec.mode,
        "coverage": coverage_report(surface, scene.structure, seen, reachable),
        "targets": len(surface),
        "target_area_m2": round(len(surface) * surface.area, 3),
        "seen": int(seen.sum()),
        "reachable": int(reachable.sum()),
        "unseen_occluded": int(np.count_nonzero(~reachable & framed)),
        "unseen_out_of_reach": int(np.count_nonzero(~reachable & ~framed)),
        "candidates": len(offered),
        "passes": passes,
        "stills": int(capture.sum()),
        "waypoint_count": len(waypoints),
        "video_m": round(float(legs[video].sum()), 3),
        "video_min": round(float(legs[video].sum()) / speed / 60.0, 2),
        "length_m": round(length, 3),
        "lower_bound_m": round(bound, 3),
        "length_over_bound": round(length / max(bound, 1e-9), 4),
        "flight_time_estimate_min": round((length / speed + PASS_OVERHEAD_S * passes
                                           + STILL_HOLD_S * int(capture.sum())) / 60.0, 2),
        "speed": speed,
        "standoff_m": spec.standoff,
        "overlap": spec.overlap,
        "clearance": scene.safe.clearance,
        "camera": scene.camera.__dict__,
    }


def plan_inspection(safe: SafeMap, surface: Surface, *, camera: Camera, launch: np.ndarray, join: Joiner,
                    structure: Structure | None = None, spec: InspectionSpec = InspectionSpec(), rng=0,
                    jobs: int | None = None, progress: Progress | None = None, **options) -> Inspection:
    """Plan an inspection of ``surface`` from and back to ``launch`` (see the module notes).

    ``structure`` (:func:`~pierguard.inspection.structure.find_structure`) is needed for video passes and the
    per-pile report. ``options`` are fields of ``spec`` given one by one (``mode="stills"``, ``coverage=0.9``);
    they replace the spec's.
    """
    began = time.perf_counter()
    spec = dataclasses.replace(spec, **options)
    spec.check(camera, safe.clearance)
    rng = np.random.default_rng(rng)
    launch = np.round(np.asarray(launch, dtype=np.float64), DECIMALS)
    Problem.on(safe, launch, launch).validate()
    if progress is not None:
        progress("free water", 0, 1)
    scene = _Scene(safe, surface, camera, structure, safe.component(launch))
    offered, framed = _offered(scene, spec, rng, progress)
    if progress is not None:
        progress("cover", 0, 1)
    chosen = _cover(offered, len(surface), spec.coverage, spec.speed)
    reachable = np.zeros(len(surface), dtype=bool)
    for p in offered:
        reachable[p.sees] = True
    mission, which = _tour(safe, launch, chosen, join, jobs, progress)
    waypoints, yaw, tilt, capture, video = mission
    if progress is not None:
        progress("re-check and score", 0, 1)
    if not safe.path_free(waypoints):
        raise PierGuardError("the inspection tour failed the exact collision re-check; it is not returned")
    seen = rescore(safe, surface, camera, waypoints, yaw, tilt, capture, video)
    flown_order = [chosen[w[0]] for k, w in enumerate(which) if w[0] >= 0 and (k == 0 or which[k - 1][0] != w[0])]
    report = _report(scene, spec, launch, offered, chosen, mission, (seen, reachable, framed))
    report["planning_s"] = round(time.perf_counter() - began, 2)
    return Inspection(waypoints, yaw, tilt, capture, video, flown_order, surface, seen, reachable, report)


def grid_join(problem: Problem) -> np.ndarray:
    """A segment by grid A* with shortcutting (exactly re-checked), for tests and as a planner-free joiner."""
    return problem.grid_path().path
