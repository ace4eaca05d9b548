"""What computing the region beside the planner costs the planner's own thread.

Run: ``python benchmarks/overlap_cost.py [--problem random_boxes-1] [--rounds 5]``.

``pierguard`` computes its region on a worker thread while its trees grow, and draws
``pierguard_unguided``'s samples until the region arrives. On one suite problem, with a
3,000-iteration budget that ends every run before the region arrives, the two grow the
same trees (checked), so any difference in run time is what the worker costs the
planner. The worker's job is, in turn: waiting 20 ms and handing over a precomputed
region (``wait``: the hand-over machinery alone), each stage of the region followed by
that wait (``encode``: pooling and endpoint blobs; ``network``: the shipped model's
inference; ``post``: resampling and thresholding; ``sampler``: building the region
sampler), and the whole region (``region``). Seeds alternate between the jobs; the
median run time of each is printed with its ratio to ``pierguard_unguided``'s.
"""

from __future__ import annotations

import argparse
import functools
import time
from pathlib import Path

import numpy as np

from pierguard.bench.suite import Suite
from pierguard.heuristic.encoding import encode
from pierguard.heuristic.region import region_volume
from pierguard.heuristic.runtime import shipped_model
from pierguard.planners.api import plan
from pierguard.planners.result import Budget
from pierguard.sampling.samplers import RegionSampler
from pierguard.world.arrays import resample_nearest

SUITES = Path(__file__).parent / "suites"
WAIT_S = 0.02


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--problem", default="random_boxes-1", help="a paper or generalisation suite problem")
    parser.add_argument("--rounds", type=int, default=5)
    args = parser.parse_args()
    problems = {p.name: p for s in ("paper", "generalisation") for p in Suite.load(SUITES / f"{s}.toml").problems()}
    problem = problems[args.problem]
    model = shipped_model(threads=1)
    volume = model.heuristic(problem)
    blocked, inflated = problem.checker.blocked, problem.checker.inflated
    ends = inflated.voxel_of(problem.start), inflated.voxel_of(problem.goal)
    inputs = encode(blocked, *ends, model.grid)
    probability = model.run(inputs[0][None], inputs[1][None])[0, 0]

    def then_wait(stage):
        stage()
        time.sleep(WAIT_S)
        return volume

    jobs = {
        "wait": lambda: then_wait(lambda: None),
        "encode": lambda: then_wait(lambda: encode(blocked, *ends, model.grid)),
        "network": lambda: then_wait(lambda: model.run(inputs[0][None], inputs[1][None])),
        "post": lambda: then_wait(lambda: region_volume(resample_nearest(probability, blocked.shape), blocked, *ends,
                                                        model.threshold)),
        "sampler": lambda: then_wait(lambda: RegionSampler(problem, volume)),
        "region": functools.partial(model.heuristic, problem),
    }
    budget = Budget(max_iterations=3000)
    times: dict[str, list[float]] = {"unguided": [], **{name: [] for name in jobs}}
    for seed in range(8 * args.rounds):
        alone = plan(problem, "pierguard_unguided", budget=budget, rng=seed % 8)
        times["unguided"].append(alone.metrics.time_s)
        for name, job in jobs.items():
            run = plan(problem, "pierguard", budget=budget, rng=seed % 8, heuristic=job)
            if "deferred_samples" in run.metrics.sampler or not np.array_equal(run.path, alone.path):
                raise SystemExit(f"{args.problem}: the region arrived within {budget.max_iterations} iterations; "
                                 "pick a problem whose runs are shorter than the region's computation")
            times[name].append(run.metrics.time_s)
    base = float(np.median(times["unguided"]))
    print(f"{args.problem}: 3,000 iterations, the same trees in every pair, {8 * args.rounds} runs each, median")
    for name, values in times.items():
        print(f"  {name:9s} {1e3 * np.median(values):6.2f} ms  {np.median(values) / base:5.2f}x")


if __name__ == "__main__":
    main()
