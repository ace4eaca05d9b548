"""Heuristic regions that need no network: dilated grid path masks.

The mask of a voxel path dilated by ``dilation`` voxels (a 26-connected, i.e.
cube-shaped, dilation repeated ``dilation`` times, restricted to free voxels) is the
label the heuristic network learns, and, computed from the problem itself, an
oracle region for testing the region-based planners. The path comes from one of
:data:`LABEL_PATHS`: grid A* (the paper's labels) or any-angle Lazy Theta*, whose
lengths rank the ways around an obstacle as a straight-line planner does.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from pierguard.errors import NoPathError
from pierguard.problems.problem import Problem
from pierguard.search.theta import lazy_theta


def path_mask(shape: tuple[int, int, int], voxels: np.ndarray, dilation: int, blocked: np.ndarray | None = None) -> np.ndarray:
    """Boolean mask, shape ``shape``, of voxel path ``voxels`` (k, 3) dilated by ``dilation`` voxels.

    ``dilation`` repetitions of the 26-connected (3x3x3) dilation reach exactly the
    voxels within Chebyshev distance ``dilation`` of the path, so each path voxel
    stamps its cube of side ``2 dilation + 1``, clipped to the grid: the cost is the
    path's, not the map's. Voxels blocked in ``blocked`` (when given) are removed.
    """
    mask = np.zeros(shape, dtype=bool)
    d = max(int(dilation), 0)
    upper = [int(n) for n in shape]
    for i, j, k in np.asarray(voxels, dtype=np.int64).reshape(-1, 3).tolist():
        mask[max(i - d, 0):min(i + d + 1, upper[0]), max(j - d, 0):min(j + d + 1, upper[1]),
             max(k - d, 0):min(k + d + 1, upper[2])] = True
    if blocked is not None:
        mask &= ~blocked
    return mask


def astar_voxels(problem: Problem) -> np.ndarray:
    """The voxels (k, 3) of the problem's grid A* path on its inflated map."""
    return problem.grid_path(shortcut_path=False).voxels


def any_angle_voxels(problem: Problem) -> np.ndarray:
    """The voxels (k, 3) that the problem's Lazy Theta* path touches on its inflated map.

    Raises
    ------
    NoPathError
        If no path exists.
    """
    inflated = problem.validate().checker.inflated
    found = lazy_theta(inflated.occupancy, inflated.voxel_of(problem.start), inflated.voxel_of(problem.goal))
    if not found.found:
        raise NoPathError(f"no collision-free path with {problem.clearance:g} m clearance joins the start and the goal "
                          f"({found.expansions} voxels explored)")
    return found.voxels(inflated.occupancy)


LABEL_PATHS: dict[str, Callable[[Problem], np.ndarray]] = {"astar": astar_voxels, "any_angle": any_angle_voxels}
"""The label path registry: name -> ``voxels(problem)``, the voxel path a label dilates."""


def corridor(problem: Problem, dilation: int = 4, path: str = "astar") -> np.ndarray:
    """Oracle heuristic: the problem's own ``path`` (a :data:`LABEL_PATHS` name) dilated by ``dilation`` voxels,
    float (nx, ny, nz)."""
    voxels = LABEL_PATHS[path](problem)
    return path_mask(problem.grid.shape, voxels, dilation, problem.checker.blocked).astype(np.float64)
