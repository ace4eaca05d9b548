"""The inspection tour's joiner: two tour stops joined by a registered planner through the planning pipeline."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from pierguard.errors import NoPathError, PierGuardError
from pierguard.planners.registry import MODEL_FREE, resolve
from pierguard.planners.result import Budget
from pierguard.planners.route import RouteOptions, plan_leg
from pierguard.problems.problem import Problem

SEGMENT_BUDGET = Budget(max_iterations=4000, max_time_s=1.0)
"""Per planned segment: consecutive viewpoints are close; the straight ones need no planner at all."""


@dataclass(frozen=True)
class PlannedJoin:
    """Joins two tour stops with a registered planner (:func:`pierguard.planners.route.plan_leg`, seed 0); grid A*
    where it finds no path.

    Picklable for worker processes when ``heuristic`` is (as
    :class:`pierguard.heuristic.resolve.NamedHeuristic` is).

    Parameters
    ----------
    planner : str
        A registered recipe name.
    heuristic : callable, optional
        ``heuristic(problem) -> volume`` for a region recipe.
    budget : Budget
        Each segment's budget.
    """

    planner: str = MODEL_FREE
    heuristic: Callable[[Problem], np.ndarray] | None = None
    budget: Budget = SEGMENT_BUDGET

    def __post_init__(self) -> None:
        self.options  # a region recipe without a heuristic is refused here, not in a worker

    @property
    def options(self) -> RouteOptions:
        heuristic = self.heuristic if resolve(self.planner).needs_heuristic else None
        return RouteOptions(self.planner, self.budget, 0, heuristic, "shortcut")

    def __call__(self, problem: Problem) -> np.ndarray:
        result = plan_leg(problem, self.options)
        if result.solved:
            return result.path
        try:
            return problem.grid_path().path
        except NoPathError:
            raise PierGuardError(f"no path between tour stops {problem.start.round(2)} and {problem.goal.round(2)}") from None
