"""Heuristic regions that need no network: dilated A* path masks.

The mask of a voxel path dilated by ``dilation`` voxels (a 26-connected, i.e.
cube-shaped, dilation repeated ``dilation`` times, restricted to free voxels) is the
label the heuristic network learns, and, computed from the problem itself, an
oracle region for testing the region-based planners.
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from pierguard.problems.problem import Problem


def path_mask(shape: tuple[int, int, int], voxels: np.ndarray, dilation: int, blocked: np.ndarray | None = None) -> np.ndarray:
    """Boolean mask, shape ``shape``, of voxel path ``voxels`` (k, 3) dilated by ``dilation`` voxels.

    Voxels blocked in ``blocked`` (when given) are removed from the mask.
    """
    mask = np.zeros(shape, dtype=bool)
    mask[tuple(np.asarray(voxels, dtype=np.int64).T)] = True
    if dilation > 0:
        mask = ndimage.binary_dilation(mask, structure=np.ones((3, 3, 3), bool), iterations=int(dilation))
    if blocked is not None:
        mask &= ~blocked
    return mask


def corridor(problem: Problem, dilation: int = 4) -> np.ndarray:
    """Oracle heuristic: the problem's own A* path dilated by ``dilation`` voxels, float (nx, ny, nz)."""
    found = problem.grid_path(shortcut_path=False)
    return path_mask(problem.grid.shape, found.voxels, dilation, problem.checker.blocked).astype(np.float64)
