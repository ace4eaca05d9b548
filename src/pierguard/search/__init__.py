"""Grid search on arrays: 26-connected A*, any-angle Lazy Theta*, shortcutting, and A* between points in metres."""

from pierguard.search.astar import AStarResult, astar
from pierguard.search.grid_planner import GridPath, solve_grid
from pierguard.search.shortcut import path_length, shortcut
from pierguard.search.theta import ThetaResult, lazy_theta

__all__ = [
    "AStarResult",
    "GridPath",
    "ThetaResult",
    "astar",
    "lazy_theta",
    "path_length",
    "shortcut",
    "solve_grid",
]
