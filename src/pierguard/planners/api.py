"""One call to plan: ``plan(problem, "pierguard", budget=..., rng=...)``."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

import numpy as np

from pierguard.planners.postprocess import POSTPROCESS
from pierguard.planners.registry import MODEL_FREE, PlannerSpec, build, resolve
from pierguard.planners.result import Budget, PlanResult, Status
from pierguard.planners.strategies import CostModel
from pierguard.problems.problem import Problem

__all__ = ["POSTPROCESS", "plan"]


def plan(
    problem: Problem,
    planner: str | PlannerSpec = MODEL_FREE,
    *,
    budget: Budget = Budget(),
    rng: int | np.random.Generator | None = None,
    heuristic: np.ndarray | Callable[[], np.ndarray] | None = None,
    switch_after: int | None = None,
    postprocess: str = "none",
    step: float | None = None,
    k_nearest: bool = False,
    cost: CostModel = CostModel(),
    progress: Callable[[int, float, float], None] | None = None,
) -> PlanResult:
    """Plan on ``problem`` with a registered planner.

    Parameters
    ----------
    problem : Problem
    planner : str or PlannerSpec
        A name from :data:`pierguard.planners.registry.ALL_PLANNERS`, or a custom recipe; by
        default :data:`~pierguard.planners.registry.MODEL_FREE`.
    budget : Budget
        Iteration, time and target-cost limits.
    rng : int or Generator, optional
        Seed; the same seed gives the same tree and path.
    heuristic : ndarray, shape (nx, ny, nz), or callable, optional
        Probability volume for the region-based planners, or a function returning it,
        which then runs on a worker thread while the trees grow (see
        :func:`pierguard.planners.registry.build`).
    switch_after : int, optional
        With a heuristic function: sample the region from the first fill after this
        many samples, waiting for it if need be (the run is then fixed by ``rng``);
        by default as soon as it is ready.
    postprocess : str
        A name of :data:`~pierguard.planners.postprocess.POSTPROCESS`, applied to the solution after the method's
        own refinement; ``smooth`` shortcuts first. The paper's metrics always describe the tree's solution.
    step, k_nearest, cost
        Passed to the tree strategy.
    progress : callable, optional
        ``progress(iterations, seconds, best_cost)``, called between chunks of iterations.

    Returns
    -------
    PlanResult
        ``path`` is re-checked exactly; a path that fails the check is never returned.
    """
    finishing = POSTPROCESS.get(postprocess)
    result = build(planner, problem, heuristic, step=step, k_nearest=k_nearest, cost=cost,
                   switch_after=switch_after).solve(problem, budget, rng, progress)
    if not result.solved:
        return result
    checker = problem.checker
    path = result.path
    notes = [result.message] if result.message else []
    refine = resolve(planner).refine
    if refine is not None:
        refined = refine(checker, path)
        notes.append("refined by the dynamic window" if refined is not path else "dynamic window failed; tree path kept")
        path = refined
    path = finishing.apply(checker, path)
    if not checker.path_free(path):
        return dataclasses.replace(result, status=Status.NO_SOLUTION, path=np.empty((0, 3)), cost=np.inf,
                                   message="the solution failed the exact re-check and was withheld")
    return dataclasses.replace(result, path=path, cost=cost.path_cost(path), message="; ".join(notes))
