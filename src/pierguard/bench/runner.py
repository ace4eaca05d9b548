"""Running a suite: cached reference optima, then problems x planners x seeds in parallel, resumable.

An output folder holds

``references.json``
    Per problem: the reference optimum (:func:`pierguard.planners.reference.reference_optimum`),
    how and when it was computed. Computed once; later runs reuse it.
``runs.csv``
    One row per run (:data:`COLUMNS`): the seven paper metrics, totals, collision checks,
    the re-checked path validity and the seed. "Optimal" means reaching
    ``(1 + eps) x reference``; ``eps`` and the target are in every row.
``traces/<problem>.<planner>.<seed>.csv``
    The run's cost over iterations and time.

Rows are appended and flushed one by one; a run killed at any moment and started
again skips the runs already recorded (a torn last line is dropped) and computes the
rest. The region planners use the shipped heuristic model, its inference time being
reported in ``heuristic_time_s`` and included in ``optimal_time_s``.
"""

from __future__ import annotations

import csv
import datetime
import functools
import io
import json
import os
import time
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from pierguard.bench.suite import Suite
from pierguard.fileio import atomic_write_text
from pierguard.planners.api import plan
from pierguard.planners.reference import REFERENCE_PLANNERS, reference_optimum
from pierguard.planners.registry import PLANNERS
from pierguard.planners.result import Budget
from pierguard.problems.problem import Problem
from pierguard.progress import stage_counter

COLUMNS = ("problem", "planner", "seed", "status", "cost", "initial_iteration", "initial_nodes", "initial_time_s",
           "initial_cost", "optimal_iteration", "optimal_nodes", "optimal_time_s", "iterations", "nodes", "time_s",
           "collision_checks", "heuristic_time_s", "path_valid", "reference", "eps", "target")
REFERENCE_SECONDS = 3.0
REFERENCE_SEEDS = 2


def references(suite: Suite, problems: list[Problem], out: Path, progress: Callable[[int], None] | None = None) -> dict:
    """Reference optima of ``problems``, read from ``out/references.json`` or computed and added to it."""
    path = out / "references.json"
    held = json.loads(path.read_text(encoding="utf-8")) if path.exists() else {}
    for problem in problems:
        if problem.name not in held:
            began = time.perf_counter()
            cost = reference_optimum(problem, seeds=REFERENCE_SEEDS, seconds=REFERENCE_SECONDS)
            held[problem.name] = {
                "cost": cost, "straight_line": problem.straight_line_distance,
                "method": f"best of shortcut A* and {REFERENCE_SEEDS} x {REFERENCE_SECONDS:g} s runs of "
                          f"{', '.join(REFERENCE_PLANNERS)}, each shortcut",
                "computed_at": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
                "seconds": round(time.perf_counter() - began, 2),
            }
            atomic_write_text(path, json.dumps(held, indent=1, sort_keys=True))
        if progress is not None:
            progress(1)
    return held


@functools.cache
def _model():
    """The shipped heuristic model, loaded once per worker process."""
    from pierguard.heuristic.runtime import shipped_model

    return shipped_model(threads=1)


def _done(path: Path) -> set[tuple[str, str, int]]:
    if not path.exists():
        return set()
    text = path.read_text(encoding="utf-8")
    if text and not text.endswith("\n"):
        text = text[: text.rfind("\n") + 1]
        path.write_text(text, encoding="utf-8")
    rows = list(csv.DictReader(io.StringIO(text)))
    return {(r["problem"], r["planner"], int(r["seed"])) for r in rows}


def run_one(problem: Problem, planner: str, seed: int, budget: Budget, reference: float, eps: float,
            traces: Path) -> dict:
    """One run as a :data:`COLUMNS` row; its trace is written to ``traces``."""
    heuristic, infer = None, 0.0
    if PLANNERS[planner].needs_heuristic:
        began = time.perf_counter()
        heuristic = _model().heuristic(problem)
        infer = time.perf_counter() - began
    target = (1.0 + eps) * reference
    budget = Budget(max_iterations=budget.max_iterations, max_time_s=budget.max_time_s, target_cost=target)
    result = plan(problem, planner, budget=budget, rng=seed, heuristic=heuristic)
    m = result.metrics
    row = {"problem": problem.name, "planner": planner, "seed": seed, "status": result.status.value,
           "cost": result.cost if result.solved else None, **{k: getattr(m, k) for k in COLUMNS[5:16]},
           "heuristic_time_s": infer,
           "path_valid": bool(result.solved and problem.checker.path_free(result.path)) if result.solved else None,
           "reference": reference, "eps": eps, "target": target}
    if row["optimal_time_s"] is not None:
        row["optimal_time_s"] += infer
    if row["initial_time_s"] is not None:
        row["initial_time_s"] += infer
    buffer = io.StringIO()
    buffer.write("iteration,nodes,time_s,cost\n")
    np.savetxt(buffer, result.trace, fmt="%.6g", delimiter=",")
    atomic_write_text(traces / f"{problem.name}.{planner}.{seed}.csv", buffer.getvalue())
    return row


def _job(args):
    return run_one(*args)


def run_suite(suite: Suite, out: str | os.PathLike, *, jobs: int | None = None,
              progress: Callable[[str, int, int], None] | None = None) -> Path:
    """Run (or resume) ``suite`` into folder ``out``; return the path of ``runs.csv``."""
    out = Path(out)
    (out / "traces").mkdir(parents=True, exist_ok=True)
    problems = suite.problems()
    refs = references(suite, problems, out, stage_counter(progress, "references", len(problems)))
    runs = out / "runs.csv"
    done = _done(runs)
    todo = [(p, name, seed, suite.budget, refs[p.name]["cost"], suite.eps, out / "traces")
            for p in problems for name in suite.planners for seed in range(suite.seeds)
            if (p.name, name, seed) not in done]
    advance = stage_counter(progress, "runs", len(todo)) or (lambda n: None)
    new_file = not runs.exists()
    with open(runs, "a", newline="", encoding="utf-8") as handle:
        writer = csv.DictWriter(handle, fieldnames=COLUMNS)
        if new_file:
            writer.writeheader()
        def record(row: dict) -> None:
            writer.writerow(row)
            handle.flush()
            advance(1)

        jobs = max(1, jobs or os.cpu_count() or 1)
        if jobs == 1:
            for row in map(_job, todo):
                record(row)
        else:
            with ProcessPoolExecutor(max_workers=jobs) as pool:
                for row in pool.map(_job, todo):
                    record(row)
    return runs
