"""The voxels of a mask as an indexable list in C order, without the list: a rank-and-select over its rows.

``MaskCells(mask)[i]`` is ``np.flatnonzero(mask)[i]`` for any index array ``i``, at one
byte a voxel (the mask) and eight bytes a row of ``nz`` voxels (the running count),
instead of eight bytes a listed voxel: on a map of 10^8 voxels, half of them water,
100 MB instead of 400 MB.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, nogil=True)
def _select(rows, row, rank, out):
    """``out[n]``: the flat index of the ``rank[n]``-th True voxel of row ``row[n]`` of ``rows`` (m, nz)."""
    nz = rows.shape[1]
    for n in range(len(row)):
        seen = -1
        for k in range(nz):
            if rows[row[n], k]:
                seen += 1
                if seen == rank[n]:
                    out[n] = row[n] * nz + k
                    break


class MaskCells:
    """The True voxels of a boolean ``mask`` (nx, ny, nz), in C order, indexable like ``np.flatnonzero(mask)``.

    Parameters
    ----------
    mask : ndarray of bool, shape (nx, ny, nz)
        Kept, not copied.
    """

    def __init__(self, mask: np.ndarray) -> None:
        self.mask = np.ascontiguousarray(mask, dtype=np.bool_)
        self.shape = self.mask.shape
        self._rows = self.mask.reshape(-1, self.shape[-1])
        self._offsets = np.concatenate([[0], np.cumsum(self._rows.sum(axis=1, dtype=np.int64))])

    def __len__(self) -> int:
        return int(self._offsets[-1])

    def __getitem__(self, index) -> np.ndarray:
        """Flat C-order indices (int64, the shape of ``index``) of the ``index``-th True voxels."""
        wanted = np.asarray(index, dtype=np.int64)
        flat = wanted.reshape(-1)
        if len(flat) and (flat.min() < 0 or flat.max() >= len(self)):
            raise IndexError(f"cell index out of range for {len(self)} cells")
        row = np.searchsorted(self._offsets, flat, side="right") - 1
        out = np.empty(len(flat), dtype=np.int64)
        _select(self._rows, row, flat - self._offsets[row], out)
        return out.reshape(wanted.shape)
