"""Grid A* between two points in metres on an inflated grid.

Array-first: an inflated :class:`~pierguard.world.grid.OccupancyGrid` and two points
in, a path in metres out (a :class:`~pierguard.problems.problem.Problem` runs it as
``problem.grid_path()``). The voxel path is joined to the exact start and goal (each lies in its own free
voxel, so those end segments are free) and optionally shortcut into an any-angle
path, the estimate of the continuous optimum used for problem hardness and labels.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pierguard.errors import NoPathError
from pierguard.search.astar import astar
from pierguard.search.shortcut import path_length, shortcut
from pierguard.world.grid import OccupancyGrid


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


def solve_grid(inflated: OccupancyGrid, start: np.ndarray, goal: np.ndarray, *, shortcut_path: bool = True) -> GridPath:
    """Run A* on ``inflated`` between ``start`` and ``goal`` (shape (3,), metres, in free voxels).

    Parameters
    ----------
    inflated : OccupancyGrid
        The map inflated by the robot's clearance (``metadata["inflation_radius"]``).
    start, goal : ndarray, shape (3,)
    shortcut_path : bool
        Shortcut the voxel path into an any-angle path.

    Raises
    ------
    ValueError
        If the start or goal voxel is outside the grid or blocked.
    NoPathError
        If no path exists.
    """
    start, goal = np.asarray(start, dtype=np.float64), np.asarray(goal, dtype=np.float64)
    start_voxel = inflated.voxel_of(start)
    goal_voxel = inflated.voxel_of(goal)
    result = astar(inflated.occupancy, start_voxel, goal_voxel)
    if not result.found:
        clearance = float(inflated.metadata.get("inflation_radius", 0.0))
        raise NoPathError(
            f"no collision-free path with {clearance:g} m clearance joins the start and the goal "
            f"({result.expansions} voxels explored)"
        )
    points = np.vstack([inflated.world_to_voxel(start), result.path + 0.5, inflated.world_to_voxel(goal)])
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
