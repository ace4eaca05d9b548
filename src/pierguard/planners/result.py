"""What a planner returns: a status, a path in metres, its cost and the paper's metrics."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from enum import Enum

import numpy as np

from pierguard.errors import InputError


class Status(str, Enum):
    """How a planning run ended."""

    SOLVED = "solved"
    NO_SOLUTION = "no_solution"
    INVALID_START = "invalid_start"
    INVALID_GOAL = "invalid_goal"


DEFAULT_MAX_ITERATIONS = 20000
"""Iteration limit of a :class:`Budget` (and of ``pierguard plan``) when none is given."""


@dataclass(frozen=True)
class Budget:
    """When a run stops: whichever limit comes first.

    The default stops after :data:`DEFAULT_MAX_ITERATIONS` iterations; :meth:`of` builds
    the budget of the command line, where a time limit alone lifts the iteration limit.

    Parameters
    ----------
    max_iterations : int or None
        Main-loop iterations (the paper's "iteration").
    max_time_s : float or None
        Wall time in seconds.
    target_cost : float or None
        Stop once the best cost is at most this (metres); its first reach is the
        "optimal" phase of the paper's metrics.
    """

    max_iterations: int | None = DEFAULT_MAX_ITERATIONS
    max_time_s: float | None = None
    target_cost: float | None = None

    @classmethod
    def of(cls, max_iterations: int | None = None, max_time_s: float | None = None,
           target_cost: float | None = None) -> Budget:
        """The budget a user means: the given limits; iterations default to
        :data:`DEFAULT_MAX_ITERATIONS` unless a time limit is given (then the run lasts that long)."""
        if max_iterations is None and max_time_s is None:
            max_iterations = DEFAULT_MAX_ITERATIONS
        return cls(max_iterations, max_time_s, target_cost)

    def __post_init__(self) -> None:
        if self.max_iterations is None and self.max_time_s is None and self.target_cost is None:
            raise InputError("a budget needs at least one limit")
        if self.max_iterations is not None and self.max_iterations < 1:
            raise InputError(f"iteration limit must be at least 1, got {self.max_iterations}")
        if self.max_time_s is not None and not self.max_time_s > 0:
            raise InputError(f"time limit must be a positive number of seconds, got {self.max_time_s:g}")
        if self.target_cost is not None and not (np.isfinite(self.target_cost) and self.target_cost > 0):
            raise InputError(f"target cost must be a positive number of metres, got {self.target_cost:g}")


@dataclass(frozen=True)
class Metrics:
    """The paper's seven metrics (Table I) and the run's totals.

    "Initial" is the first solution; "optimal" the first time the best cost reached
    the budget's target cost (``None`` where not reached). Iterations count main-loop
    cycles, nodes the tree nodes added (pruned ones included), times are seconds since
    the planner started, and cost is in metres.
    """

    initial_iteration: int | None = None
    initial_nodes: int | None = None
    initial_time_s: float | None = None
    initial_cost: float | None = None
    optimal_iteration: int | None = None
    optimal_nodes: int | None = None
    optimal_time_s: float | None = None
    iterations: int = 0
    nodes: int = 0
    time_s: float = 0.0
    collision_checks: int = 0
    rewires: int = 0
    sampler: dict = field(default_factory=dict)
    """What the sampler reported at the end (:meth:`pierguard.sampling.samplers.Sampler.finish`)."""


RUN_COLUMNS = ("initial_iteration", "initial_nodes", "initial_time_s", "initial_cost", "optimal_iteration",
               "optimal_nodes", "optimal_time_s", "iterations", "nodes", "time_s", "collision_checks")
"""The :class:`Metrics` a benchmark row records, in order (the paper's seven and the totals)."""


@dataclass(frozen=True)
class PlanResult:
    """The outcome of one planning run.

    Attributes
    ----------
    status : Status
    path : ndarray of float, shape (k, 3)
        Metres, start to goal; empty unless solved. Always collision-free.
    cost : float
        Cost of ``path`` (``inf`` unless solved).
    planner : str
        Registered name of the planner.
    metrics : Metrics
    trace : ndarray of float, shape (m, 4)
        One row per improvement: iteration, nodes, time (s), best tree cost.
    message : str
        Why a run failed, or notes on post-processing.
    seed : int or None
        The seed the run used, when given as an int.
    trees : tuple of ndarray, each shape (m, 2, 3)
        Parent-to-child edges of each tree at the end of the run, metres.
    interrupted : bool
        The run was stopped by Ctrl-C; ``path`` is the best found until then.
    """

    status: Status
    path: np.ndarray
    cost: float
    planner: str
    metrics: Metrics
    trace: np.ndarray = field(default_factory=lambda: np.empty((0, 4)))
    message: str = ""
    seed: int | None = None
    trees: tuple[np.ndarray, ...] = ()
    interrupted: bool = False

    @property
    def solved(self) -> bool:
        return self.status is Status.SOLVED

    def to_dict(self, trees: bool = False) -> dict:
        """A JSON-compatible summary (path as ``[[x, y, z], ...]``); ``trees`` adds the tree edges."""
        extra = {"trees": [np.round(e, 4).tolist() for e in self.trees]} if trees else {}
        return {
            "status": self.status.value,
            "planner": self.planner,
            "cost": float(self.cost) if np.isfinite(self.cost) else None,
            "path": np.round(self.path, 6).tolist(),
            "metrics": {k: (round(v, 6) if isinstance(v, float) else v) for k, v in asdict(self.metrics).items()},
            "trace": np.round(self.trace, 6).tolist(),
            "message": self.message,
            "seed": self.seed,
        } | extra
