"""The emergency surfacing route: a collision-free path to the nearest open water, then straight up.

Under a pier deck a straight ascent hits the deck, so the escape first reaches the
nearest *open-water* voxel (one with free water, at the clearance, all the way up to
the surface), found by breadth-first search over the inflated map's free voxels, then
follows a grid A* path there (:meth:`pierguard.problems.problem.Problem.grid_path`,
exactly re-checked) and ascends to the top of that column.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from pierguard.errors import NoPathError, PierGuardError
from pierguard.problems.problem import Problem
from pierguard.world.grid import OccupancyGrid


class EscapeError(PierGuardError):
    """No collision-free way to open water exists from here."""


def open_water(free: np.ndarray, surface_layer: int) -> np.ndarray:
    """Voxels (nx, ny, nz) free with every voxel above them free up to layer ``surface_layer`` (inclusive)."""
    column = np.zeros_like(free)
    above = np.ones(free.shape[:2], dtype=bool)
    for k in range(surface_layer, -1, -1):
        above &= free[:, :, k]
        column[:, :, k] = above
    return column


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


def escape_route(grid: OccupancyGrid, position: np.ndarray, clearance: float) -> np.ndarray:
    """Waypoints (k, 3), map metres, from ``position`` to the nearest open water and up to its surface.

    Every segment keeps ``clearance`` from every blocked cube (checked exactly).

    Raises
    ------
    EscapeError
        When ``position`` is not free at the clearance or no open water can be reached.
    """
    problem = Problem(grid, position, position, clearance)
    checker = problem.checker
    if not checker.point_free(position):
        raise EscapeError("the vehicle is within the clearance of an obstacle; no escape can be planned from here")
    free = ~checker.inflated.occupancy
    centres_z = grid.origin[2] + grid.resolution * (np.arange(grid.shape[2]) + 0.5)
    below = np.flatnonzero(centres_z <= grid.surface_z)
    if not len(below):
        raise EscapeError("the map has no water below its surface")
    target = open_water(free, int(below[-1]))
    start = grid.voxel_of(np.asarray(position, dtype=np.float64))
    voxel = nearest_target(free, target, np.asarray(start, dtype=np.int64))
    if voxel[0] < 0:
        raise EscapeError("no open water is reachable from the vehicle's position at the clearance")
    top = voxel.copy()
    while top[2] + 1 < grid.shape[2] and target[top[0], top[1], top[2] + 1]:
        top[2] += 1
    entry, surface = grid.index_to_world(np.array([voxel, top]))
    try:
        path = problem.with_endpoints(position, entry).grid_path().path if np.any(voxel != start) else np.array([position])
    except NoPathError:
        raise EscapeError("no collision-free path to open water") from None
    route = np.vstack([path, surface[None]]) if top[2] > voxel[2] else np.asarray(path)
    if len(route) < 2:
        route = np.vstack([route, route[-1:]])
    if len(route) > 1 and not checker.path_free(route):
        raise EscapeError("the escape route failed the exact collision re-check")
    return route
