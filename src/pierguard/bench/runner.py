"""Running a suite: cached reference optima, then problems x planners x seeds in parallel, resumable.

An output folder holds

``references.json``
    Per problem: the reference optimum (:func:`pierguard.bench.reference.reference_optimum`),
    how and when it was computed. Later runs reuse it while the problem and the way it is
    computed stay the same.
``runs.csv``
    One row per run (:data:`COLUMNS`): the seven paper metrics, totals, collision checks,
    the re-checked path validity and the seed. "Optimal" means reaching
    ``(1 + eps) x reference``; ``eps`` and the target are in every row.
``traces/<problem>.<planner>.<seed>.csv``
    The run's cost over iterations and time (:func:`trace_path`).
``sessions.json``
    Every invocation that ran into the folder: when, with how many workers, on what
    machine, with which versions (and ``git describe`` of a source checkout).

Rows are appended and flushed one by one; a run killed at any moment and started
again skips the runs already recorded (a torn last line is dropped) and computes the
rest. Every run goes through the planning pipeline of ``pierguard plan``
(:func:`pierguard.planners.route.plan_leg`): a region planner's heuristic (its recipe's
``heuristic_source``: the shipped model, or the A* corridor) is computed on a worker thread
while the trees grow and sampled from :data:`~pierguard.planners.route.SWITCH_AFTER`
samples on, the search waiting there for it if need be, so a row is fixed by its seed. The
planner's clock runs from before the inference starts, so every time column includes it;
``heuristic_time_s`` is the inference's own duration and ``heuristic_ready_s`` when the
region took over (empty when the run ended first).
"""

from __future__ import annotations

import csv
import datetime
import functools
import hashlib
import io
import json
import os
import platform
import subprocess
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from pierguard.bench.ompl import is_ompl, run_ompl_isolated
from pierguard.bench.reference import reference_method, reference_optimum
from pierguard.bench.suite import Suite
from pierguard.fileio import atomic_write_text
from pierguard.heuristic.resolve import heuristic_source
from pierguard.planners.registry import PlannerSpec, resolve
from pierguard.planners.result import RUN_COLUMNS, Budget
from pierguard.planners.route import SWITCH_AFTER, RouteOptions, plan_leg
from pierguard.problems.problem import Problem
from pierguard.progress import stage_counter
from pierguard.workers import Workers
from pierguard.world.grid import OccupancyGrid

COLUMNS = ("problem", "planner", "seed", "status", "cost", *RUN_COLUMNS, "heuristic_time_s", "heuristic_ready_s", "path_valid", "reference",
           "eps", "target")


def fingerprint(problem: Problem) -> str:
    """SHA-256 of a problem's map, end points and clearance: a cached reference is reused only for the same problem."""
    grid = problem.grid
    digest = hashlib.sha256(np.packbits(grid.occupancy).tobytes())
    digest.update(np.array([*grid.shape, grid.resolution, *grid.origin, *problem.start, *problem.goal,
                            problem.clearance], dtype=np.float64).tobytes())
    return digest.hexdigest()


def references(suite: Suite, problems: list[Problem], out: Path, progress: Callable[[int], None] | None = None) -> dict:
    """Reference optima of ``problems``, read from ``out/references.json`` or computed and added to it.

    An entry is recomputed when its problem's :func:`fingerprint` or the way it is computed (the suite's
    reference seeds and seconds, :func:`~pierguard.bench.reference.reference_method`) has changed.
    """
    path = out / "references.json"
    held = json.loads(path.read_text(encoding="utf-8")) if path.exists() else {}
    seeds, seconds = suite.reference_seeds, suite.reference_seconds
    method = reference_method(seeds, seconds)
    for problem in problems:
        key = fingerprint(problem)
        entry = held.get(problem.name, {})
        if entry.get("fingerprint") != key or entry.get("method") != method:
            began = time.perf_counter()
            cost = reference_optimum(problem, seeds=seeds, seconds=seconds)
            held[problem.name] = {
                "cost": cost, "straight_line": problem.straight_line_distance, "fingerprint": key, "method": method,
                "computed_at": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
                "seconds": round(time.perf_counter() - began, 2),
            }
            atomic_write_text(path, json.dumps(held, indent=1, sort_keys=True))
        if progress is not None:
            progress(1)
    return held


def _options(spec: PlannerSpec, budget: Budget, seed: int, threads: int, switch_after: int = SWITCH_AFTER) -> RouteOptions:
    """The planning pipeline's options for a recipe: its own heuristic source (the shipped model on ``threads``
    inference threads, or the A* corridor) when it samples a region, switched to at ``switch_after`` samples."""
    source = _source(spec.heuristic_source, threads) if spec.needs_heuristic else None
    return RouteOptions(spec, budget, seed, source, switch_after=switch_after)


@functools.cache
def _source(name: str, threads: int):
    """:func:`~pierguard.heuristic.resolve.heuristic_source`, loaded once per worker process."""
    return heuristic_source(name, threads)


@functools.cache
def _warmed(planner: str | PlannerSpec, threads: int = 1) -> None:
    """Run ``planner`` (a name or a recipe) once, once per worker process, on a small room with a pillar, its
    region waited for.

    A kernel is compiled, or loaded from numba's cache, on its first call in a process.
    The planners' clocks leave that out, but a region is computed on the worker thread
    while the clock runs, so without this the first timed run of a region planner would
    pay for compiling its region's kernels (the corridor's A* search, the region
    sampler's build) and for the first inference of a fresh onnxruntime session,
    slower than every later one.
    """
    blocked = np.zeros((8, 8, 8), bool)
    blocked[3:5, 3:5, :] = True
    room = Problem(OccupancyGrid(blocked, 1.0), (0.5, 0.5, 0.5), (7.5, 7.5, 7.5), clearance=0.0)
    spec = resolve(planner)
    options = _options(spec, Budget(max_iterations=500), 0, threads, switch_after=0)
    if spec.needs_heuristic and spec.heuristic_source == "model":  # the tiled region's kernels too
        hall = Problem(OccupancyGrid(np.zeros((80, 8, 8), bool), 1.0), (0.5, 4.5, 4.5), (79.5, 4.5, 4.5), clearance=0.0)
        options.heuristic(hall)
    plan_leg(room, options)


def _done(path: Path) -> set[tuple[str, str, int]]:
    if not path.exists():
        return set()
    text = path.read_text(encoding="utf-8")
    if text and not text.endswith("\n"):
        text = text[: text.rfind("\n") + 1]
        path.write_text(text, encoding="utf-8")
    rows = list(csv.DictReader(io.StringIO(text)))
    return {(r["problem"], r["planner"], int(r["seed"])) for r in rows}


def run_one(problem: Problem, planner: str | PlannerSpec, seed: int, budget: Budget, reference: float, eps: float,
            traces: Path, threads: int = 1) -> dict:
    """One run as a :data:`COLUMNS` row; its trace is written to ``traces``; ``threads``
    are the inference threads of the heuristic model (the planners run on one).
    ``planner`` is a registered name, an OMPL name (``ompl:X``) or a recipe of one's own
    (:class:`~pierguard.planners.registry.PlannerSpec`), recorded by its name.

    The inflated map is built before any clock starts: it is the problem's set-up,
    shared by every planner, OMPL's included; so are the planner's kernels
    (:func:`_warmed`).
    """
    row, trace = run_traced(problem, planner, seed, budget, reference, eps, threads)
    _write_trace(trace_path(traces, problem.name, row["planner"], seed), trace)
    return row


def run_traced(problem: Problem, planner: str | PlannerSpec, seed: int, budget: Budget, reference: float, eps: float,
               threads: int = 1) -> tuple[dict, np.ndarray]:
    """:func:`run_one`'s row and its trace (k, 4): iteration, nodes, time, cost; nothing written."""
    target = (1.0 + eps) * reference
    problem.checker.blocked
    if isinstance(planner, str) and is_ompl(planner):
        fields, trace = run_ompl_isolated(problem, planner, seed, budget, target)
        row = {"problem": problem.name, "planner": planner, "seed": seed, **fields,
               "reference": reference, "eps": eps, "target": target}
        return row, trace
    spec = resolve(planner)
    _warmed(spec, threads)
    budget = Budget(max_iterations=budget.max_iterations, max_time_s=budget.max_time_s, target_cost=target)
    result = plan_leg(problem, _options(spec, budget, seed, threads))
    m = result.metrics
    row = {"problem": problem.name, "planner": spec.name, "seed": seed, "status": result.status.value,
           "cost": result.cost if result.solved else None, **{k: getattr(m, k) for k in RUN_COLUMNS},
           "heuristic_time_s": m.sampler.get("deferred_build_s", 0.0), "heuristic_ready_s": m.sampler.get("deferred_ready_s"),
           "path_valid": problem.checker.path_free(result.path) if result.solved else None,
           "reference": reference, "eps": eps, "target": target}
    return row, result.trace


def trace_path(traces: Path, problem: str, planner: str, seed: int | str) -> Path:
    """Where the trace of one run lives (``ompl:X`` is written ``ompl-X``)."""
    return Path(traces) / f"{problem}.{planner.replace(':', '-')}.{seed}.csv"


def _write_trace(path: Path, trace: np.ndarray) -> None:
    buffer = io.StringIO()
    buffer.write("iteration,nodes,time_s,cost\n")
    np.savetxt(buffer, trace, fmt="%.6g", delimiter=",")
    atomic_write_text(path, buffer.getvalue())


def _job(args):
    return run_traced(*args)


def _versions() -> dict:
    from importlib import metadata

    found = {"python": platform.python_version()}
    for name in ("pierguard", "numpy", "numba", "onnxruntime", "ompl"):
        try:
            found[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            continue
    try:
        found["git"] = subprocess.run(["git", "describe", "--always", "--dirty"], capture_output=True, text=True,
                                      check=True, cwd=Path(__file__).parent).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        pass
    return found


def _record_session(out: Path, suite: Suite, jobs: int, threads: int) -> None:
    """Append this invocation (time, suite, workers, machine, versions) to ``out/sessions.json``."""
    path = out / "sessions.json"
    held = json.loads(path.read_text(encoding="utf-8")) if path.exists() else []
    held.append({"started_at": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
                 "suite": suite.name, "jobs": jobs, "inference_threads": threads, "cores": os.cpu_count(),
                 "machine": platform.platform(), "processor": platform.processor(), "versions": _versions()})
    atomic_write_text(path, json.dumps(held, indent=1))


def run_suite(suite: Suite, out: str | os.PathLike, *, jobs: int | None = None,
              progress: Callable[[str, int, int], None] | None = None, ray: str | None = None) -> Path:
    """Run (or resume) ``suite`` into folder ``out`` on ``jobs`` worker processes (all cores
    by default; the heuristic model, computed while the planner runs, gets the cores left over
    beside each worker's planner, at least one thread); return the path of ``runs.csv``.

    The runs go problem by problem, seed by seed, every planner's run of a seed back to back, so
    a drift of the machine's speed over minutes falls on all the planners of a problem alike
    instead of on one planner's block of seeds. With ``ray`` (:class:`pierguard.workers.Workers`) the runs go to
    Ray's workers; rows and traces come back and are written here, in the same order."""
    out = Path(out)
    cores = os.cpu_count() or 1
    jobs = None if ray is not None and not jobs else max(1, jobs or cores)  # Ray without --jobs: the cluster's CPUs
    threads = max(1, cores // (jobs or cores) - 1)  # a region built while a planner runs leaves that planner its core
    (out / "traces").mkdir(parents=True, exist_ok=True)
    problems = suite.problems()
    refs = references(suite, problems, out, stage_counter(progress, "references", len(problems)))
    runs = out / "runs.csv"
    done = _done(runs)
    _record_session(out, suite, jobs, threads)
    todo = [(p, name, seed, suite.budget, refs[p.name]["cost"], suite.eps, threads)
            for p in problems for seed in range(suite.seeds) for name in suite.planners
            if (p.name, name, seed) not in done]
    advance = stage_counter(progress, "runs", len(todo)) or (lambda n: None)
    new_file = not runs.exists()
    with open(runs, "a", newline="", encoding="utf-8") as handle:
        writer = csv.DictWriter(handle, fieldnames=COLUMNS)
        if new_file:
            writer.writeheader()
        def record(row: dict, trace: np.ndarray) -> None:
            _write_trace(trace_path(out / "traces", row["problem"], row["planner"], row["seed"]), trace)
            writer.writerow(row)
            handle.flush()
            advance(1)

        with Workers(jobs, ray) as workers:
            for row, trace in workers.imap(_job, todo):
                record(row, trace)
    return runs
