"""Exact cube-distance inflation of a voxel map in three separable passes, in bounded memory.

Voxels ``u`` and ``v`` have closed cubes at squared distance (in voxel edges)
``sum_a h(u_a - v_a)`` with ``h(d) = max(|d| - 1, 0)^2``. The squared distance from
``u`` to the nearest blocked cube is therefore a minimum over the three axes taken one
after the other (the lower envelope is separable, as for the Euclidean distance
transform of Saito & Toriwaki, 1994): along x the distance to the nearest blocked voxel
of the line (two sweeps), then along y and along z a min-plus convolution with ``h``.
Only whether the distance lies below ``radius`` matters, so each pass looks no further
than ``W = ceil(radius + 1) - 1`` voxels and clips its values at ``ceil(radius^2)``: a
clipped value is at least ``radius^2`` and stays "far". Every figure is an exact
integer, so the result is exact.

Memory: the map (1 byte a voxel), the clipped squared distances (2 bytes a voxel, 4
above a radius of 255 voxels) and the result (1 byte a voxel); :data:`BYTES_PER_VOXEL`.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

BYTES_PER_VOXEL = 4
"""Peak bytes a voxel costs while inflating: the map, its clipped squared distances and the result."""


def inflate_cubes(occupancy: np.ndarray, radius: float) -> np.ndarray:
    """Voxels whose closed cube lies less than ``radius`` voxel edges from a blocked voxel's cube
    (the rule of :meth:`pierguard.world.grid.OccupancyGrid.inflate`).

    Parameters
    ----------
    occupancy : ndarray of bool, shape (nx, ny, nz)
    radius : float
        Clearance in voxel edges, ``> 0``.

    Returns
    -------
    ndarray of bool, shape (nx, ny, nz)
    """
    occupancy = np.ascontiguousarray(occupancy, dtype=np.bool_)
    reach = math.ceil(radius + 1.0) - 1
    cap = math.ceil(radius * radius)
    dtype = np.uint16 if cap <= np.iinfo(np.uint16).max else np.uint32
    squared = np.empty(occupancy.shape, dtype=dtype)
    _line_distance_x(occupancy, squared, dtype(cap))
    _envelope_y(squared, reach, dtype(cap))
    result = np.empty(occupancy.shape, dtype=np.bool_)
    _envelope_z_below(squared, reach, float(radius) * float(radius), result)
    return result


@njit(cache=True)
def _h(d):
    """Squared gap between two cubes ``d`` voxels apart along one axis."""
    g = abs(d) - 1
    return g * g if g > 0 else 0


@njit(cache=True, nogil=True)
def _line_distance_x(occupancy, squared, cap):
    """``squared[i, j, k]``: ``h`` of the distance along x to the nearest blocked voxel of line (j, k), clipped."""
    nx, ny, nz = occupancy.shape
    far = np.int64(cap)
    for j in range(ny):
        left = np.full(nz, -1, dtype=np.int64)
        for i in range(nx):
            for k in range(nz):
                if occupancy[i, j, k]:
                    left[k] = i
                value = _h(i - left[k]) if left[k] >= 0 else far
                squared[i, j, k] = value if value < far else far
        right = np.full(nz, -1, dtype=np.int64)
        for i in range(nx - 1, -1, -1):
            for k in range(nz):
                if occupancy[i, j, k]:
                    right[k] = i
                if right[k] >= 0:
                    value = _h(right[k] - i)
                    if value < squared[i, j, k]:
                        squared[i, j, k] = value


@njit(cache=True, nogil=True)
def _envelope_y(squared, reach, cap):
    """In place: ``min over |d| <= reach of h(d) + squared[i, j + d, k]``, clipped at ``cap``."""
    nx, ny, nz = squared.shape
    far = np.int64(cap)
    for i in range(nx):
        plane = squared[i].copy()
        for j in range(ny):
            for k in range(nz):
                best = np.int64(plane[j, k])
                for d in range(-reach, reach + 1):
                    jj = j + d
                    if d != 0 and 0 <= jj < ny:
                        value = _h(d) + np.int64(plane[jj, k])
                        if value < best:
                            best = value
                squared[i, j, k] = best if best < far else far


@njit(cache=True, nogil=True)
def _envelope_z_below(squared, reach, limit, result):
    """``result[i, j, k]``: whether ``min over |d| <= reach of h(d) + squared[i, j, k + d]`` is 0 or below ``limit``."""
    nx, ny, nz = squared.shape
    for i in range(nx):
        for j in range(ny):
            for k in range(nz):
                best = np.int64(squared[i, j, k])
                for d in range(-reach, reach + 1):
                    kk = k + d
                    if d != 0 and 0 <= kk < nz:
                        value = _h(d) + np.int64(squared[i, j, kk])
                        if value < best:
                            best = value
                result[i, j, k] = best == 0 or best < limit  # touching cubes are 0 apart for any radius
