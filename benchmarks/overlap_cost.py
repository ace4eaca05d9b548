"""What computing the region beside the planner costs the planner's own thread.

Run: ``python benchmarks/overlap_cost.py [--problem random_boxes-1] [--rounds 5] [--contend]``.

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

``--contend`` asks why: ``pierguard_unguided`` plans the same 3,000 iterations while
another thread runs one load without pause: nothing (``idle``), an integer loop
(``integer``), a floating-point multiply-add loop over 16 KB, which never leaves the
core's first-level cache (``fma``), a copy of a 64 MB array (``stream``: memory
bandwidth) or the shipped model's inference (``network``). Each compiled load releases
the GIL. A load that touches no memory yet costs the planner as much as the network
points at the core's shared execution units, not at cache or memory.
"""

from __future__ import annotations

import argparse
import functools
import threading
import time
from pathlib import Path

import numpy as np
from numba import njit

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


@njit(nogil=True, cache=True)
def integer_load(n):
    """``n`` steps of a linear congruential generator: integer work, no memory."""
    x = 0
    for _ in range(n):
        x = (x * 1103515245 + 12345) & 0xFFFFFFFF
    return x


@njit(nogil=True, cache=True, fastmath=True)
def fma_load(values, repeats):
    """Multiply-adds over ``values`` (float32, small enough for the first-level cache), ``repeats`` times."""
    total = np.float32(0.0)
    for _ in range(repeats):
        for v in values:
            total += v * v + np.float32(1.0001)
    return total


def contention(problem, model, rounds: int) -> None:
    """Median time of ``pierguard_unguided``'s 3,000 iterations beside each continuous load."""
    blocked = problem.checker.blocked
    ends = problem.checker.inflated.voxel_of(problem.start), problem.checker.inflated.voxel_of(problem.goal)
    e1, e2 = encode(blocked, *ends, model.grid)
    small = np.random.default_rng(0).random(4096, dtype=np.float32)
    big, copy = np.ones(1 << 24, np.float32), np.empty(1 << 24, np.float32)
    integer_load(10)
    fma_load(small, 1)
    loads = {
        "idle": None,
        "integer": lambda: integer_load(5_000_000),
        "fma": lambda: fma_load(small, 200),
        "stream": lambda: np.copyto(copy, big),
        "network": lambda: model.run(e1[None], e2[None]),
    }
    budget = Budget(max_iterations=3000)
    plan(problem, "pierguard_unguided", budget=budget, rng=0)
    times: dict[str, list[float]] = {name: [] for name in loads}
    for round_ in range(rounds):
        for name in loads if round_ % 2 == 0 else reversed(loads):
            load, stop = loads[name], threading.Event()

            def spin(load=load, stop=stop):
                while not stop.is_set():
                    load()

            worker = threading.Thread(target=spin) if load else None
            if worker:
                worker.start()
                time.sleep(0.05)
            for seed in range(8):
                times[name].append(plan(problem, "pierguard_unguided", budget=budget, rng=seed).metrics.time_s)
            stop.set()
            if worker:
                worker.join()
    base = float(np.median(times["idle"]))
    print(f"{problem.name}: pierguard_unguided, 3,000 iterations beside a continuous load, {8 * rounds} runs each, median")
    for name, values in times.items():
        print(f"  {name:8s} {1e3 * np.median(values):6.2f} ms  {np.median(values) / base:5.2f}x")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--problem", default="random_boxes-1", help="a paper or generalisation suite problem")
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--contend", action="store_true", help="time the planner beside continuous loads instead")
    args = parser.parse_args()
    problems = {p.name: p for s in ("paper", "generalisation") for p in Suite.load(SUITES / f"{s}.toml").problems()}
    problem = problems[args.problem]
    model = shipped_model(threads=1)
    if args.contend:
        contention(problem, model, args.rounds)
        return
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
