"""Grid A* on a :class:`~pierguard.problems.problem.Problem`, in metres.

The voxel path is joined to the exact start and goal (each lies in its own free
voxel, so those end segments are free) and optionally shortcut into an any-angle
path, the estimate of the continuous optimum used for problem hardness and labels.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pierguard.errors import NoPathError
from pierguard.problems.problem import Problem
from pierguard.search.astar import astar
from pierguard.search.shortcut import path_length, shortcut


@dataclass(frozen=True)
class GridPath:
    """A* result placed in the world.

    Attributes
    ----------
    voxels : ndarray of int64, shape (k, 3)
        The A* voxel path.
    grid_cost : float
        A* cost in metres (voxel cost times resolution), start and goal voxel centres.
    path : ndarray of float, shape (m, 3)
        Metres: start, the voxel centres (shortcut when asked), goal.
    cost : float
        Length of ``path`` in metres.
    expansions : int
        A* node expansions.
    """

    voxels: np.ndarray
    grid_cost: float
    path: np.ndarray
    cost: float
    expansions: int


def solve_grid(problem: Problem, *, shortcut_path: bool = True) -> GridPath:
    """Run A* on the inflated grid of ``problem`` and return the path in metres.

    Raises
    ------
    InvalidProblemError
        If the start or goal is unusable.
    NoPathError
        If no path exists.
    """
    problem.validate()
    inflated = problem.checker.inflated
    start_voxel = np.minimum(inflated.world_to_index(problem.start), np.array(inflated.shape) - 1)
    goal_voxel = np.minimum(inflated.world_to_index(problem.goal), np.array(inflated.shape) - 1)
    result = astar(inflated.occupancy, start_voxel, goal_voxel)
    if not result.found:
        raise NoPathError(
            f"no collision-free path with {problem.clearance:g} m clearance joins the start and the goal "
            f"({result.expansions} voxels explored)"
        )
    points = np.vstack([
        inflated.world_to_voxel(problem.start),
        result.path + 0.5,
        inflated.world_to_voxel(problem.goal),
    ])
    keep = np.concatenate([[True], np.any(np.diff(points, axis=0) != 0, axis=1)])
    points = points[keep]
    if shortcut_path:
        points = shortcut(inflated.occupancy, points)
    path = inflated.origin + inflated.resolution * points
    return GridPath(
        voxels=result.path,
        grid_cost=result.cost * inflated.resolution,
        path=path,
        cost=path_length(path),
        expansions=result.expansions,
    )
