"""Which region leads ``pierguard`` to 1 % soonest: corridors of each label path, and models.

Run: ``python benchmarks/label_paths.py [--model other.onnx ...] [--seeds 8]
[--references results/generalisation/references.json ...]``.

On every problem of the paper and generalisation suites, ``pierguard`` plans with each
region in turn, alternating per seed in one process (3 s runs, seeds from 8, stopped at
1 % of the reference optimum): the corridor of every label path of
:data:`pierguard.heuristic.labels.LABEL_PATHS` (computed before the run and handed
over at once, so only its shape is measured), then the shipped model and each
``--model``, computed while the trees grow as in the suites. It prints the median time
to 1 % and how many runs reached it, and the length of each label path. The reference
optima come from a suite run's ``references.json`` files when given, otherwise they are
computed here (:func:`pierguard.bench.reference.reference_optimum`, 20 s a problem).
"""

from __future__ import annotations

import argparse
import functools
import json
from pathlib import Path

import numpy as np

from pierguard.bench.reference import reference_optimum
from pierguard.bench.suite import Suite
from pierguard.heuristic.labels import LABEL_PATHS, corridor
from pierguard.heuristic.runtime import HeuristicModel, shipped_model
from pierguard.planners.api import plan
from pierguard.planners.result import Budget
from pierguard.search.shortcut import path_length
from pierguard.search.theta import lazy_theta

SUITES = Path(__file__).parent / "suites"


def label_length(problem, name: str) -> float:
    """Length in metres of label path ``name`` between voxel centres: A*'s voxel steps, Lazy Theta*'s corners."""
    inflated = problem.checker.inflated
    if name == "astar":
        return path_length(problem.grid_path(shortcut_path=False).voxels * inflated.resolution)
    found = lazy_theta(inflated.occupancy, inflated.voxel_of(problem.start), inflated.voxel_of(problem.goal))
    return found.cost * inflated.resolution


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--model", action="append", default=[], help="another ONNX model beside the shipped one")
    parser.add_argument("--seeds", type=int, default=8, help="runs per region and problem")
    parser.add_argument("--references", action="append", default=[], help="a suite run's references.json")
    parser.add_argument("--problems", help="comma-separated problem names (default: all)")
    args = parser.parse_args()
    references = {}
    for path in args.references:
        references.update({k: v["cost"] for k, v in json.loads(Path(path).read_text()).items()})
    problems = [p for s in ("paper", "generalisation") for p in Suite.load(SUITES / f"{s}.toml").problems()]
    if args.problems:
        problems = [p for p in problems if p.name in args.problems.split(",")]
    models = {"shipped model": shipped_model(threads=1), **{Path(m).parent.name or m: HeuristicModel(m, threads=1)
                                                            for m in args.model}}
    for problem in problems:
        target = 1.01 * (references.get(problem.name) or reference_optimum(problem, seconds=5.0))
        regions = {f"{name} corridor": functools.partial(lambda volume: volume, corridor(problem, path=name))
                   for name in LABEL_PATHS}
        regions.update({name: functools.partial(model.heuristic, problem) for name, model in models.items()})
        times = {name: [] for name in regions}
        for seed in range(8, 8 + args.seeds):
            for name, region in regions.items():
                run = plan(problem, "pierguard", rng=seed, heuristic=region,
                           budget=Budget(max_iterations=None, max_time_s=3.0, target_cost=target))
                times[name].append(np.inf if run.metrics.optimal_time_s is None else run.metrics.optimal_time_s)
        lengths = ", ".join(f"{name} {label_length(problem, name):.2f} m" for name in LABEL_PATHS)
        print(f"{problem.name} (label paths: {lengths})")
        for name, found in times.items():
            reached = int(np.isfinite(found).sum())
            median = np.median(found)
            shown = f"{median:7.3f} s" if np.isfinite(median) else "  never  "
            print(f"  {name:24s} median time to 1 % {shown}, {reached}/{len(found)} reached", flush=True)


if __name__ == "__main__":
    main()
