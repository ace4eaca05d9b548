"""Generic operations between voxel grids of different shapes: block pooling and nearest resampling.

Along an axis of ``n`` voxels pooled onto ``m``, output voxel ``i`` covers input voxels
``floor(i n / m)`` up to the next block's start (when ``n < m`` several output voxels
copy one input voxel). Resampling back is the inverse: input voxel ``j`` reads the
output voxel whose block holds it.
"""

from __future__ import annotations

import numpy as np
from numba import njit


def _starts(n_in: int, n_out: int) -> np.ndarray:
    return (np.arange(n_out, dtype=np.int64) * n_in) // n_out


@njit(cache=True, nogil=True)
def _block_max(volume, block0, block1, block2, out):
    """Raise ``out[block0[a], block1[b], block2[c]]`` to ``volume[a, b, c]`` where that is larger."""
    for a in range(volume.shape[0]):
        i = block0[a]
        for b in range(volume.shape[1]):
            j = block1[b]
            for c in range(volume.shape[2]):
                value = volume[a, b, c]
                if value > out[i, j, block2[c]]:
                    out[i, j, block2[c]] = value


def pool_max(volume: np.ndarray, shape: tuple[int, int, int]) -> np.ndarray:
    """Block maximum of ``volume`` (nx, ny, nz) onto ``shape``, same dtype; see the module notes."""
    volume = np.asarray(volume)
    for axis, size in enumerate(shape):
        if volume.shape[axis] < size:  # blocks of one voxel, copied
            volume = volume.take(_starts(volume.shape[axis], int(size)), axis=axis)
    out = volume  # each output voxel starts at the first voxel of its block
    for axis, size in enumerate(shape):
        out = out.take(_starts(volume.shape[axis], int(size)), axis=axis)
    source = np.ascontiguousarray(volume).view()
    source.flags.writeable = False  # one compiled kernel for read-only maps and for copies
    _block_max(source, *(network_index(np.arange(n), n, m) for n, m in zip(volume.shape, shape)), out)
    return out


def network_index(index: np.ndarray, n: int, grid: int) -> np.ndarray:
    """Network voxel along an axis of ``n`` map voxels whose block holds map voxel ``index``.

    Where ``n < grid`` several network voxels copy one map voxel; the last is given.
    """
    return np.searchsorted(_starts(n, grid), index, side="right") - 1


def resample_nearest(volume: np.ndarray, shape: tuple[int, int, int]) -> np.ndarray:
    """A network volume (g, g, g) read back at each voxel of a map of ``shape``, through :func:`network_index`."""
    out = np.asarray(volume)
    for axis, (n, g) in enumerate(zip(shape, volume.shape)):
        out = out.take(network_index(np.arange(n), n, g), axis=axis)
    return out


def open_water(free: np.ndarray, surface_layer: int) -> np.ndarray:
    """Voxels (nx, ny, nz) of ``free`` with every voxel above them free up to layer ``surface_layer`` (inclusive):
    water open to the surface. Layers above ``surface_layer`` are never open."""
    column = np.zeros_like(free, dtype=bool)
    above = np.ones(free.shape[:2], dtype=bool)
    for k in range(surface_layer, -1, -1):
        above &= free[:, :, k]
        column[:, :, k] = above
    return column


def water_top(free: np.ndarray, heights: np.ndarray, surface_z: float, reach: float) -> int:
    """The highest layer of ``free`` (nx, ny, nz) with a free voxel whose centre height (``heights`` (nz,)) lies at
    most ``reach`` below ``surface_z`` and not above it: the top of the water under the surface (a map's top shell
    and the clearance below it pushed down); -1 if no such layer (a cave far below the surface does not count)."""
    near = (heights <= surface_z) & (heights >= surface_z - reach)
    layers = np.flatnonzero(near & free.any(axis=(0, 1)))
    return int(layers[-1]) if len(layers) else -1


def deck_layers(occupancy: np.ndarray, cover: float = 0.5) -> np.ndarray:
    """The top horizontal layers blocked over more than ``cover`` of their area (a pier deck), as a mask."""
    covered = occupancy.mean(axis=(0, 1)) > cover
    deck = np.zeros_like(occupancy)
    k = occupancy.shape[2]
    while k > 0 and covered[k - 1]:
        k -= 1
    deck[:, :, k:] = occupancy[:, :, k:]
    return deck


TERRAIN_WINDOW = 5.0
"""m: the horizontal window of the terrain-height median in :func:`seabed_layers`."""


def seabed_layers(occupancy: np.ndarray, resolution: float) -> np.ndarray:
    """Per column, the blocked run from the bottom layer up to the local terrain height: the median of those runs over
    :data:`TERRAIN_WINDOW` metres, wider than a pile, so a pile standing on the seabed is not taken for it."""
    from scipy import ndimage

    run = np.cumprod(occupancy, axis=2).sum(axis=2)
    width = max(3, int(np.ceil(TERRAIN_WINDOW / resolution)) | 1)
    terrain = ndimage.median_filter(run, size=width, mode="nearest")
    return np.arange(occupancy.shape[2])[None, None, :] < np.minimum(run, terrain)[:, :, None]
