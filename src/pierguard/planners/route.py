"""The planning pipeline of ``pierguard plan``, ``inspect`` and ``bench``: a route through via points, leg by leg.

Each leg is one :class:`~pierguard.problems.problem.Problem` planned by a registered
recipe. A region recipe gets its heuristic as a function ``problem -> volume``; the
pipeline runs it on a worker thread while the trees grow
(:class:`~pierguard.sampling.DeferredSampler`) and switches to the region at
:data:`SWITCH_AFTER` samples, waiting there for it if need be, so a run is fixed by its
seed on any machine. The legs' paths are joined and their additive metrics summed.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from pierguard.collision.safemap import SafeMap
from pierguard.errors import InvalidProblemError, PierGuardError
from pierguard.planners.api import POSTPROCESS, plan
from pierguard.planners.registry import MODEL_FREE, PlannerSpec, resolve
from pierguard.planners.result import Budget, PlanResult
from pierguard.problems.problem import Problem

SWITCH_AFTER = 2000
"""Samples after which a region recipe samples its region (:class:`~pierguard.sampling.DeferredSampler`'s
``switch_after``): the same count in every command and benchmark. The region is computed from the first solution
or this many samples on, whichever comes first."""

ADDITIVE = ("iterations", "nodes", "time_s", "collision_checks", "rewires", "heuristic_time_s")
"""Metrics that add up over the legs of a route; the others are reported per leg only."""


@dataclass(frozen=True)
class RouteOptions:
    """How every leg of a route is planned.

    Parameters
    ----------
    planner : str or PlannerSpec
        A registered recipe name or a recipe of one's own.
    budget : Budget
        Each leg's budget.
    seed : int
        Each leg's seed; the same seed gives the same route.
    heuristic : callable, optional
        ``heuristic(problem) -> volume`` for the region recipes (required by them, unused by the others).
    postprocess : {"none", "shortcut", "smooth"}
    switch_after : int
        Samples before the region takes over (:data:`SWITCH_AFTER`).
    """

    planner: str | PlannerSpec = MODEL_FREE
    budget: Budget = Budget()
    seed: int = 0
    heuristic: Callable[[Problem], np.ndarray] | None = None
    postprocess: str = "none"
    switch_after: int = SWITCH_AFTER

    def __post_init__(self) -> None:
        if self.postprocess not in POSTPROCESS:
            raise PierGuardError(f"postprocess must be one of {', '.join(POSTPROCESS)}, got {self.postprocess!r}")
        if self.spec.needs_heuristic and self.heuristic is None:
            raise PierGuardError(f"planner {self.spec.name} samples a heuristic region and needs one")

    @property
    def spec(self) -> PlannerSpec:
        return resolve(self.planner)


def plan_leg(problem: Problem, options: RouteOptions, progress=None) -> PlanResult:
    """``problem`` planned as :class:`RouteOptions` say; ``progress`` as :func:`~pierguard.planners.api.plan` takes it."""
    spec = options.spec
    compute = functools.partial(options.heuristic, problem) if spec.needs_heuristic else None
    return plan(problem, spec, budget=options.budget, rng=options.seed, heuristic=compute,
                switch_after=options.switch_after if compute is not None else None, postprocess=options.postprocess,
                progress=progress)


def heuristic_metrics(result: PlanResult) -> dict:
    """``heuristic_time_s`` (the inference's own duration), ``heuristic_ready_s`` (clock start to the switch, None
    when the run ended first) and ``heuristic_waited`` (whether the search waited for it) of a region run; empty
    for a recipe without a region."""
    report = result.metrics.sampler
    if "deferred_build_s" not in report:
        return {}
    ready = report.get("deferred_ready_s")
    return {"heuristic_time_s": round(report["deferred_build_s"], 6),
            "heuristic_ready_s": None if ready is None else round(ready, 6),
            "heuristic_waited": report.get("deferred_waited")}


def leg_report(result: PlanResult, trees: bool = False) -> dict:
    """One leg's :meth:`~pierguard.planners.result.PlanResult.to_dict` with its :func:`heuristic_metrics`."""
    report = result.to_dict(trees=trees)
    report["metrics"].update(heuristic_metrics(result))
    return report


@dataclass(frozen=True)
class RouteResult:
    """A route's legs, planned in order until one failed.

    Attributes
    ----------
    points : ndarray, shape (n, 3)
        Start, via points, goal (metres).
    legs : tuple of PlanResult
        One per leg planned; the last failed when the route did.
    planner : str
    seed : int
    """

    points: np.ndarray
    legs: tuple[PlanResult, ...]
    planner: str
    seed: int

    @property
    def solved(self) -> bool:
        return len(self.legs) == len(self.points) - 1 and all(leg.solved for leg in self.legs)

    @property
    def path(self) -> np.ndarray:
        """The legs' paths joined, shape (k, 3); empty unless solved."""
        if not self.solved:
            return np.empty((0, 3))
        return np.vstack([self.legs[0].path] + [leg.path[1:] for leg in self.legs[1:]])

    @property
    def cost(self) -> float:
        return float(sum(leg.cost for leg in self.legs)) if self.solved else float("inf")

    @property
    def interrupted(self) -> bool:
        return any(leg.interrupted for leg in self.legs)

    def to_dict(self, trees: bool = False) -> dict:
        """The plan's report: one leg's own (``trees`` adds its trees), or the joined route with ``legs``, its
        :data:`ADDITIVE` metrics summed; a failed route reports the leg that failed and where."""
        if len(self.points) == 2:
            return leg_report(self.legs[0], trees)
        reports = [leg_report(leg) for leg in self.legs]
        if not self.solved:
            a, b = self.points[len(self.legs) - 1], self.points[len(self.legs)]
            where = ", ".join(f"{v:g}" for v in a) + " -> " + ", ".join(f"{v:g}" for v in b)
            last = reports[-1]
            why = "interrupted" if self.legs[-1].interrupted else (last.get("message") or last["status"])
            return {**last, "status": "no_solution" if last["status"] == "solved" else last["status"], "path": [],
                    "cost": None, "message": f"no path on the leg {where}: {why}"}
        keys = dict.fromkeys(key for report in reports for key in report["metrics"])
        metrics = {k: (round(sum(r["metrics"].get(k) or 0 for r in reports), 6) if k in ADDITIVE else None)
                   for k in keys}
        legs = [{"start": np.round(a, 6).tolist(), "goal": np.round(b, 6).tolist(), "cost": r["cost"],
                 "metrics": r["metrics"]} for a, b, r in zip(self.points[:-1], self.points[1:], reports)]
        return {"status": "solved", "planner": self.planner, "cost": self.cost, "path": np.round(self.path, 6).tolist(),
                "metrics": metrics, "legs": legs, "seed": self.seed}


def plan_route(safe: SafeMap, points, options: RouteOptions, progress=None) -> RouteResult:
    """Plan start -> via points -> goal leg by leg on ``safe``, each leg alone with the same options.

    Parameters
    ----------
    safe : SafeMap
        The map and clearance every leg shares.
    points : array_like, shape (n, 3)
        Start, via points in the order visited, goal (metres); n >= 2.
    options : RouteOptions
    progress : callable, optional
        Passed to each leg's :func:`~pierguard.planners.api.plan`.

    Returns
    -------
    RouteResult
        Planning stops at the first leg that fails.

    Raises
    ------
    InvalidProblemError
        For a start, via point or goal that is unusable (a via point is named ``via N``).
    """
    points = np.array(points, dtype=np.float64).reshape(-1, 3)
    if len(points) < 2:
        raise PierGuardError("a route needs a start and a goal")
    for number, point in enumerate(points[1:-1], start=1):
        try:
            Problem.on(safe, point, point).validate()
        except InvalidProblemError as exc:
            raise InvalidProblemError(str(exc).replace("start", f"via {number}", 1), "via") from None
    legs = []
    for a, b in zip(points[:-1], points[1:]):
        leg = plan_leg(Problem.on(safe, a, b).validate(), options, progress)
        legs.append(leg)
        if not leg.solved or leg.interrupted:
            break
    return RouteResult(points, tuple(legs), options.spec.name, options.seed)
