"""Speed of the nine planners on a hard 64^3 map2 problem, with OMPL side by side.

Run: ``python benchmarks/planner_speed.py`` (``--quick`` for fewer seeds and less time;
OMPL columns need ``pip install -e ".[bench]"``).

Per planner, over several seeds: iterations per second, median time to the first
solution and median time to 1 % of a reference optimum (the best cost of long
informed runs, never worse than shortcut A*). The region-based planners sample the
problem's A* corridor dilated by 4 voxels here, an oracle stand-in that keeps the figures
independent of the shipped model, so they are an upper bound on what a network gives.

OMPL runs the same problem through :mod:`pierguard.bench.ompl` (validity on the same
inflated grid, motion checks every 0.1 voxel, paths re-checked with PierGuard's exact
checker, first solution and 1 % target recorded as they happen).
Finally the wall time of ``pierguard plan`` on the demo is measured with a cold and
a warm numba cache.

``--against SRC`` instead compares iterations per second of this checkout with another
one's ``src`` folder (e.g. a ``git worktree`` of the previous commit): one process per
checkout, every run made by both in turn, so a kernel change is judged on the same
machine at the same moment, run against run: ``python benchmarks/planner_speed.py
--against /tmp/old/src``. ``--cold-against SRC`` compares the cold and warm ``pierguard plan``
wall times the same way (two rounds).

``--work`` says where an iteration's time goes, early and late in a run (20,000 and
60,000 iterations on the same problem, the A* corridor as region): per planner its
iterations/s, the tree nodes its iterations add, its segment checks and rewires per
iteration, and its time per node added, each against RRT*-Connect's in the same
command. An iteration whose sample the cost bound discards is cheap and adds nothing,
so iterations/s alone ranks planners by how many of their samples are wasted; time per
node added compares the work each planner does with what it keeps.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

from pierguard.bench.ompl import OMPL_PLANNERS, run_ompl
from pierguard.bench.reference import reference_optimum
from pierguard.heuristic.labels import corridor
from pierguard.planners.api import plan
from pierguard.planners.registry import PLANNERS
from pierguard.planners.result import Budget
from pierguard.problems.generate import sample_problems
from pierguard.world import scenes

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from paired import Worker, in_turn  # noqa: E402


def speed_problem():
    """The hard 64^3 map2 problem every in-process measurement here plans (seed 3; ``RATE_WORKER`` spells it too)."""
    return sample_problems(scenes.map2(1, shape=(64, 64, 64)), 1, rng=3, hard=True)[0]


def ours(problem, target, seeds, time_limit):
    rows = {}
    heuristic = corridor(problem)
    for name, spec in PLANNERS.items():
        h = heuristic if spec.needs_heuristic else None
        rates, firsts, optimals = [], [], []
        for seed in range(seeds):
            rate_run = plan(problem, name, budget=Budget(max_iterations=20_000), rng=seed, heuristic=h)
            rates.append(rate_run.metrics.iterations / rate_run.metrics.time_s)
            run = plan(problem, name, budget=Budget(max_iterations=None, max_time_s=time_limit, target_cost=target), rng=seed, heuristic=h)
            firsts.append(run.metrics.initial_time_s if run.metrics.initial_time_s is not None else np.inf)
            optimals.append(run.metrics.optimal_time_s if run.metrics.optimal_time_s is not None else np.inf)
        rows[name] = (float(np.median(rates)), float(np.median(firsts)), float(np.median(optimals)), int(np.sum(np.isfinite(optimals))))
    return rows


def ompl_rows(problem, target, seeds, time_limit):
    """OMPL 2.x planners on the same problem (:mod:`pierguard.bench.ompl`); None when OMPL is not installed."""
    try:
        import ompl  # noqa: F401
    except ImportError:
        return None
    rows = {}
    for name in OMPL_PLANNERS:
        rates, firsts, optimals, colliding, paths = [], [], [], 0, 0
        for seed in range(seeds):
            row, _ = run_ompl(problem, name, seed, Budget(max_iterations=None, max_time_s=time_limit), target)
            firsts.append(np.inf if row["initial_time_s"] is None else row["initial_time_s"])
            optimals.append(np.inf if row["optimal_time_s"] is None else row["optimal_time_s"])
            if row["iterations"]:
                rates.append(row["iterations"] / row["time_s"])
            if row["path_valid"] is not None:
                paths += 1
                colliding += int(not row["path_valid"])
        rows[name] = (float(np.median(rates)) if rates else np.nan, float(np.median(firsts)), float(np.median(optimals)),
                      int(np.sum(np.isfinite(optimals))), colliding, paths)
    return rows


def _times_over(other: float, mine: float) -> str:
    """``other`` / ``mine`` for median times to 1 % where either may be infinite (not reached)."""
    if not np.isfinite(mine):
        return "neither reaches 1 %" if not np.isfinite(other) else "0 (ours never reaches 1 %)"
    return "inf (never reaches 1 %)" if not np.isfinite(other) else f"{other / mine:.2f}x"


def plan_wall_time(src: str | None = None) -> tuple[float, float]:
    """Wall time of ``pierguard plan`` on the demo with a cold, then a warm, numba cache
    (the installed package, or the one in ``src``)."""
    with tempfile.TemporaryDirectory() as folder:
        env = {**os.environ, "NUMBA_CACHE_DIR": os.path.join(folder, "numba-cache"),
               **({"PYTHONPATH": src} if src else {})}
        demo = os.path.join(folder, "demo.npz")
        subprocess.run([sys.executable, "-m", "pierguard", "generate", "demo", "-o", demo], check=True,
                       capture_output=True, env=env)
        problem = sample_problems(scenes.demo_pier(), 1, scenes.DEMO_SEED, hard=True, min_separation=0.6)[0]
        command = [sys.executable, "-m", "pierguard", "plan", demo, "--start", *map(str, problem.start), "--goal", *map(str, problem.goal), "--json"]
        times = []
        for _ in range(2):
            began = time.perf_counter()
            subprocess.run(command, check=True, capture_output=True, env=env)
            times.append(time.perf_counter() - began)
    return times[0], times[1]


RATE_WORKER = """
import json, sys
from pierguard.heuristic.labels import corridor
from pierguard.planners.api import plan
from pierguard.planners.registry import PLANNERS
from pierguard.planners.result import Budget
from pierguard.problems.generate import sample_problems
from pierguard.world import scenes
problem = sample_problems(scenes.map2(1, shape=(64, 64, 64)), 1, rng=3, hard=True)[0]
heuristic = corridor(problem)
warm = set()
print(json.dumps(list(PLANNERS)), flush=True)
for line in sys.stdin:
    name, seed, iterations = json.loads(line)
    h = heuristic if PLANNERS[name].needs_heuristic else None
    if name not in warm:
        plan(problem, name, budget=Budget(max_iterations=200), rng=0, heuristic=h)
        warm.add(name)
    run = plan(problem, name, budget=Budget(max_iterations=iterations), rng=seed, heuristic=h)
    print(json.dumps([run.metrics.iterations / run.metrics.time_s, run.cost]), flush=True)
"""
"""A :class:`paired.Worker` script that plans ``speed_problem()`` (spelt out again: it runs another checkout's code):
``[planner, seed, iterations]`` in, ``[iterations/s, cost]`` out; its first line lists its planners."""


HERE_SRC = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "src")
"""This checkout's ``src`` folder."""


def compare(other_src: str, rounds: int, seeds: int, iterations: int = 20_000) -> None:
    """Every planner's iterations/s here and in ``other_src``, paired run by run.

    One long-lived process per checkout (:mod:`paired`); each run (planner, seed) is
    made in both, the two taking turns which goes first, so a drift of the machine's
    speed falls on both alike. Printed: the median over the runs of each checkout's iterations/s, and the
    median of the paired ratios with its 10-90 % range; whether every pair found the
    same path cost (the same run, when a change keeps the samples and trees).
    """
    here, other = Worker(RATE_WORKER, HERE_SRC), Worker(RATE_WORKER, other_src)
    names = [name for name in here.names if name in other.names]
    rates: dict[str, list[tuple[float, float]]] = {name: [] for name in names}
    same = {name: True for name in names}
    for r in range(rounds):
        for name in names:
            for seed in range(seeds):
                (mine, cost), (theirs, their_cost) = in_turn(here, other, r + seed, name, seed, iterations)
                rates[name].append((mine, theirs))
                same[name] &= cost == their_cost
        print(f"round {r + 1}/{rounds} done", file=sys.stderr)
    here.close()
    other.close()
    print(f"iterations/s, {iterations:,}-iteration runs on map2 64^3 (seed-3 problem), {rounds} rounds x {seeds} seeds, "
          "each run made by both checkouts in turn; medians, and the paired ratio's 10-90 % range")
    print(f"{'planner':20s} {'this':>10s} {'other':>10s} {'ratio':>6s} {'range':>11s} {'same runs':>9s}")
    for name in names:
        pairs = np.array(rates[name])
        ratio = pairs[:, 0] / pairs[:, 1]
        low, high = np.percentile(ratio, [10, 90])
        print(f"{name:20s} {np.median(pairs[:, 0]):10,.0f} {np.median(pairs[:, 1]):10,.0f} {np.median(ratio):6.2f} "
              f"{low:5.2f}-{high:4.2f} {'yes' if same[name] else 'no':>9s}")


def _alternating(round_: int, this: tuple[str, str], other: tuple[str, str]) -> tuple[tuple[str, str], ...]:
    """The two ``(label, src)`` pairs in round ``round_``'s order: the other checkout first in even rounds."""
    return (other, this) if round_ % 2 == 0 else (this, other)


WORK_BUDGETS = (20_000, 60_000)
"""Iterations of the runs ``--work`` measures: early and late in a run."""


def work(seeds: int) -> None:
    """Per planner and budget: iterations/s, nodes added, checks and rewires per iteration, time per node added."""
    problem = speed_problem()
    heuristic = corridor(problem)
    rows: dict[tuple[str, int], np.ndarray] = {}
    for name, spec in PLANNERS.items():
        h = heuristic if spec.needs_heuristic else None
        plan(problem, name, budget=Budget(max_iterations=200), rng=0, heuristic=h)
        for iterations in WORK_BUDGETS:
            runs = [plan(problem, name, budget=Budget(max_iterations=iterations), rng=seed, heuristic=h).metrics
                    for seed in range(seeds)]
            rows[name, iterations] = np.median([(m.iterations / m.time_s, m.nodes / m.iterations,
                                                 m.collision_checks / m.iterations, m.rewires / m.iterations,
                                                 1e6 * m.time_s / m.nodes) for m in runs], axis=0)
        print(f"{name} done", file=sys.stderr)
    print(f"map2 64^3 (seed-3 problem), the A* corridor as region, {seeds} seeds, medians; "
          "x: RRT*-Connect's iterations/s over the planner's, and the planner's time per node over RRT*-Connect's")
    for iterations in WORK_BUDGETS:
        base = rows["rrt_star_connect", iterations]
        print(f"\n{iterations:,} iterations\n{'planner':20s} {'iter/s':>9s} {'x':>5s} {'nodes/it':>8s} "
              f"{'checks/it':>9s} {'rewires/it':>10s} {'us/node':>8s} {'x':>5s}")
        for name in PLANNERS:
            rate, nodes, checks, rewires, per_node = rows[name, iterations]
            print(f"{name:20s} {rate:9,.0f} {base[0] / rate:5.2f} {nodes:8.3f} {checks:9.2f} {rewires:10.3f} "
                  f"{per_node:8.2f} {per_node / base[4]:5.2f}")


def compare_cold(other_src: str, rounds: int) -> None:
    """Cold and warm ``pierguard plan`` wall times here and in ``other_src``, alternating."""
    for r in range(rounds):
        for label, src in _alternating(r, ("this", HERE_SRC), ("other", other_src)):
            cold, warm = plan_wall_time(src)
            print(f"round {r + 1}: {label:5s} cold {cold:5.1f} s, warm {warm:4.2f} s", flush=True)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="3 seeds and 3 s per run instead of 10 and 10 s")
    parser.add_argument("--against", metavar="SRC", help="compare iterations/s with another checkout's src folder")
    parser.add_argument("--work", action="store_true", help="where an iteration's time goes: iterations/s, nodes "
                        "added, checks and time per node, early and late in a run")
    parser.add_argument("--cold-against", metavar="SRC", help="compare cold and warm `pierguard plan` wall times "
                        "with another checkout's src folder")
    args = parser.parse_args()
    if args.against:
        compare(args.against, rounds=2 if args.quick else 4, seeds=4)
        return
    if args.cold_against:
        compare_cold(args.cold_against, rounds=2)
        return
    if args.work:
        work(seeds=3)
        return
    seeds, time_limit = (3, 3.0) if args.quick else (10, 10.0)
    problem = speed_problem()
    plan(problem, "rrt_star", budget=Budget(max_iterations=100), rng=0)
    reference = reference_optimum(problem, seeds=2 if args.quick else 4, seconds=5.0 if args.quick else 20.0)
    target = 1.01 * reference
    print(f"problem: map2 64^3 at 0.5 m, straight line {problem.straight_line_distance:.3f} m, shortcut A* "
          f"{problem.metadata['shortcut_cost']:.3f} m, reference optimum {reference:.3f} m, target (1 %) {target:.3f} m")
    print(f"{seeds} seeds, {time_limit:g} s per run; medians; 'inf' = not reached")
    rows = ours(problem, target, seeds, time_limit)
    print(f"\n{'planner':20s} {'iter/s':>10s} {'t_first s':>10s} {'t_1% s':>9s} {'reached':>8s}")
    for name, (rate, first, optimal, reached) in rows.items():
        print(f"{name:20s} {rate:10,.0f} {first:10.4f} {optimal:9.3f} {reached:5d}/{seeds}")
    omp = ompl_rows(problem, target, seeds, time_limit)
    if omp is None:
        print("\nOMPL is not installed (pip install -e '.[bench]'): no side-by-side figures")
    else:
        print(f"\n{'OMPL planner':20s} {'iter/s':>10s} {'t_first s':>10s} {'t_1% s':>9s} {'reached':>8s} {'colliding':>10s}")
        for name, (rate, first, optimal, reached, colliding, paths) in omp.items():
            print(f"{name:20s} {rate:10,.0f} {first:10.4f} {optimal:9.3f} {reached:5d}/{seeds} {colliding:5d}/{paths}")
        print("\nratios (ours / OMPL, same problem, same process):")
        print(f"  rrt_star iterations/s over OMPL RRTstar: {rows['rrt_star'][0] / omp['RRTstar'][0]:.1f}x (target >= 1)")
        print(f"  OMPL AORRTC time to 1 % over rrt_star_connect's: "
              f"{_times_over(omp['AORRTC'][2], rows['rrt_star_connect'][2])} (target >= 1)")
        for name in omp:
            print(f"  OMPL {name} time to 1 % over pierguard's: {_times_over(omp[name][2], rows['pierguard'][2])}")
    cold, warm = plan_wall_time()
    print(f"\npierguard plan on the demo: cold numba cache {cold:.1f} s (target <= 30), warm {warm:.2f} s (target <= 2)")


if __name__ == "__main__":
    main()
