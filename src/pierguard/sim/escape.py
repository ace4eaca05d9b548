"""The emergency surfacing route: a collision-free path to the nearest open water, then straight up.

Under a pier deck a straight ascent hits the deck, so the escape first reaches the
nearest *open-water* voxel (one with free water, at the clearance, all the way up to
the surface), found by breadth-first search over the inflated map's free voxels, then
follows a grid A* path there (:meth:`pierguard.problems.problem.Problem.grid_path`,
exactly re-checked) and ascends to the top of that column. A vehicle pushed closer to
an obstacle than the clearance first steps straight out to the nearest point that has
the clearance again, along a segment that touches no blocked voxel.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from pierguard.collision.safemap import SafeMap
from pierguard.errors import NoPathError, PierGuardError
from pierguard.problems.problem import Problem
from pierguard.world.arrays import open_water, water_top
from pierguard.world.grid import OccupancyGrid


class EscapeError(PierGuardError):
    """No collision-free way to open water exists from here."""


@njit(cache=True)
def nearest_target(free, target, start):
    """Breadth-first search over 6-connected ``free`` voxels from ``start`` (3,): the nearest ``target`` voxel or -1s."""
    nx, ny, nz = free.shape
    seen = np.zeros(free.shape, dtype=np.bool_)
    queue = np.empty((free.size, 3), dtype=np.int64)
    head, tail = 0, 1
    queue[0] = start
    seen[start[0], start[1], start[2]] = True
    steps = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]])
    while head < tail:
        v = queue[head]
        head += 1
        if target[v[0], v[1], v[2]]:
            return v.copy()
        for s in range(6):
            i, j, k = v[0] + steps[s, 0], v[1] + steps[s, 1], v[2] + steps[s, 2]
            if 0 <= i < nx and 0 <= j < ny and 0 <= k < nz and free[i, j, k] and not seen[i, j, k]:
                seen[i, j, k] = True
                queue[tail, 0], queue[tail, 1], queue[tail, 2] = i, j, k
                tail += 1
    return np.full(3, -1, dtype=np.int64)


STEP_OUT = 2.0
"""m: how far a step back to the clearance may reach."""


def step_out(grid: OccupancyGrid, free: np.ndarray, position: np.ndarray) -> np.ndarray | None:
    """The nearest free voxel centre within :data:`STEP_OUT` joined to ``position`` by a segment free on the raw map."""
    reach = int(np.ceil(STEP_OUT / grid.resolution))
    centre = grid.voxel_of(position)
    lo = np.maximum(centre - reach, 0)
    hi = np.minimum(centre + reach + 1, np.array(grid.shape))
    cells = np.argwhere(free[lo[0]:hi[0], lo[1]:hi[1], lo[2]:hi[2]]) + lo
    if not len(cells):
        return None
    points = grid.index_to_world(cells)
    order = np.argsort(np.linalg.norm(points - position, axis=1), kind="stable")
    raw = SafeMap(grid, 0.0)
    for point in points[order]:
        if np.linalg.norm(point - position) > STEP_OUT:
            break
        if raw.segment_free(position, point):
            return point
    return None


def escape_route(grid: OccupancyGrid, position: np.ndarray, clearance: float) -> tuple[np.ndarray, bool]:
    """Waypoints (k, 3), map metres, from ``position`` to the nearest open water and up to its surface.

    Every segment keeps ``clearance`` from every blocked cube (checked exactly), except
    a first step out to the clearance when ``position`` lies within it; the flag says
    whether there is one (its segment touches no blocked voxel).

    Raises
    ------
    EscapeError
        When no step out or no open water can be reached.
    """
    position = np.asarray(position, dtype=np.float64)
    problem = Problem(grid, position, position, clearance)
    checker = problem.checker
    free = ~checker.inflated.occupancy
    start_point, stepped = position, False
    if not checker.point_free(position):
        start_point = step_out(grid, free, position)
        if start_point is None:
            raise EscapeError(f"the vehicle is within the clearance of an obstacle with no straight way out within "
                              f"{STEP_OUT:g} m")
        stepped = True
    heights = grid.origin[2] + grid.resolution * (np.arange(grid.shape[2]) + 0.5)
    top_layer = water_top(free, heights, grid.surface_z, clearance + 2 * grid.resolution)
    if top_layer < 0:
        raise EscapeError("no open water is reachable: the map has no free water just under its surface")
    target = open_water(free, top_layer)
    start = grid.voxel_of(start_point)
    voxel = nearest_target(free, target, np.asarray(start, dtype=np.int64))
    if voxel[0] < 0:
        raise EscapeError("no open water is reachable from the vehicle's position at the clearance")
    top = voxel.copy()
    while top[2] + 1 < grid.shape[2] and target[top[0], top[1], top[2] + 1]:
        top[2] += 1
    entry, surface = grid.index_to_world(np.array([voxel, top]))
    try:
        path = (problem.with_endpoints(start_point, entry).grid_path().path if np.any(voxel != start)
                else np.array([start_point]))
    except NoPathError:
        raise EscapeError("no collision-free path to open water") from None
    route = np.vstack([path, surface[None]]) if top[2] > voxel[2] else np.asarray(path)
    if len(route) < 2:
        route = np.vstack([route, route[-1:]])
    if not checker.path_free(route):
        raise EscapeError("the escape route failed the exact collision re-check")
    return (np.vstack([position[None], route]), True) if stepped else (route, False)
