"""PierGuard: learned-heuristic RRT* path planning for underwater pier inspection.

The public API re-exports the objects most users need; everything else lives in
the sub-packages named after the stages of the data flow, each declaring its public
surface in ``__all__``: ``world``, ``collision``, ``search``, ``problems``,
``sampling``, ``planners``, ``heuristic``, ``mission``, ``viz``, ``bench`` and ``cli``.
"""

from pierguard import _numba_cache

_numba_cache.configure()

from pierguard.errors import PierGuardError  # noqa: E402  (after the cache is placed)
from pierguard.problems.problem import Problem  # noqa: E402
from pierguard.world.grid import OccupancyGrid  # noqa: E402
from pierguard.world.io import load_map, save_grid  # noqa: E402

__all__ = ["OccupancyGrid", "PierGuardError", "Problem", "load_map", "save_grid"]
__version__ = "0.1.0"
