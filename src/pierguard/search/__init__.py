"""Grid search on arrays: 26-connected A*, shortcutting, and A* between points in metres."""

from pierguard.search.astar import AStarResult, astar
from pierguard.search.grid_planner import GridPath, solve_grid
from pierguard.search.shortcut import path_length, shortcut

__all__ = [
    "AStarResult",
    "GridPath",
    "astar",
    "path_length",
    "shortcut",
    "solve_grid",
]
