"""How near the structure the vehicle is: the distance from a point to the nearest blocked voxel cube, the hull's
clearance and the time left before the hull box, carried on as it moves, would touch it.

The hull's clearance is measured the way the planner keeps it: the distance from the
vehicle's centre to the nearest blocked cube (outside the map counts as blocked),
less the radius of the sphere that holds the hull box
(:data:`~pierguard.problems.problem.BLUEROV2_HEAVY_RADIUS`). The box contact itself is
:mod:`pierguard.sim.hull`'s exact test. Distances are exact within :data:`REACH`;
beyond it a point is reported at :data:`REACH`.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from pierguard.problems.problem import BLUEROV2_HEAVY_RADIUS
from pierguard.sim.hull import HALF_EXTENTS, first_contact
from pierguard.world.grid import OccupancyGrid

REACH = 2.0
"""m: how far from the centre the nearest cube is searched for."""
PREDICTION_STEP = 0.1
"""s between the poses :func:`predicted_contact` tests."""


@njit(cache=True)
def nearest_cube(occupancy, origin, resolution, point, reach):
    """Distance (m) from ``point`` (3,) to the nearest blocked (or outside) voxel cube within ``reach``, and the unit
    direction (3,) from the point towards it (zeros when none lies within ``reach``)."""
    nx, ny, nz = occupancy.shape
    best = reach
    towards = np.zeros(3)
    lo = np.empty(3, dtype=np.int64)
    hi = np.empty(3, dtype=np.int64)
    for a in range(3):
        lo[a] = np.int64(np.floor((point[a] - reach - origin[a]) / resolution))
        hi[a] = np.int64(np.floor((point[a] + reach - origin[a]) / resolution))
    for i in range(lo[0], hi[0] + 1):
        for j in range(lo[1], hi[1] + 1):
            for k in range(lo[2], hi[2] + 1):
                inside = 0 <= i < nx and 0 <= j < ny and 0 <= k < nz
                if inside and not occupancy[i, j, k]:
                    continue
                d2 = 0.0
                gap = np.zeros(3)
                index = (i, j, k)
                for a in range(3):
                    low = origin[a] + resolution * index[a]
                    g = max(low - point[a], 0.0, point[a] - low - resolution)
                    gap[a] = g if point[a] < low else -g
                    d2 += g * g
                d = np.sqrt(d2)
                if d < best:
                    best = d
                    towards = gap / d if d > 0 else np.zeros(3)
    return best, towards


@njit(cache=True)
def clearances(occupancy, origin, resolution, points, reach):
    """Distance (n,) from each point (n, 3) to the nearest blocked cube, capped at ``reach``."""
    out = np.empty(points.shape[0])
    for s in range(points.shape[0]):
        out[s], _ = nearest_cube(occupancy, origin, resolution, points[s], reach)
    return out


def hull_clearance(grid: OccupancyGrid, positions: np.ndarray) -> np.ndarray:
    """The hull's clearance (n,) m at map positions (n, 3) (see the module notes; at most ``REACH - radius``)."""
    points = np.ascontiguousarray(positions, dtype=np.float64).reshape(-1, 3)
    return clearances(grid.occupancy, grid.origin, grid.resolution, points, REACH) - BLUEROV2_HEAVY_RADIUS


def predicted_contact(grid: OccupancyGrid, position: np.ndarray, rotation_ned: np.ndarray, velocity: np.ndarray,
                      horizon: float, margin: float) -> float:
    """When (s from now, within ``horizon``) the hull box grown by ``margin`` m, carried on at map ``velocity`` (3,)
    m/s from map ``position`` (3,) with its present attitude, first meets a blocked cube; infinite if it does not.

    A straight extrapolation: a vehicle flying its planned route passes the structure at the planned clearance, so
    only a motion off the route (a push, a drift, a failed navigation) predicts a contact.
    """
    return _predicted(grid.occupancy, grid.origin, grid.resolution, np.asarray(position, dtype=np.float64),
                      np.ascontiguousarray(rotation_ned, dtype=np.float64), np.asarray(velocity, dtype=np.float64),
                      float(horizon), float(margin), _HALF)


_HALF = np.asarray(HALF_EXTENTS, dtype=np.float64)


@njit(cache=True)
def _predicted(occupancy, origin, resolution, position, rotation_ned, velocity, horizon, margin, half):
    count = int(np.floor(horizon / PREDICTION_STEP + 1e-9)) + 1
    axes = np.empty((count, 3, 3))
    centres = np.empty((count, 3))
    pad = np.full(count, margin)
    speed = np.sqrt(velocity[0] ** 2 + velocity[1] ** 2 + velocity[2] ** 2)
    for s in range(count):
        for j in range(3):  # body-to-NED columns in map axes (east, north, up)
            axes[s, 0, j] = rotation_ned[1, j]
            axes[s, 1, j] = rotation_ned[0, j]
            axes[s, 2, j] = -rotation_ned[2, j]
        centres[s] = position + s * PREDICTION_STEP * velocity
        if s:
            pad[s] += 0.5 * PREDICTION_STEP * speed  # cover the motion between poses
    sample, _ = first_contact(occupancy, origin, resolution, centres, axes, half, pad)
    return sample * PREDICTION_STEP if sample >= 0 else np.inf
