"""PierGuard: learned-heuristic RRT* path planning for underwater pier inspection.

The public API re-exports the objects most users need; everything else lives in
the sub-packages named after the stages of the data flow, each declaring its public
surface in ``__all__``: ``world``, ``collision``, ``search``, ``problems``,
``sampling``, ``planners``, ``heuristic``, ``mission``, ``viz``, ``bench`` and ``cli``.
"""

from pierguard import _numba_cache

_numba_cache.configure()

from pierguard.errors import PierGuardError  # noqa: E402  (after the cache is placed)

__all__ = ["OccupancyGrid", "PierGuardError", "Problem", "load_map", "save_grid"]
__version__ = "0.1.0"

_LAZY = {"Problem": "pierguard.problems.problem", "OccupancyGrid": "pierguard.world.grid",
         "load_map": "pierguard.world.io", "save_grid": "pierguard.world.io"}
"""Public names imported on first use, so that ``import pierguard`` (and every command's start) stays quick."""


def __getattr__(name: str):
    if name in _LAZY:
        import importlib

        value = getattr(importlib.import_module(_LAZY[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'pierguard' has no attribute {name!r}")
