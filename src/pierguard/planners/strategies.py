"""Tree strategies: unidirectional RRT* and bidirectional B-RRT* over one compiled core.

A planner is a strategy combined with a sampler (see :mod:`pierguard.sampling`); the
named planners in :mod:`pierguard.planners.registry` are short recipes of the two.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from pierguard.errors import InvalidProblemError, ResourceLimitError
from pierguard.limits import check_memory
from pierguard.planners import core
from pierguard.planners.result import Budget, Metrics, PlanResult, Status
from pierguard.planners.tree import Trees, add_node
from pierguard.problems.problem import Problem
from pierguard.sampling.rng import seed_state
from pierguard.sampling.samplers import Sampler

K_RRT = 2.0 ** 4 * np.e * (1.0 + 1.0 / 3.0)
"""Karaman & Frazzoli's k-nearest constant 2^(d+1) e (1 + 1/d) for d = 3."""
_CHUNK = 256
"""Most samples the sampler fills per call (iterations between returns to Python)."""
_FIRST_CHUNK = 16
"""Samples filled right after an improvement; the size then doubles up to ``_CHUNK``, so
samples drawn for a cost that is improved on at once are few."""
INITIAL_CAPACITY = 1 << 15
"""Tree slots allocated at the start; the trees double as they fill."""
BYTES_PER_NODE = 323
"""Bytes one slot costs across both trees and the run's scratch buffers."""


@dataclass(frozen=True)
class CostModel:
    """Edge cost of the paper's Eq. 2: ``beta1 * length + beta2 * turning angle`` (metres, radians).

    The default is path length. The informed samplers bound the length by
    ``c_best / beta1``, valid because the turning term is non-negative.
    """

    beta1: float = 1.0
    beta2: float = 0.0

    def __post_init__(self) -> None:
        if not self.beta1 > 0 or not self.beta2 >= 0:
            raise ValueError(f"need beta1 > 0 and beta2 >= 0, got {self.beta1}, {self.beta2}")

    def path_cost(self, path: np.ndarray) -> float:
        """Cost of a polyline, shape (k, 3) metres."""
        path = np.asarray(path, dtype=np.float64)
        if len(path) < 2:
            return 0.0
        d = np.diff(path, axis=0)
        length = np.linalg.norm(d, axis=1)
        cost = self.beta1 * float(length.sum())
        if self.beta2 > 0 and len(d) > 1:
            u, v = d[:-1], d[1:]
            norms = np.linalg.norm(u, axis=1) * np.linalg.norm(v, axis=1)
            cos = np.divide((u * v).sum(axis=1), norms, out=np.ones(len(u)), where=norms > 0)
            cost += self.beta2 * float(np.arccos(np.clip(cos, -1.0, 1.0)).sum())
        return cost


def default_step(problem: Problem) -> float:
    """Default steering step in metres: 5 % of the map's diagonal, at least two voxels."""
    grid = problem.grid
    diagonal = float(np.linalg.norm(np.array(grid.shape))) * grid.resolution
    return max(2.0 * grid.resolution, 0.05 * diagonal)


MAX_HASH_CELLS = 1 << 22
"""Upper bound on spatial-hash cells per tree, which sets the smallest cell on huge maps."""


class TreePlanner:
    """A tree strategy driving a sampler; see :mod:`pierguard.planners.core` for the details.

    Parameters
    ----------
    sampler : Sampler
        Where to sample; bound to the problem being solved.
    step : float, optional
        Steering step in metres (default :func:`default_step`).
    prune : bool
        Branch-and-bound pruning of nodes that cannot beat the best cost.
    reconstruct : bool
        Shortcut every new solution (RBI-RRT*'s path reconstruction).
    k_nearest : bool
        Near set of ``k_rrt log n`` nearest nodes instead of the RRT* ball.
    tighten : int
        Two-point shortcut trials on a copy of every solution after the first, which is
        returned when shorter (0: none); the search is unchanged. See
        :mod:`pierguard.planners.core`. Path length only (ignored when ``cost.beta2 > 0``).
    cost : CostModel
        Edge cost (path length by default).
    name : str
        Name reported in results.
    """

    bidirectional = False
    loop = staticmethod(core.grow_rrt)
    """The compiled strategy loop (:mod:`pierguard.planners.core`)."""

    def __init__(
        self,
        sampler: Sampler,
        *,
        step: float | None = None,
        prune: bool = False,
        reconstruct: bool = False,
        k_nearest: bool = False,
        tighten: int = 0,
        cost: CostModel = CostModel(),
        name: str = "",
    ) -> None:
        if tighten < 0:
            raise ValueError(f"tighten must be non-negative, got {tighten}")
        self.sampler = sampler
        self.step = step
        self.prune = prune
        self.reconstruct = reconstruct
        self.k_nearest = k_nearest
        self.tighten = int(tighten)
        self.cost = cost
        self.name = name or type(self).__name__

    def solve(self, problem: Problem, budget: Budget = Budget(), rng: int | np.random.Generator | None = None,
              progress: Callable[[int, float, float], None] | None = None) -> PlanResult:
        """Plan on ``problem`` within ``budget``; the same ``rng`` seed gives the same result.

        ``progress(iterations, seconds, best_cost)`` is called between chunks of iterations.
        Ctrl-C stops the run and returns the best path found so far (``interrupted``).
        """
        seed = int(rng) if isinstance(rng, (int, np.integer)) else None
        try:
            problem.validate()
        except InvalidProblemError as exc:
            status = Status.INVALID_GOAL if exc.endpoint == "goal" else Status.INVALID_START
            return PlanResult(status, np.empty((0, 3)), np.inf, self.name, Metrics(), message=str(exc), seed=seed)
        run = _Run(self, problem, budget, seed_state(rng))
        return run.execute(seed, progress)


class RRTStar(TreePlanner):
    """Unidirectional RRT* (Karaman & Frazzoli 2011) with a pluggable sampler."""

    bidirectional = False
    loop = staticmethod(core.grow_rrt)


class BiRRTStar(TreePlanner):
    """Bidirectional RRT* (B-RRT*, Jordan & Perez 2013; PierGuard Alg. 4) with a pluggable sampler."""

    bidirectional = True
    loop = staticmethod(core.grow_birrt)


class _Run:
    """The state of one solve: named arrays for the compiled core and the bookkeeping around it."""

    def __init__(self, planner: TreePlanner, problem: Problem, budget: Budget, rng_state: np.ndarray) -> None:
        grid = problem.grid
        self.planner, self.problem, self.budget, self.rng = planner, problem, budget, rng_state
        self.sampler = planner.sampler
        self.blocked = problem.checker.blocked
        self.start = grid.world_to_voxel(problem.start)
        self.goal = grid.world_to_voxel(problem.goal)
        step = (planner.step if planner.step is not None else default_step(problem)) / grid.resolution
        if not step > 0:
            raise ValueError(f"step must be positive, got {planner.step}")
        measure = float(self.blocked.size - np.count_nonzero(self.blocked))
        self.params = np.zeros(1, core.PARAMS)
        prm = self.params[0]
        prm["step"], prm["res"], prm["beta1"], prm["beta2"] = step, grid.resolution, planner.cost.beta1, planner.cost.beta2
        prm["gamma"] = core.gamma_for(measure)
        prm["k_rrt"] = K_RRT if planner.k_nearest else 0.0
        prm["min_cell"] = max(1.0, (self.blocked.size / MAX_HASH_CELLS) ** (1.0 / 3.0))
        prm["prune"], prm["reconstruct"], prm["tighten"] = planner.prune, planner.reconstruct, planner.tighten
        self.state = np.zeros(1, core.STATE)
        st = self.state[0]
        st["goal_node"], st["pair"] = -1, -1
        st["best"], st["shown"], st["pruned_at"], st["cell"] = np.inf, np.inf, np.inf, step
        limit = budget.max_iterations
        self.trees = Trees.empty(min(limit + 8, INITIAL_CAPACITY) if limit is not None else INITIAL_CAPACITY, grid.shape, step)
        add_node(self.trees, 0, self.start, -1, 0.0, step)
        st["live"][0] = 1
        if planner.bidirectional:
            add_node(self.trees, 1, self.goal, -1, 0.0, step)
            st["live"][1] = 1
        self.work = core.Work.empty(self.trees.capacity, (self.start, self.goal))
        self.samples = np.zeros((_CHUNK, 3))
        self.n_samples = 0
        self.chunk = _FIRST_CHUNK
        self.optimal: tuple[int, int, float] | None = None
        """Iteration, nodes and seconds when the target cost was reached."""

    def _grown(self) -> None:
        """Double the trees and their work buffers, keeping the best path and the path returned."""
        self.trees = self.trees.grown()
        old = self.work
        self.work = core.Work.empty(self.trees.capacity, old.ends)
        self.work.path[: len(old.path)] = old.path
        self.work.shown[: len(old.shown)] = old.shown

    def _refill(self, n: int) -> None:
        """Ask the sampler for ``n`` samples given the current best solution."""
        st = self.state[0]
        scale = self.planner.cost.beta1 * self.problem.grid.resolution
        best_path = self.work.path[: int(st["n_path"])]
        self.sampler.fill(self.samples[:n], self.rng, float(st["best"]) / scale, best_path)
        self.n_samples, st["cursor"] = n, 0

    def _warm_up(self) -> None:
        """Compile (or load) every kernel the run will call, the sampler drawing from a copy of the generator,
        before the clock starts."""
        self.sampler.warm_up(self.rng.copy())
        self._loop(0)

    def _loop(self, n: int) -> int:
        return self.planner.loop(self.blocked, self.trees, self.params, self.state, self.work, self.samples, n)

    def _next_chunk(self, began: float, progress: Callable[[int, float, float], None] | None) -> bool:
        """Refill the spent sample buffer for the next chunk; False once the budget is spent."""
        budget, st = self.budget, self.state[0]
        if st["cursor"] < self.n_samples:
            return True
        iterations = int(st["iteration"])
        if budget.max_iterations is not None and iterations >= budget.max_iterations:
            return False
        now = time.perf_counter() - began
        if budget.max_time_s is not None and now >= budget.max_time_s:
            return False
        if progress is not None:
            progress(iterations, now, float(st["shown"]))
        chunk = self.chunk if budget.max_iterations is None else min(self.chunk, budget.max_iterations - iterations)
        self._refill(chunk)
        self.chunk = min(2 * self.chunk, _CHUNK)
        return True

    def _make_room(self, iterations: int, notes: list[str]) -> bool:
        """Double the full trees; False (with a note) when that would pass the memory limit."""
        try:
            need = 3 * self.trees.capacity * BYTES_PER_NODE  # old and doubled arrays at once
            check_memory(need, f"growing the trees past {self.trees.capacity:,} nodes")
        except ResourceLimitError as exc:
            notes.append(f"stopped at {iterations:,} iterations: {exc}")
            return False
        self._grown()
        return True

    def _improved(self, began: float, trace: list[tuple[int, int, float, float]]) -> bool:
        """Record an improvement in ``trace``; True when it reaches the budget's target cost."""
        st, budget = self.state[0], self.budget
        if not self.sampler.ignores_solution:
            self.n_samples, self.chunk = 0, _FIRST_CHUNK  # the sampler draws again for the new solution
        now = time.perf_counter() - began
        best = float(st["shown"])
        if trace and best >= trace[-1][3]:
            return False  # the search improved, the path returned (already tightened) did not
        trace.append((int(st["iteration"]), int(st["nodes"]), now, best))
        if budget.target_cost is not None and best <= budget.target_cost and self.optimal is None:
            self.optimal = (int(st["iteration"]), int(st["nodes"]), now)
            return True
        return False

    def _grow(self, began: float, progress: Callable[[int, float, float], None] | None,
              trace: list[tuple[int, int, float, float]], notes: list[str]) -> None:
        """Run the compiled loop chunk by chunk until the budget is spent or the target cost is reached."""
        st = self.state[0]
        while True:
            iterations = int(st["iteration"])
            if not self._next_chunk(began, progress):
                return
            code = self._loop(self.n_samples)
            if code == core.FULL and not self._make_room(iterations, notes):
                return
            if code == core.REHASH:
                st["cell"] = st["next_cell"]
                self.trees = self.trees.rehashed(float(st["cell"]), self.problem.grid.shape)
            if code == core.IMPROVED and self._improved(began, trace):
                return

    def execute(self, seed: int | None, progress: Callable[[int, float, float], None] | None = None) -> PlanResult:
        """Grow the trees within the budget and return the result (the best path found when interrupted)."""
        st = self.state[0]
        trace: list[tuple[int, int, float, float]] = []
        notes: list[str] = []
        interrupted = False
        self._warm_up()
        began = time.perf_counter()
        self.sampler.limit_waits(None if self.budget.max_time_s is None else began + self.budget.max_time_s)
        self.sampler.begin()
        try:
            self._grow(began, progress, trace, notes)
        except KeyboardInterrupt:
            interrupted = True
            notes.append(f"interrupted after {int(st['iteration']):,} iterations")
        elapsed = time.perf_counter() - began
        report = self.sampler.finish()
        if "deferred_samples" in report:
            notes.append(f"region sampled from sample {report['deferred_samples']:,} on, ready after "
                         f"{report['deferred_ready_s'] * 1e3:.1f} ms" + (" (waited for)" if report["deferred_waited"] else ""))
        return self._result(seed, trace, report, elapsed, notes, interrupted)

    def _result(self, seed: int | None, trace: list[tuple[int, int, float, float]], report: dict, elapsed: float,
                notes: list[str], interrupted: bool) -> PlanResult:
        """The run's :class:`PlanResult`: its metrics, trace and trees, and the path returned if any."""
        st, optimal = self.state[0], self.optimal
        metrics = Metrics(
            initial_iteration=trace[0][0] if trace else None,
            initial_nodes=trace[0][1] if trace else None,
            initial_time_s=trace[0][2] if trace else None,
            initial_cost=trace[0][3] if trace else None,
            optimal_iteration=optimal[0] if optimal else None,
            optimal_nodes=optimal[1] if optimal else None,
            optimal_time_s=optimal[2] if optimal else None,
            iterations=int(st["iteration"]),
            nodes=int(st["nodes"]),
            time_s=elapsed,
            collision_checks=int(st["checks"]),
            rewires=int(st["rewires"]),
            sampler=report,
        )
        trace_array = np.array(trace, dtype=np.float64).reshape(-1, 4)
        grid = self.problem.grid
        trees = tuple(grid.origin + grid.resolution * self.trees.edges(t) for t in range(1 + self.planner.bidirectional))
        if not trace:
            notes.insert(0, f"no solution within the budget ({metrics.iterations} iterations, {elapsed:.2f} s)")
            return PlanResult(Status.NO_SOLUTION, np.empty((0, 3)), np.inf, self.planner.name, metrics, trace_array,
                              "; ".join(notes), seed, trees, interrupted)
        voxel_path = self.work.shown[: int(st["n_shown"])]
        path = grid.origin + grid.resolution * voxel_path
        path[0], path[-1] = self.problem.start, self.problem.goal
        return PlanResult(Status.SOLVED, path, self.planner.cost.path_cost(path), self.planner.name, metrics, trace_array,
                          "; ".join(notes), seed, trees, interrupted)
