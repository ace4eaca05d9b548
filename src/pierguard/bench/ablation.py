"""The loss ablation of PierGuard (Sec. V.C, Table II): four losses, one budget, the same problems.

Each of ``bce``, ``path``, ``haus`` and ``total`` is trained with the same
configuration but its loss (runs in ``out/<loss>``, each resumable), then measured by

* connectivity on the held-out split (see :mod:`pierguard.heuristic.train`), and
* PierGuard's initial and optimal iteration with that model's region on the first
  ``problems`` test problems of the map-1 family (the paper's Map 1), ``seeds`` runs
  each. "Optimal" is reaching 1.01 x a reference: the best of the shortcut A* path and
  one run of :data:`REFERENCE_ITERATIONS` iterations of each reference planner, shortcut
  (:func:`pierguard.bench.reference.reference_optimum`). Runs that miss it within
  ``max_iterations`` count in ``optimal_reached``, not in the mean.

A fifth row, ``none``, plans the same runs with no region at all
(:data:`~pierguard.planners.registry.MODEL_FREE`, the recipe ``pierguard`` samples
while its region is computed), so the table shows what each trained region buys.
"""

from __future__ import annotations

import dataclasses
import json
import os
from collections.abc import Callable
from pathlib import Path

import numpy as np

from pierguard.bench.reference import reference_optimum
from pierguard.fileio import atomic_write_text
from pierguard.heuristic import dataset as ds
from pierguard.heuristic.losses import LOSSES
from pierguard.heuristic.runtime import HeuristicModel
from pierguard.heuristic.train import TrainConfig, train
from pierguard.planners.api import plan
from pierguard.planners.registry import MODEL_FREE
from pierguard.planners.result import Budget
from pierguard.problems.problem import Problem
from pierguard.workers import Workers
from pierguard.world.grid import OccupancyGrid

OPTIMAL_FACTOR = 1.01
REFERENCE_ITERATIONS = 30000
LABELS = {"bce": "L_BCE", "path": "L_path", "haus": "L_haus", "total": "L_total", "none": "no region"}


@dataclasses.dataclass(frozen=True)
class AblationSpec:
    """What the ablation measures: the first ``problems`` test problems of ``family`` (None: any), ``seeds`` runs each
    of at most ``max_iterations`` iterations."""

    problems: int = 10
    seeds: int = 5
    max_iterations: int = 20000
    family: str | None = "map1"


def held_out_problems(folder: str | os.PathLike, count: int, family: str | None = "map1") -> list[Problem]:
    """The first ``count`` test problems of ``family`` (None: any) as problems on the stored inflated maps."""
    spec = ds.read_manifest(folder)["spec"]
    found = []
    for sample in ds.iter_samples(folder, "test"):
        if family is not None and sample.family != family:
            continue
        grid = OccupancyGrid(sample.blocked, spec["resolution"])
        start, goal = grid.index_to_world(sample.start), grid.index_to_world(sample.goal)
        found.append(Problem(grid, start, goal, 0.0, f"{sample.family}-{sample.map_index}"))
        if len(found) == count:
            break
    return found


def reference_cost(problem: Problem) -> float:
    """The reference optimum of one ablation problem (see the module notes)."""
    return reference_optimum(problem, seeds=1, seconds=None, max_iterations=REFERENCE_ITERATIONS)


def planning_metrics(model: HeuristicModel | None, problems: list[Problem], targets: list[float], seeds: int,
                     max_iterations: int) -> dict:
    """Mean initial and optimal iteration of ``pierguard`` with ``model``'s region (None: of
    :data:`~pierguard.planners.registry.MODEL_FREE`, no region)."""
    initial, optimal, runs = [], [], 0
    planner = "pierguard" if model is not None else MODEL_FREE
    for problem, target in zip(problems, targets):
        volume = model.heuristic(problem) if model is not None else None
        for seed in range(seeds):
            result = plan(problem, planner, budget=Budget(max_iterations=max_iterations, target_cost=target),
                          rng=seed, heuristic=volume)
            runs += 1
            if result.metrics.initial_iteration is not None:
                initial.append(result.metrics.initial_iteration)
            if result.metrics.optimal_iteration is not None:
                optimal.append(result.metrics.optimal_iteration)
    mean = lambda values: float(np.mean(values)) if values else None
    return {"initial_iteration": mean(initial), "optimal_iteration": mean(optimal),
            "solved": len(initial) / runs, "optimal_reached": len(optimal) / runs, "runs": runs}


def run_ablation(data: str | os.PathLike, config: TrainConfig, out: str | os.PathLike, *,
                 spec: AblationSpec = AblationSpec(), progress: Callable[[str, int, int], None] | None = None,
                 jobs: int = 1, ray: str | None = None, **options) -> list[dict]:
    """Train the four variants (or resume them), measure them and the run with no region; write ``ablation.json``
    and ``ablation.md``. ``options`` are fields of ``spec`` given one by one (``problems=1``, ``seeds=2``); they
    replace the spec's.

    With ``jobs > 1`` or ``ray`` the variants train and plan side by side, on local processes or on Ray's workers
    (:class:`pierguard.workers.Workers`); each variant's folder under ``out`` must then be on storage its worker
    sees (it resumes from it). Training and planning are seeded, so the rows are those of a sequential run.
    """
    out = Path(out)
    spec = dataclasses.replace(spec, **options)
    seeds, max_iterations = spec.seeds, spec.max_iterations
    chosen = held_out_problems(data, spec.problems, spec.family)
    targets = [OPTIMAL_FACTOR * reference_cost(p) for p in chosen]
    common = (str(data), config, str(out), chosen, targets, seeds, max_iterations)
    inline = jobs == 1 and ray is None
    with Workers(jobs, ray) as workers:
        rows = list(workers.imap(_variant, [(kind, *common, progress if inline else None) for kind in (*LOSSES, "none")]))
    report = {"problems": [p.name for p in chosen], "targets": targets, "seeds": seeds,
              "max_iterations": max_iterations, "config": config.to_dict(), "rows": rows}
    atomic_write_text(out / "ablation.json", json.dumps(report, indent=1))
    atomic_write_text(out / "ablation.md", ablation_table(rows))
    return rows


def _variant(job: tuple) -> dict:
    """One row of the ablation: train the variant ``kind`` (resumed from its folder) and measure it ("none": no
    region)."""
    kind, data, config, out, chosen, targets, seeds, max_iterations, progress = job
    if kind == "none":
        return {"loss": "none", "connectivity": None, "iou": None, "epochs": 0,
                **planning_metrics(None, chosen, targets, seeds, max_iterations)}
    variant = dataclasses.replace(config, loss=dataclasses.replace(config.loss, kind=kind))
    history = train(data, variant, Path(out) / kind, resume=True, progress=progress)
    model = HeuristicModel(Path(out) / kind / "model.onnx")
    return {"loss": kind, "connectivity": history[-1]["connectivity"], "iou": history[-1]["iou"],
            "epochs": history[-1]["epoch"], **planning_metrics(model, chosen, targets, seeds, max_iterations)}


def ablation_table(rows: list[dict]) -> str:
    """The paper's ablation table as Markdown."""
    fmt = lambda v, spec: "not reached" if v is None else format(v, spec)
    lines = ["| Method | Connectivity | Initial Iteration | Optimal Iteration | optimum reached |",
             "|---|---|---|---|---|"]
    for row in rows:
        connectivity = "-" if row["connectivity"] is None else f"{100 * row['connectivity']:.1f} %"
        lines.append(f"| {LABELS[row['loss']]} | {connectivity} | {fmt(row['initial_iteration'], '.1f')} | "
                     f"{fmt(row['optimal_iteration'], '.1f')} | {100 * row['optimal_reached']:.0f} % |")
    return "\n".join(lines) + "\n"
