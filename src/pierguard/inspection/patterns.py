"""Inspection patterns: the paper's figure-eight around two piles (Sec. V, Kwun Tong pier) and a lawnmower along a
row of piles at several depths, each checked collision-free and scored with the coverage model.

Piles are the map's structure components (see :mod:`pierguard.inspection.targets`) that
do not belong to the deck, numbered by x then y; each has a centre and an equivalent
radius (from its mean horizontal cross-section, ``sqrt(area / pi)``).
"""

from __future__ import annotations

import time

import numpy as np

from pierguard.collision.safemap import SafeMap
from pierguard.errors import PierGuardError
from pierguard.inspection.camera import Camera, seen
from pierguard.inspection.structure import find_structure
from pierguard.inspection.survey import Inspection, Joiner, join_segments, stitch
from pierguard.inspection.targets import Surface
from pierguard.world.grid import OccupancyGrid

POINTS_PER_LOOP = 24
"""Waypoints on each loop around a pile."""


def pile_list(grid: OccupancyGrid) -> np.ndarray:
    """Piles (m, 3): centre x, y and equivalent radius in metres, numbered by x then y
    (:func:`~pierguard.inspection.structure.find_structure`)."""
    piles = find_structure(grid).piles
    return np.array([(p.centre[0], p.centre[1], p.radius) for p in piles]).reshape(-1, 3)


def _two(grid: OccupancyGrid, piles: tuple[int, int]) -> np.ndarray:
    known = pile_list(grid)
    if len(known) < 2:
        raise PierGuardError("the map has fewer than two piles for this pattern")
    bad = [p for p in piles if not 0 <= p < len(known)]
    if bad or piles[0] == piles[1]:
        raise PierGuardError(f"--piles takes two different pile numbers from 0 to {len(known) - 1} (see --list-piles)")
    return known[list(piles)]


def _depths(grid: OccupancyGrid, depths, levels: int) -> list[float]:
    lo, hi = grid.bounds
    if depths:
        for z in depths:
            if not lo[2] < z < min(hi[2], grid.surface_z):
                raise PierGuardError(f"--depth {z:g} lies outside the water column {lo[2]:g}..{min(hi[2], grid.surface_z):g} m")
        return list(depths)
    top = min(hi[2], grid.surface_z)
    return list(np.linspace(lo[2], top, levels + 2)[1:-1])


def _finish(grid, surface, camera, clearance, launch, join, passes, jobs, name, began) -> Inspection:
    """Join launch -> passes -> launch, check, score coverage from every pass waypoint."""
    checker = SafeMap(grid, clearance)
    points = np.vstack([p[0] for p in passes])
    blocked = ~checker.points_free(points)
    if blocked.any():
        where = ", ".join(f"{v:.2f}" for v in points[np.flatnonzero(blocked)[0]])
        raise PierGuardError(f"the {name} pass reaches ({where}) m, within the {clearance:g} m clearance of an obstacle; "
                             "change --standoff or --depth")
    stops = np.vstack([launch[None], points, launch[None]])
    inner_free = checker.segments_free(points[:-1], points[1:])
    # Pass segments must be straight and free; only the legs between passes may be planned.
    breaks = np.cumsum([len(p[0]) for p in passes])[:-1] - 1
    bad = np.flatnonzero(~inner_free & ~np.isin(np.arange(len(inner_free)), breaks))
    if len(bad):
        raise PierGuardError(f"the {name} pass is not collision-free at {clearance:g} m between its waypoints {bad[0]} and "
                             f"{bad[0] + 1}; change --standoff or --depth")
    paths = join_segments(grid, stops, clearance, join, jobs)
    yaw_pass = np.concatenate([p[1] for p in passes])
    stop_yaw = np.r_[0.0, yaw_pass, 0.0]
    waypoints, yaw, tilt, capture = stitch(paths, stop_yaw, np.zeros(len(stops)), np.r_[False, np.ones(len(points), bool), False])
    if not checker.path_free(waypoints):
        raise PierGuardError(f"the {name} mission failed the exact collision re-check; it is not returned")
    sight = SafeMap(grid, 0.0)
    seen_any = np.zeros(len(surface), dtype=bool)
    for position, heading in zip(points, yaw_pass):
        seen_any |= seen(camera, sight, position, heading, 0.0, surface.centres, surface.normals, surface.faces,
                         grid.resolution)
    near = np.zeros(len(surface), dtype=bool)
    for position in points:
        near |= np.linalg.norm(surface.centres - position, axis=1) <= camera.max_range
    report = {"targets": len(surface), "target_area_m2": round(len(surface) * surface.area, 3),
              "coverable": int(near.sum()), "seen": int(seen_any.sum()),
              "coverage_of_coverable": round(float(seen_any.sum() / max(near.sum(), 1)), 5),
              "coverage_of_targets": round(float(seen_any.sum() / len(surface)), 5),
              "unseen_occluded": 0, "unseen_out_of_reach": int(np.count_nonzero(~near)),
              "viewpoints": int(len(points)), "length_m": round(float(np.sum(np.linalg.norm(np.diff(waypoints, axis=0), axis=1))), 3),
              "clearance": clearance, "camera": camera.__dict__, "planning_s": round(time.perf_counter() - began, 2)}
    return Inspection(waypoints, yaw, tilt, capture, points, surface, seen_any, report)


def figure_eight(grid: OccupancyGrid, surface: Surface, piles: tuple[int, int], *, camera: Camera, clearance: float,
                 launch: np.ndarray, join: Joiner, standoff: float, depths=None, jobs=None) -> Inspection:
    """Loop around pile P clockwise and pile Q anticlockwise at ``standoff`` from their surfaces, crossing between
    them, at each depth; the camera faces the pile it circles."""
    began = time.perf_counter()
    (xp, yp, rp), (xq, yq, rq) = _two(grid, piles)
    passes = []
    axis = np.arctan2(yq - yp, xq - xp)
    for z in _depths(grid, depths, 1):
        for (x, y, r), sense, start in (((xp, yp, rp), -1.0, axis), ((xq, yq, rq), 1.0, axis + np.pi)):
            angles = start + sense * np.linspace(0.0, 2 * np.pi, POINTS_PER_LOOP, endpoint=False)
            radius = r + standoff
            ring = np.column_stack([x + radius * np.cos(angles), y + radius * np.sin(angles), np.full(len(angles), z)])
            facing = angles + np.pi  # towards the pile centre
            passes.append((ring, facing))
    return _finish(grid, surface, camera, clearance, np.asarray(launch, float), join, passes, jobs, "figure-eight", began)


def lawnmower(grid: OccupancyGrid, surface: Surface, piles: tuple[int, int], *, camera: Camera, clearance: float,
              launch: np.ndarray, join: Joiner, standoff: float, depths=None, jobs=None) -> Inspection:
    """Back and forth along the row from pile P to pile Q, ``standoff`` beside their surfaces, one pass per depth
    (alternating direction); the camera faces the row."""
    began = time.perf_counter()
    (xp, yp, rp), (xq, yq, rq) = _two(grid, piles)
    direction = np.array([xq - xp, yq - yp]) / np.hypot(xq - xp, yq - yp)
    side = np.array([-direction[1], direction[0]])
    offset = max(rp, rq) + standoff
    a = np.array([xp, yp]) - direction * (rp + standoff) + side * offset
    b = np.array([xq, yq]) + direction * (rq + standoff) + side * offset
    count = max(2, int(np.ceil(np.linalg.norm(b - a) / 1.0)) + 1)
    line = np.linspace(a, b, count)
    facing = np.arctan2(-side[1], -side[0])
    passes = []
    for level, z in enumerate(_depths(grid, depths, 3)):
        xy = line if level % 2 == 0 else line[::-1]
        passes.append((np.column_stack([xy, np.full(len(xy), z)]), np.full(len(xy), facing)))
    return _finish(grid, surface, camera, clearance, np.asarray(launch, float), join, passes, jobs, "lawnmower", began)


PATTERNS = {"figure-eight": figure_eight, "lawnmower": lawnmower}
"""The pattern registry: name -> builder, listed by ``pierguard inspect --help``."""
