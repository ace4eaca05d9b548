"""The two representative benchmark problems, shipped as named built-ins.

Like the paper's two maps (Sec. V.C): ``map1`` is a cylinder field, ``map2`` cylinders
and piles; both 64^3 at 0.5 m. Each is the median-detour problem among the hard
candidates of its family (``python benchmarks/select_maps.py`` shows the rule and
reproduces the choice): the straight line is blocked and the optimum runs well
above it. A suite uses them as ``builtin = "map1"``.
"""

from __future__ import annotations

from dataclasses import dataclass

from pierguard.errors import PierGuardError
from pierguard.problems.problem import DEFAULT_CLEARANCE, Problem
from pierguard.world import scenes


@dataclass(frozen=True)
class BuiltinProblem:
    """A named scene and fixed end points (metres)."""

    scene: str
    scene_seed: int
    start: tuple[float, float, float]
    goal: tuple[float, float, float]
    description: str

    def problem(self, name: str, clearance: float = DEFAULT_CLEARANCE) -> Problem:
        """The problem, on a freshly generated map."""
        grid = scenes.SCENES[self.scene].make(self.scene_seed)
        return Problem(grid, self.start, self.goal, clearance, name)


BUILTINS: dict[str, BuiltinProblem] = {
    "map1": BuiltinProblem("map1", 4, (12.25, 22.75, 2.25), (29.25, 4.25, 19.75),
                           "map 1: cylinder field, straight line 30.619 m, optimum about 4 % longer"),
    "map2": BuiltinProblem("map2", 1, (1.75, 16.75, 21.75), (31.25, 22.75, 6.75),
                           "map 2: cylinders and piles, straight line 33.634 m, optimum about 6 % longer"),
}


def builtin_problem(name: str, clearance: float = DEFAULT_CLEARANCE) -> Problem:
    """The built-in benchmark problem ``name`` (``map1`` or ``map2``)."""
    if name not in BUILTINS:
        raise PierGuardError(f"unknown built-in problem {name!r}; known: {', '.join(BUILTINS)}")
    return BUILTINS[name].problem(name, clearance)
