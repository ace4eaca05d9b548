"""A planning problem: a map, a start, a goal and the robot's clearance."""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from pierguard.collision.safemap import SafeMap
from pierguard.errors import InvalidProblemError
from pierguard.search.grid_planner import GridPath, solve_grid
from pierguard.world.grid import OccupancyGrid

BLUEROV2_HEAVY_SIZE = (0.457, 0.575, 0.254)
"""BlueROV2 Heavy length, width and height in metres (Blue Robotics' published dimensions)."""
BLUEROV2_HEAVY_RADIUS = 0.5 * float(np.linalg.norm(BLUEROV2_HEAVY_SIZE))
"""Bounding radius of the BlueROV2 Heavy: half its box diagonal, about 0.389 m."""
SAFETY_MARGIN = 0.11
"""Margin in metres added to the bounding radius: tether drag, thruster guards and position error."""
DEFAULT_CLEARANCE = round(BLUEROV2_HEAVY_RADIUS + SAFETY_MARGIN, 2)
"""Default clearance in metres (0.5): the BlueROV2 Heavy's bounding radius plus :data:`SAFETY_MARGIN`.

The planners keep at least this distance from every blocked voxel's cube
(:meth:`pierguard.world.grid.OccupancyGrid.inflate`), whatever the resolution.
"""


@dataclass(frozen=True, eq=False)
class Problem:
    """Join ``start`` to ``goal`` through ``grid`` keeping ``clearance`` metres of room.

    Parameters
    ----------
    grid : OccupancyGrid
        The raw (uninflated) map.
    start, goal : ndarray of float, shape (3,)
        Positions in metres.
    clearance : float
        Robot radius plus safety margin in metres (see :data:`DEFAULT_CLEARANCE`).
    name : str
        A label for reports.
    metadata : dict
        JSON-compatible facts about the problem (e.g. its hardness figures).
    """

    grid: OccupancyGrid
    start: np.ndarray
    goal: np.ndarray
    clearance: float = DEFAULT_CLEARANCE
    name: str = ""
    metadata: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        for label in ("start", "goal"):
            point = np.array(getattr(self, label), dtype=np.float64).reshape(-1)
            if point.shape != (3,):
                raise InvalidProblemError(f"{label} must have three coordinates, got {point.size}", label)
            point.flags.writeable = False
            object.__setattr__(self, label, point)
        object.__setattr__(self, "clearance", float(self.clearance))

    @cached_property
    def checker(self) -> SafeMap:
        """Collision checker on the grid inflated by the clearance (built once)."""
        return SafeMap(self.grid, self.clearance)

    @classmethod
    def on(cls, safe: SafeMap, start: np.ndarray, goal: np.ndarray, name: str = "", metadata: dict | None = None) -> Problem:
        """A problem on a :class:`~pierguard.collision.safemap.SafeMap`: its map and clearance, its inflation shared."""
        problem = cls(safe.grid, start, goal, safe.clearance, name, dict(metadata or {}))
        problem.__dict__["checker"] = safe
        return problem

    def with_endpoints(self, start: np.ndarray, goal: np.ndarray, name: str = "", metadata: dict | None = None) -> Problem:
        """The same map and clearance with other end points, sharing the inflated grid."""
        problem = Problem(self.grid, start, goal, self.clearance, name, dict(metadata or {}))
        problem.__dict__["checker"] = self.checker
        return problem

    def grid_path(self, *, shortcut_path: bool = True) -> GridPath:
        """Grid A* between the end points on the inflated grid (:func:`pierguard.search.grid_planner.solve_grid`).

        Raises
        ------
        InvalidProblemError
            If the start or goal is unusable.
        NoPathError
            If no path exists.
        """
        self.validate()
        return solve_grid(self.checker.inflated, self.start, self.goal, shortcut_path=shortcut_path)

    @property
    def straight_line_distance(self) -> float:
        """Euclidean distance from start to goal in metres."""
        return float(np.linalg.norm(self.goal - self.start))

    def validate(self) -> Problem:
        """Check both end points; return ``self`` or raise :class:`InvalidProblemError`."""
        if not np.isfinite(self.clearance) or self.clearance < 0:
            raise InvalidProblemError(f"clearance must be a non-negative number of metres, got {self.clearance}")
        for label in ("start", "goal"):
            self._validate_point(label, getattr(self, label))
        return self

    def _validate_point(self, label: str, point: np.ndarray) -> None:
        if not np.all(np.isfinite(point)):
            raise InvalidProblemError(f"{label} has non-finite coordinates ({', '.join(f'{c:g}' for c in point)})", label)
        where = "(" + ", ".join(f"{c:.3f}" for c in point) + ") m"
        grid = self.grid
        lo, hi = grid.bounds
        if not grid.contains(point):
            box = f"[{', '.join(f'{v:g}' for v in lo)}] - [{', '.join(f'{v:g}' for v in hi)}]"
            raise InvalidProblemError(f"{label} {where} lies outside the map {box}", label)
        if point[2] > grid.surface_z:
            raise InvalidProblemError(f"{label} {where} lies above the water surface at z = {grid.surface_z:g} m", label)
        voxel = grid.world_to_voxel(point)
        if np.any(voxel <= 0) or np.any(voxel >= np.array(grid.shape)):
            raise InvalidProblemError(f"{label} {where} lies on the map's edge; the robot must stay inside the map", label)
        index = grid.voxel_of(point)
        if grid.occupancy[tuple(index)]:
            raise InvalidProblemError(f"{label} {where} lies inside an obstacle (voxel {tuple(int(i) for i in index)})", label)
        if not self.checker.point_free(point):
            raise InvalidProblemError(f"{label} {where} lies within the {self.clearance:g} m clearance of an obstacle "
                                      "or of the map's side", label)
