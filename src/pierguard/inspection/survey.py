"""An inspection mission end to end: targets -> viewpoints -> set cover -> tour -> joined, re-checked segments.

Consecutive tour stops are joined by the straight segment where it keeps the clearance
and otherwise by a planner (by default the shipped PierGuard recipe, injected by the
caller so this package needs no network), the planned segments in parallel processes.
Every segment of the result is re-checked exactly; a mission that fails is never
returned.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field

import numpy as np

from pierguard.collision.safemap import SafeMap
from pierguard.errors import PierGuardError
from pierguard.inspection.camera import Camera
from pierguard.inspection.cover import greedy_cover
from pierguard.inspection.targets import Surface
from pierguard.inspection.tour import lkh, nearest_neighbour, one_tree_bound, path_costs, tour_length, two_opt
from pierguard.inspection.viewpoints import DEFAULT_STANDOFFS, candidates
from pierguard.problems.problem import Problem
from pierguard.progress import Progress
from pierguard.world.arrays import open_water, water_top
from pierguard.world.grid import OccupancyGrid

Joiner = Callable[[Problem], np.ndarray]
"""Plans one segment: a solved path (k, 3) from ``problem.start`` to ``problem.goal``, or raises NoPathError."""


@dataclass(frozen=True)
class Inspection:
    """A planned inspection.

    Attributes
    ----------
    waypoints : ndarray (k, 3)
        Map metres, from the launch point back to it.
    yaw : ndarray (k,)
        Map yaw (radians from +x, anticlockwise): the viewpoint's at viewpoints, the direction of travel elsewhere.
    tilt : ndarray (k,)
        Camera tilt (radians, up positive) to hold from each waypoint on.
    capture : ndarray (k,) of bool
        Whether to take a picture at the waypoint.
    report : dict
        Coverage, tour and timing figures.
    """

    waypoints: np.ndarray
    yaw: np.ndarray
    tilt: np.ndarray
    capture: np.ndarray
    viewpoints: np.ndarray
    surface: Surface
    seen: np.ndarray
    report: dict = field(default_factory=dict)

    def to_document(self) -> dict:
        """The mission JSON ``pierguard inspect`` writes (``waypoints`` and ``yaw`` are what ``simulate`` reads)."""
        return {"kind": "inspection", "waypoints": np.round(self.waypoints, 6).tolist(),
                "yaw": np.round(self.yaw, 6).tolist(), "tilt": np.round(self.tilt, 6).tolist(),
                "capture": self.capture.tolist(), "viewpoints": np.round(self.viewpoints, 6).tolist(),
                "surface": np.column_stack([np.round(self.surface.centres, 3), self.seen]).tolist(), **self.report}


def stitch(paths: list[np.ndarray], stop_yaw: np.ndarray, stop_tilt: np.ndarray, seen_at: np.ndarray):
    """One mission from the paths (each (m, 3)) between consecutive stops ``0..n``.

    Path ``k`` ends at stop ``k + 1``. A stop where ``seen_at`` is set gets its own yaw and
    tilt and a capture; every other waypoint faces the direction of travel and keeps the
    camera tilt of the stop before it. Returns waypoints (k, 3), yaw (k,), tilt (k,) and
    capture (k,) bool.
    """
    waypoints, yaw, tilt, capture = [paths[0][:1]], [0.0], [0.0], [False]
    for k, path in enumerate(paths):
        inner = path[1:]
        travel = np.diff(path, axis=0)
        heading = np.arctan2(travel[:, 1], travel[:, 0])
        stop = seen_at[k + 1]
        waypoints.append(inner)
        yaw.extend(list(heading[:-1]) + [stop_yaw[k + 1] if stop else heading[-1]])
        tilt.extend([stop_tilt[k]] * (len(inner) - 1) + [stop_tilt[k + 1] if stop else 0.0])
        capture.extend([False] * (len(inner) - 1) + [bool(stop)])
    return np.vstack(waypoints), np.asarray(yaw), np.asarray(tilt), np.asarray(capture, dtype=bool)


def default_launch(grid: OccupancyGrid, clearance: float) -> np.ndarray:
    """A launch point in open water: in the top free layer at least the clearance below the surface, in the column
    of water open to it (free at the clearance all the way up) nearest the map's origin corner, and at least the
    clearance inside the map's sides.

    Raises
    ------
    PierGuardError
        When the map has no such water.
    """
    checker = SafeMap(grid, clearance)
    free = ~checker.inflated.occupancy
    centres = grid.index_to_world(np.indices(grid.shape[:2] + (1,)).reshape(3, -1).T)
    heights = grid.origin[2] + grid.resolution * (np.arange(grid.shape[2]) + 0.5)
    top = water_top(free, heights, grid.surface_z - clearance, 2 * grid.resolution)
    if top < 0:
        raise PierGuardError("the map has no free water just under its surface for a launch point; give --launch X Y Z")
    lo, hi = grid.bounds
    inside = np.all((centres[:, :2] >= lo[:2] + clearance) & (centres[:, :2] <= hi[:2] - clearance), axis=1)
    columns = open_water(free, top)[:, :, top].reshape(-1) & inside
    if not columns.any():
        raise PierGuardError("the map has no water open to the surface for a launch point; give --launch X Y Z")
    cells = np.flatnonzero(columns)
    nearest = cells[np.argmin(np.sum((centres[cells, :2] - lo[:2]) ** 2, axis=1))]
    return np.r_[centres[nearest, :2], heights[top]]


def join_segments(grid: OccupancyGrid, stops: np.ndarray, clearance: float, join: Joiner, jobs: int | None,
                  progress: Progress | None = None) -> list[np.ndarray]:
    """Paths (list of (k, 3)) between consecutive ``stops``: straight where free, else ``join`` (in processes)."""
    checker = SafeMap(grid, clearance)
    straight = checker.segments_free(stops[:-1], stops[1:])
    paths: list[np.ndarray | None] = [np.array([a, b]) if ok else None for a, b, ok in zip(stops[:-1], stops[1:], straight)]
    todo = [i for i, p in enumerate(paths) if p is None]
    problems = [Problem(grid, stops[i], stops[i + 1], clearance) for i in todo]
    if problems:
        workers = 1 if jobs == 1 or len(problems) < 4 else jobs
        if workers == 1:
            results = map(join, problems)
        else:
            pool = ProcessPoolExecutor(max_workers=workers)
            results = pool.map(join, problems, chunksize=max(1, len(problems) // (4 * (workers or 2))))
        try:
            for done, (i, path) in enumerate(zip(todo, results), start=1):
                paths[i] = np.asarray(path, dtype=np.float64)
                if progress is not None:
                    progress("segments", done, len(todo))
        finally:
            if workers != 1:
                pool.shutdown(cancel_futures=True)
    return paths  # type: ignore[return-value]


def plan_inspection(grid: OccupancyGrid, surface: Surface, *, camera: Camera, clearance: float, launch: np.ndarray,
                    join: Joiner, coverage: float = 0.99, standoffs=DEFAULT_STANDOFFS, rng=0, jobs: int | None = None,
                    progress: Progress | None = None) -> Inspection:
    """Plan an inspection of ``surface`` from and back to ``launch`` (see the module notes)."""
    began = time.perf_counter()
    if not (np.isfinite(coverage) and 0 < coverage <= 1):
        raise PierGuardError(f"--coverage must lie in (0, 1], got {coverage:g}")
    rng = np.random.default_rng(rng)
    checker = SafeMap(grid, clearance)
    launch = np.asarray(launch, dtype=np.float64)
    Problem(grid, launch, launch, clearance).validate()
    views = candidates(grid, surface, camera, checker, launch, rng, standoffs, progress)
    if not len(views.positions):
        raise PierGuardError("no viewpoint keeps the clearance near the targets; lower --clearance or move the targets")
    chosen = greedy_cover(views.sees, len(surface), coverage)
    seen = np.zeros(len(surface), dtype=bool)
    for i in chosen:
        seen[views.sees[i]] = True
    coverable = np.zeros(len(surface), dtype=bool)
    for s in views.sees:
        coverable[s] = True
    stops = np.vstack([launch[None], views.positions[chosen]])
    if progress is not None:
        progress("tour costs", 0, 1)
    n = len(stops)
    a, b = np.triu_indices(n, 1)
    free = np.zeros((n, n), dtype=bool)
    free[a, b] = checker.segments_free(stops[a], stops[b])
    costs, lower = path_costs(checker.inflated, stops, free | free.T)
    if progress is not None:
        progress("tour costs", 1, 1)
    order = lkh(costs, start=0)
    greedy = nearest_neighbour(costs, 0)
    improved = two_opt(costs, greedy)
    bound = one_tree_bound(lower)
    route = stops[order + [0]]
    paths = join_segments(grid, route, clearance, join, jobs, progress)
    stop_yaw = np.r_[0.0, views.yaw[chosen]][order + [0]]
    stop_tilt = np.r_[0.0, views.tilt[chosen]][order + [0]]
    stops_seen = np.r_[False, np.ones(len(chosen), dtype=bool), False]
    waypoints, yaw, tilt, capture = stitch(paths, stop_yaw, stop_tilt, stops_seen)
    if not checker.path_free(waypoints):
        raise PierGuardError("the inspection tour failed the exact collision re-check; it is not returned")
    targets = len(surface)
    report = {
        "targets": targets,
        "target_area_m2": round(targets * surface.area, 3),
        "coverable": int(coverable.sum()),
        "seen": int(seen.sum()),
        "coverage_of_coverable": round(float(seen.sum() / max(coverable.sum(), 1)), 5),
        "coverage_of_targets": round(float(seen.sum() / targets), 5),
        "unseen_occluded": int(np.count_nonzero(~coverable & views.in_frustum)),
        "unseen_out_of_reach": int(np.count_nonzero(~coverable & ~views.in_frustum)),
        "candidates": int(len(views.positions)),
        "viewpoints": len(chosen),
        "tour_cost_m": round(tour_length(costs, order), 3),
        "tour_over_bound": round(tour_length(costs, order) / max(bound, 1e-9), 4),
        "tour_over_nearest_neighbour": round(tour_length(costs, order) / max(tour_length(costs, greedy), 1e-9), 4),
        "nearest_neighbour_m": round(tour_length(costs, greedy), 3),
        "two_opt_m": round(tour_length(costs, improved), 3),
        "lower_bound_m": round(bound, 3),
        "length_m": round(float(np.sum(np.linalg.norm(np.diff(waypoints, axis=0), axis=1))), 3),
        "clearance": clearance,
        "camera": camera.__dict__,
        "planning_s": round(time.perf_counter() - began, 2),
    }
    return Inspection(waypoints, yaw, tilt, capture,
                      views.positions[chosen][np.array(order[1:], dtype=np.int64) - 1], surface, seen, report)


def grid_join(problem: Problem) -> np.ndarray:
    """A segment by grid A* with shortcutting (exactly re-checked), for tests and as a planner-free joiner."""
    return problem.grid_path().path
