"""What the shipped heuristic model costs and what it buys, on hard 64^3 map2 problems.

Run: ``python benchmarks/heuristic_gain.py`` (``--quick``: fewer problems and seeds;
``--stages``: part 1 only; ``--model FILE``: another model than the shipped one, e.g.
the unlowered original to compare in alternating processes).

1. Inference: median wall time of the shipped model's region for a 64^3 map
   (encoding, onnxruntime, resampling and masking), against the dilated A* corridor
   built for the same problem in the same process; then the same split into its
   stages on maps of other shapes (the network always sees its own cube, so only
   pooling, the volume and the sampler's build scale with the map), with one and two
   onnxruntime threads, beside plain numpy passes that compute the same volume and
   sampler (the baseline of the one-pass kernels), and the first call of a fresh session.
2. Gain: iterations and time (inference included) to 1 % of a reference optimum
   (:func:`pierguard.bench.reference.reference_optimum`) for ``pierguard`` with the
   shipped model and ``rrt_star_connect`` (the same B-RRT* with uniform sampling), with
   ``neural_rrt_star`` and the A* corridor oracle for context; medians over problems
   and seeds. The map2 layouts come from integer seeds the dataset builder never uses.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from pierguard.bench.reference import reference_optimum
from pierguard.heuristic.encoding import encode
from pierguard.heuristic.labels import corridor
from pierguard.heuristic.region import network_volume, region_volume
from pierguard.heuristic.runtime import HeuristicModel, shipped_model
from pierguard.planners.api import plan
from pierguard.planners.result import Budget
from pierguard.problems.generate import sample_problems
from pierguard.sampling.samplers import RegionSampler
from pierguard.world import scenes
from pierguard.world.arrays import resample_nearest


def median_time(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        began = time.perf_counter()
        fn()
        times.append(time.perf_counter() - began)
    return float(np.median(times))


def _numpy_sampler_build(problem, volume) -> None:
    """The region sampler's build as numpy passes over the whole map (the baseline its kernel is timed against)."""
    volume = np.asarray(volume, dtype=np.float64)
    assert np.all(np.isfinite(volume)) and not np.any(volume < 0)
    flat = np.flatnonzero((volume > 0) & ~problem.checker.blocked)
    np.cumsum(volume.ravel()[flat]), np.stack(np.unravel_index(flat, volume.shape), axis=1)


STAGES = ("encode", "network", "volume", "sampler", "numpy volume", "numpy sampler")
"""The stages of a region, then the two numpy baselines measured beside them."""


def stages(model, problem, repeats: int = 15) -> dict[str, float]:
    """Median milliseconds of each stage of ``model.heuristic(problem)`` and of building its sampler, and of
    the numpy passes that compute the same (resample then mask; the sampler's build), in the same loop."""
    blocked = problem.checker.blocked
    start, goal = problem.checker.inflated.voxel_of(problem.start), problem.checker.inflated.voxel_of(problem.goal)
    found: dict[str, list[float]] = {}
    for _ in range(repeats):
        marks = [time.perf_counter()]
        e1, e2 = encode(blocked, start, goal, model.grid)
        marks.append(time.perf_counter())
        out = model.run(e1[None], e2[None])[0, 0]
        marks.append(time.perf_counter())
        volume = network_volume(out, blocked, start, goal, model.threshold)
        marks.append(time.perf_counter())
        RegionSampler(problem, volume)
        marks.append(time.perf_counter())
        region_volume(resample_nearest(out, blocked.shape), blocked, start, goal, model.threshold)
        marks.append(time.perf_counter())
        _numpy_sampler_build(problem, volume)
        marks.append(time.perf_counter())
        for name, a, b in zip(STAGES, marks, marks[1:]):
            found.setdefault(name, []).append(1e3 * (b - a))
    return {name: float(np.median(v)) for name, v in found.items()}


def by_shape(load) -> None:
    """Where the region's time goes on maps of several shapes, with 1 and 2 inference threads; ``load(threads)``
    gives a model."""
    print("\nregion stages by map shape, median ms (network input is always the model's cube); total: the first four;")
    print("numpy: the passes the one-pass volume and sampler kernels replaced, timed in the same loop")
    print(f"{'map':<14}{'threads':>8}{'encode':>8}{'network':>9}{'volume':>8}{'sampler':>8}{'total':>8}"
          f"{'numpy volume':>14}{'numpy sampler':>15}")
    for threads in (1, 2):
        model = load(threads)
        for shape in ((64, 64, 64), (64, 64, 24), (128, 128, 32), (128, 128, 128)):
            problem = sample_problems(scenes.map2(1, shape=shape), 1, rng=3, hard=True)[0]
            fresh = load(threads)
            began = time.perf_counter()
            fresh.heuristic(problem)
            first = 1e3 * (time.perf_counter() - began)
            t = stages(model, problem)
            print(f"{'x'.join(map(str, shape)):<14}{threads:>8}" + "".join(f"{t[k]:>{w}.1f}" for k, w in
                  zip(STAGES[:4], (8, 9, 8, 8))) + f"{sum(t[k] for k in STAGES[:4]):>8.1f}"
                  + f"{t['numpy volume']:>14.1f}{t['numpy sampler']:>15.1f}   first call of a fresh session {first:.1f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--stages", action="store_true", help="Only the inference costs (part 1).")
    parser.add_argument("--model", default=None, help="An ONNX model file instead of the shipped model.")
    args = parser.parse_args()
    n_problems, seeds, limit = (2, 3, 5.0) if args.quick else (5, 10, 10.0)
    load = (lambda threads: HeuristicModel(args.model, threads)) if args.model else (lambda threads: shipped_model(threads))
    model = load(2)
    problems = [sample_problems(scenes.map2(m), 1, rng=3, hard=True)[0] for m in range(1, 1 + n_problems)]

    model.heuristic(problems[0])
    t_model = median_time(lambda: model.heuristic(problems[0]), 20)
    t_astar = median_time(lambda: corridor(problems[0]), 20)
    print(f"inference on 64^3 (grid {model.grid}^3): model region {1e3 * t_model:.1f} ms, "
          f"A* corridor {1e3 * t_astar:.1f} ms, ratio corridor/model {t_astar / t_model:.2f}")
    by_shape(load)
    if args.stages:
        return

    rows: dict[str, dict[str, list]] = {}
    for problem in problems:
        target = 1.01 * reference_optimum(problem, seeds=2, seconds=3.0)
        began = time.perf_counter()
        learned = model.heuristic(problem)
        infer = time.perf_counter() - began
        oracle = corridor(problem)
        runs = [("rrt_star_connect", None, 0.0), ("pierguard", learned, infer),
                ("neural_rrt_star", learned, infer), ("pierguard+oracle", oracle, 0.0)]
        for label, volume, extra in runs:
            name = label.split("+")[0]
            row = rows.setdefault(label, {"iterations": [], "time": [], "reached": []})
            for seed in range(seeds):
                result = plan(problem, name, budget=Budget(max_iterations=None, max_time_s=limit, target_cost=target),
                              rng=seed, heuristic=volume)
                reached = result.metrics.optimal_iteration is not None
                row["reached"].append(reached)
                if reached:
                    row["iterations"].append(result.metrics.optimal_iteration)
                    row["time"].append(result.metrics.optimal_time_s + extra)
    print(f"{len(problems)} hard map2 problems x {seeds} seeds, {limit:.0f} s budget, target 1.01 x reference")
    print(f"{'planner':<20}{'reached':>10}{'iter to 1%':>14}{'time to 1% s':>15}")
    med = lambda v: float(np.median(v)) if v else float("nan")
    for label, row in rows.items():
        print(f"{label:<20}{sum(row['reached']):>5}/{len(row['reached']):<4}{med(row['iterations']):>14.0f}{med(row['time']):>15.3f}")
    base, ours = rows["rrt_star_connect"], rows["pierguard"]
    print(f"ratio rrt_star_connect/pierguard: iterations to 1% {med(base['iterations']) / med(ours['iterations']):.1f}x, "
          f"time to 1% {med(base['time']) / med(ours['time']):.1f}x")


if __name__ == "__main__":
    main()
