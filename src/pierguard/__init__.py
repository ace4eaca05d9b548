"""PierGuard: learned-heuristic RRT* path planning for underwater pier inspection.

The public API re-exports the objects most users need; everything else lives in
the sub-packages named after the stages of the data flow (``world``,
``collision``, ``search``, ``problems``).
"""

from pierguard.errors import PierGuardError
from pierguard.world.grid import OccupancyGrid
from pierguard.world.io import load_map, save_grid
from pierguard.problems.problem import Problem

__all__ = ["OccupancyGrid", "PierGuardError", "Problem", "load_map", "save_grid"]
__version__ = "0.1.0"
