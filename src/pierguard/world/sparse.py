"""A volume of weights over a map held only where they are positive (a heuristic region along a route)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pierguard.world.grid import check_grid_size


@dataclass(frozen=True)
class SparseVolume:
    """Sampling weights held only where they are positive.

    Attributes
    ----------
    shape : tuple of int
        The map's shape ``(nx, ny, nz)``.
    flat : ndarray of int64, shape (m,)
        C-order indices of the weighted voxels, ascending and unique.
    weights : ndarray of float32, shape (m,)
        Their weights, ``> 0``.
    tiles : int
        How many network tiles made it.
    """

    shape: tuple[int, int, int]
    flat: np.ndarray
    weights: np.ndarray
    tiles: int = 0

    @property
    def cells(self) -> np.ndarray:
        """Voxel indices (m, 3) int64 of the weighted voxels."""
        return np.stack(np.unravel_index(self.flat, self.shape), axis=1).astype(np.int64)

    def __array__(self, dtype=None, copy=None) -> np.ndarray:
        """The dense volume (nx, ny, nz), float32 (for views and scores; the planners never need it)."""
        check_grid_size(self.shape, "the dense heuristic volume", 4)
        dense = np.zeros(int(np.prod(self.shape)), np.float32)
        dense[self.flat] = self.weights
        dense = dense.reshape(self.shape)
        return dense if dtype is None else dense.astype(dtype)
