"""Between a map and the network's cubic grid: pooling, encoding and resampling back.

The network sees a cube of ``g`` voxels a side whatever the map's shape (PierGuard
Sec. IV.A, inputs E1 and E2). A map of shape ``(nx, ny, nz)`` is block-max pooled to
it (:func:`pierguard.world.arrays.pool_max`: conservative, a network voxel is blocked
when any map voxel of its block is) and the prediction read back through the block
that holds each map voxel (:func:`pierguard.world.arrays.resample_nearest`). Axes are
scaled independently, so a flat map is stretched vertically for the network and
shrunk back afterwards.

Inputs, each shape ``(1, g, g, g)``:

E1 (start and goal)
    Two isotropic Gaussian blobs, ``exp(-r^2 / (2 sigma^2))`` with ``sigma`` =
    :data:`BLOB_SIGMA` network voxels and ``r`` the distance from the start or the
    goal in network voxel units, the larger of the two kept; 1 at the endpoints.
E2 (obstacles and free space)
    1 where the pooled inflated map is blocked, 0 where it is free.
"""

from __future__ import annotations

import numpy as np

from pierguard.world.arrays import pool_max

BLOB_SIGMA = 1.5
"""Width of the start and goal blobs of E1, in network voxels."""


def to_network_coords(voxel: np.ndarray, map_shape: tuple[int, int, int], grid: int) -> np.ndarray:
    """Continuous network coordinates (3,) of map voxel index ``voxel``'s centre."""
    return (np.asarray(voxel, dtype=np.float64) + 0.5) * grid / np.asarray(map_shape, dtype=np.float64) - 0.5


def endpoint_blobs(start: np.ndarray, goal: np.ndarray, grid: int) -> np.ndarray:
    """E1: the larger of two Gaussian blobs at network coordinates ``start`` and ``goal``, (g, g, g) float32."""
    axis = np.arange(grid, dtype=np.float32)
    blobs = []
    for centre in (start, goal):
        d = [(axis - np.float32(c)) ** 2 for c in centre]
        r2 = d[0][:, None, None] + d[1][None, :, None] + d[2][None, None, :]
        blobs.append(np.exp(-r2 / np.float32(2.0 * BLOB_SIGMA**2)))
    return np.maximum(blobs[0], blobs[1]).astype(np.float32)


def encode(blocked: np.ndarray, start_voxel: np.ndarray, goal_voxel: np.ndarray, grid: int) -> tuple[np.ndarray, np.ndarray]:
    """Network inputs E1 and E2, each (1, g, g, g) float32, for an inflated map ``blocked`` (nx, ny, nz)."""
    shape = blocked.shape
    e1 = endpoint_blobs(to_network_coords(start_voxel, shape, grid), to_network_coords(goal_voxel, shape, grid), grid)
    e2 = pool_max(blocked, (grid, grid, grid)).astype(np.float32)
    return e1[None], e2[None]
