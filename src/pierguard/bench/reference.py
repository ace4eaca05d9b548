"""Reference optima: the cost a benchmark's "optimal" is measured against."""

from __future__ import annotations

from pierguard.planners.api import plan
from pierguard.planners.registry import resolve
from pierguard.planners.result import Budget
from pierguard.problems.problem import Problem

REFERENCE_PLANNERS = ("rbi_rrt_star", "informed_rrt_star", "guild_rrt_star", "pierguard_unguided")
"""The planners whose long runs set a reference optimum: both informed strategies and both GuILD-subset ones
(one and two trees), none needing a heuristic model. The best of all their runs is the reference, so
each planner added can only tighten it."""
ESTIMATE_ITERATIONS = 5000


def reference_method(seeds: int, seconds: float) -> str:
    """How a reference optimum is computed, in words; a cached reference computed otherwise is recomputed.

    A planner whose solutions are pulled tight is named so, since that changes what its runs find."""
    names = [name + (" (tightened)" if resolve(name).tighten else "") for name in REFERENCE_PLANNERS]
    return f"best of shortcut A* and {seeds} x {seconds:g} s runs of {', '.join(names)}, each shortcut"


def reference_optimum(problem: Problem, *, seeds: int = 2, seconds: float | None = 3.0,
                      max_iterations: int | None = None, first_seed: int = 1000) -> float:
    """Best cost of the shortcut A* path and of long :data:`REFERENCE_PLANNERS` runs, each shortcut.

    Parameters
    ----------
    problem : Problem
    seeds : int
        Runs per planner, seeds ``first_seed ...``, kept apart from the seeds benchmarks use.
    seconds, max_iterations : float or int, optional
        Budget of each run.
    """
    best = problem.grid_path().cost
    budget = Budget(max_iterations=max_iterations, max_time_s=seconds)
    for name in REFERENCE_PLANNERS:
        for seed in range(seeds):
            best = min(best, plan(problem, name, budget=budget, rng=first_seed + seed, postprocess="shortcut").cost)
    return best


def estimate_optimum(problem: Problem) -> float:
    """A quick upper estimate of the optimum for screening problems (a few hundredths of a second).

    One :data:`ESTIMATE_ITERATIONS`-iteration ``rbi_rrt_star`` run, shortcut.
    :func:`pierguard.problems.generate.sample_problems` takes the better of it and the
    shortcut A* path it has already computed; shortcut A* alone can run several per
    cent above the optimum, which makes easy problems look hard.
    """
    budget = Budget(max_iterations=ESTIMATE_ITERATIONS)
    return plan(problem, "rbi_rrt_star", budget=budget, rng=0, postprocess="shortcut").cost
