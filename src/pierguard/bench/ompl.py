"""OMPL planners side by side: the same problem, the same inflated grid, our exact re-check.

A suite names them ``ompl:RRTstar``, ``ompl:InformedRRTstar``, ``ompl:RRTConnect``,
``ompl:AORRTC`` and ``ompl:BITstar`` (the ``bench`` extra installs ``ompl`` 2.x).
OMPL plans in continuous voxel coordinates over the map's box; a state is valid when
its voxel is free in the inflated map, and motions are checked by OMPL's discrete
motion validator every 0.1 voxel, the way OMPL users check grids. The returned path
is then re-checked with PierGuard's exact segment test (``path_valid``), which is
stricter: a motion may clip a blocked voxel between two valid checks.

Each run is one ``solve`` stopped by a condition that watches the best cost and the
clock, recording the time, iteration and cost of the first solution and the time
and iteration the cost first reaches the target (AORRTC may go on improving for a
moment after the condition asks it to stop; the first reach is what counts).
RRTConnect is not asymptotically optimal and stops at its first solution. Seeds go to ``ompl.util.RNG.setSeed``
before the planner is built; the same seed gives the same run.
"""

from __future__ import annotations

import atexit
import functools
import os
import time

import numpy as np

from pierguard.collision import traversal
from pierguard.errors import PierGuardError
from pierguard.planners.result import RUN_COLUMNS, Budget
from pierguard.planners.strategies import default_step
from pierguard.problems.problem import Problem
from pierguard.search.shortcut import path_length

OMPL_PLANNERS = ("RRTstar", "InformedRRTstar", "RRTConnect", "AORRTC", "BITstar")
PREFIX = "ompl:"
MOTION_RESOLUTION = 0.1
"""OMPL's motion-check spacing, voxels."""


def is_ompl(name: str) -> bool:
    """Whether a suite planner name is an OMPL planner (``ompl:<name>``)."""
    return name.startswith(PREFIX)


def _quiet_teardown() -> None:
    """Silence standard error for the interpreter's teardown.

    OMPL's nanobind bindings report their own objects as leaked when the interpreter
    exits, hundreds of lines that say nothing about the run; this runs after every
    other exit handler registered later, just before that report.
    """
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, 2)


@functools.cache
def _modules():
    try:
        from ompl import base, geometric, util
    except ImportError:
        raise PierGuardError("OMPL planners need the bench extra: pip install 'pierguard[bench]'") from None
    util.setLogLevel(util.LOG_NONE)
    atexit.register(_quiet_teardown)
    return base, geometric, util


def _setup(problem: Problem, name: str, ob, og):
    """OMPL's space, problem definition and planner ``name`` for ``problem`` over its inflated voxels; also the
    validity check and the start state."""
    grid, blocked = problem.grid, problem.checker.blocked
    space = ob.RealVectorStateSpace(3)
    bounds = ob.RealVectorBounds(3)
    for axis, n in enumerate(grid.shape):
        bounds.setLow(axis, 0.0)
        bounds.setHigh(axis, float(n))
    space.setBounds(bounds)
    si = ob.SpaceInformation(space)
    point = np.zeros((1, 3))

    def valid(state) -> bool:
        point[0, 0], point[0, 1], point[0, 2] = state[0], state[1], state[2]
        return bool(traversal.points_free(blocked, point)[0])

    si.setStateValidityChecker(valid)
    si.setStateValidityCheckingResolution(MOTION_RESOLUTION / space.getMaximumExtent())
    si.setup()
    start, goal = space.allocState(), space.allocState()
    for axis, (s, g) in enumerate(zip(grid.world_to_voxel(problem.start), grid.world_to_voxel(problem.goal))):
        start[axis], goal[axis] = float(s), float(g)
    pdef = ob.ProblemDefinition(si)
    pdef.setStartAndGoalStates(start, goal)
    pdef.setOptimizationObjective(ob.PathLengthOptimizationObjective(si))
    planner = getattr(og, name)(si)
    if hasattr(planner, "setRange"):
        planner.setRange(default_step(problem) / grid.resolution)
    planner.setProblemDefinition(pdef)
    planner.setup()
    return pdef, planner, valid, start


class _Watch:
    """The stop condition of one run: it reads the best cost and the clock, and records the first solution, the
    first reach of the target and every improvement (``seen``, ``trace``)."""

    def __init__(self, name: str, planner, pdef, budget: Budget, target: float, resolution: float) -> None:
        self.name, self.planner, self.pdef, self.budget = name, planner, pdef, budget
        self.target, self.target_voxels, self.resolution = target, target / resolution, resolution
        self.count = getattr(planner, "numIterations", None) or (lambda: None)
        self.seen: dict[str, float] = {}
        self.trace: list[tuple[float, float, float, float]] = []
        self.began = time.perf_counter()

    def best(self) -> float:
        """Length (voxels) of the best solution so far.

        The optimising planners keep it in ``bestCost`` while they run (RRTstar hands
        its path to the problem definition only when ``solve`` returns); RRTConnect
        has none and reads the problem definition.
        """
        if hasattr(self.planner, "bestCost"):
            cost = float(self.planner.bestCost().value())
            return cost if cost < 1e300 else np.inf
        return float(self.pdef.getSolutionPath().length()) if self.pdef.hasExactSolution() else np.inf

    def improved(self, iterations: int | None, now: float, metres: float) -> None:
        if not self.trace or metres < self.trace[-1][3]:
            self.trace.append((np.nan if iterations is None else iterations, np.nan, now, metres))

    def stop(self) -> bool:
        """Whether the run should stop now (OMPL's termination condition)."""
        now = time.perf_counter() - self.began
        cost = self.best()
        iterations = self.count()
        seen, budget = self.seen, self.budget
        if np.isfinite(cost):
            self.improved(iterations, now, cost * self.resolution)
        if np.isfinite(cost) and "initial_time_s" not in seen:
            seen.update(initial_time_s=now, initial_cost=cost * self.resolution, initial_iteration=iterations)
        if np.isfinite(cost) and cost <= self.target_voxels:
            if "optimal_time_s" not in seen:
                seen.update(optimal_time_s=now, optimal_iteration=iterations)
            return True
        if budget.max_iterations is not None and iterations is not None and iterations >= budget.max_iterations:
            return True
        return (budget.max_time_s is not None and now > budget.max_time_s) or (self.name == "RRTConnect"
                                                                               and "initial_time_s" in seen)

    def solved(self, grid, elapsed: float) -> tuple[np.ndarray, float]:
        """The solution's path in metres and its length, recorded as the stop condition records a cost."""
        voxels = np.array([[q[0], q[1], q[2]] for q in self.pdef.getSolutionPath().getStates()])
        path = grid.origin + grid.resolution * voxels
        cost = path_length(path)
        self.improved(self.count(), elapsed, cost)
        if "initial_time_s" not in self.seen:
            self.seen.update(initial_time_s=elapsed, initial_cost=cost, initial_iteration=self.count())
        if "optimal_time_s" not in self.seen and cost <= self.target:
            self.seen.update(optimal_time_s=elapsed, optimal_iteration=self.count())
        return path, cost


def run_ompl(problem: Problem, name: str, seed: int, budget: Budget, target: float) -> tuple[dict, np.ndarray]:
    """One OMPL run: the metrics a suite row holds (metres and seconds, ``None`` where OMPL
    has none) and the cost trace, shape (n, 4): iteration (NaN where OMPL does not count),
    NaN nodes, time and cost at each improvement the stop condition saw.

    Parameters
    ----------
    problem : Problem
    name : str
        One of :data:`OMPL_PLANNERS`, with or without the ``ompl:`` prefix.
    seed : int
    budget : Budget
        Its time limit (and iteration limit, for planners that count iterations).
    target : float
        Cost in metres at which the run counts as optimal and stops.
    """
    ob, og, ou = _modules()
    name = name.removeprefix(PREFIX)
    if name not in OMPL_PLANNERS:
        raise PierGuardError(f"unknown OMPL planner {name!r}; known: {', '.join(OMPL_PLANNERS)}")
    grid = problem.grid
    ou.RNG.setSeed(int(seed) + 1)
    pdef, planner, valid, start = _setup(problem, name, ob, og)
    valid(start)
    watch = _Watch(name, planner, pdef, budget, target, grid.resolution)
    planner.solve(ob.PlannerTerminationCondition(watch.stop))
    elapsed = time.perf_counter() - watch.began
    solved = pdef.hasExactSolution()
    path, cost = watch.solved(grid, elapsed) if solved else (None, None)
    row = {
        "status": "solved" if solved else "no_solution", "cost": cost,
        **{column: watch.seen.get(column) for column in RUN_COLUMNS},  # nodes and checks: OMPL does not count them
        "iterations": watch.count(), "time_s": elapsed, "heuristic_time_s": 0.0, "heuristic_ready_s": None,
        "path_valid": bool(problem.checker.path_free(path)) if solved else None,
    }
    return row, np.array(watch.trace, dtype=np.float64).reshape(-1, 4)


def _child(pipe, args) -> None:
    import faulthandler

    faulthandler.disable()  # a crash is the parent's to record, not a dump on the terminal
    try:
        pipe.send(("done", run_ompl(*args)))
    except PierGuardError as exc:  # bad input: the parent raises it
        pipe.send(("raised", str(exc)))
    except BaseException as exc:  # noqa: BLE001  (OMPL failed inside: std::bad_alloc, a C++ exception)
        pipe.send(("crashed", f"{type(exc).__name__}: {exc}"))
    finally:
        pipe.close()


def run_ompl_isolated(problem: Problem, name: str, seed: int, budget: Budget, target: float) -> tuple[dict, np.ndarray]:
    """:func:`run_ompl` in a forked child process, so that a failure inside OMPL's library (a segmentation fault or a
    ``std::bad_alloc``, both seen with AORRTC on a 10^8-voxel map) ends that run, recorded with status ``crashed``,
    not the whole suite.

    Raises
    ------
    PierGuardError
        When the run raised an error (as :func:`run_ompl` does).
    """
    import multiprocessing

    if "fork" not in multiprocessing.get_all_start_methods():
        return run_ompl(problem, name, seed, budget, target)
    context = multiprocessing.get_context("fork")
    receive, send = context.Pipe(duplex=False)
    child = context.Process(target=_child, args=(send, (problem, name, seed, budget, target)), daemon=True)
    child.start()
    send.close()
    try:
        kind, value = receive.recv()
    except EOFError:  # the child died without a word: a crash in the library
        kind, value = "crashed", None
    child.join()
    if kind == "raised":
        raise PierGuardError(value)
    if kind == "done":
        return value
    fields = {"status": "crashed", "cost": None, **{column: None for column in RUN_COLUMNS}, "iterations": None,
              "time_s": None, "heuristic_time_s": 0.0, "heuristic_ready_s": None, "path_valid": None}
    return fields, np.zeros((0, 4))
