"""Which planner that needs no heuristic model serves ``pierguard plan``'s default budget best.

Run: ``python benchmarks/default_planner.py [--seeds 5]``.

Every registered planner without a region plans every problem of the paper and
generalisation suites with what ``pierguard plan`` does when given no budget and no
``--postprocess``: 20,000 iterations, then a shortcut. Seeds alternate the planners'
order. A planner's cost on a problem is measured against the best cost any of them
found there (no reference optimum is needed). Printed per planner: runs solved, median
cost over that best, runs within 1 % of it, and the median run and first-solution times.
The planner marked ``*`` is :data:`pierguard.planners.registry.MODEL_FREE`, the default of
``pierguard plan`` and the fallback when the shipped model cannot be used.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from pierguard.bench.suite import Suite
from pierguard.planners.api import plan
from pierguard.planners.registry import ALL_PLANNERS, MODEL_FREE
from pierguard.planners.result import DEFAULT_MAX_ITERATIONS, Budget

SUITES = Path(__file__).parent / "suites"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=5)
    args = parser.parse_args()
    problems = [p for suite in ("paper", "generalisation") for p in Suite.load(SUITES / f"{suite}.toml").problems()]
    names = [name for name, spec in ALL_PLANNERS.items() if not spec.needs_heuristic]
    runs: dict[str, list[tuple[int, float, float, float]]] = {name: [] for name in names}
    for index, problem in enumerate(problems):
        for seed in range(args.seeds):
            for name in names if seed % 2 == 0 else reversed(names):
                result = plan(problem, name, budget=Budget(), rng=seed, postprocess="shortcut")
                first = result.metrics.initial_time_s
                runs[name].append((index, result.cost, result.metrics.time_s, np.inf if first is None else first))
        print(f"{problem.name}: done", flush=True)
    best = np.full(len(problems), np.inf)
    for rows in runs.values():
        for index, cost, _, _ in rows:
            best[index] = min(best[index], cost)
    print(f"\n{len(problems)} problems x {args.seeds} seeds, {DEFAULT_MAX_ITERATIONS:,} iterations then a shortcut "
          "(the plan command's default)")
    print("| planner | solved | median cost / best found | within 1 % of it | median time (ms) | median first solution (ms) |")
    print("|---|---|---|---|---|---|")
    for name, rows in runs.items():
        ratio = np.array([cost / best[index] for index, cost, _, _ in rows])
        times, firsts = np.array([row[2] for row in rows]), np.array([row[3] for row in rows])
        mark = " *" if name == MODEL_FREE else ""
        print(f"| `{name}`{mark} | {np.isfinite(ratio).sum()}/{len(rows)} | {np.median(ratio):.4f} | "
              f"{(ratio <= 1.01).sum()}/{len(rows)} | {1e3 * np.median(times):.0f} | {1e3 * np.median(firsts):.2f} |")


if __name__ == "__main__":
    main()
