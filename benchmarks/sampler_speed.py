"""Time per fill of every Table I planner's sampler, before and after a first solution, on one problem.

Run: ``python benchmarks/sampler_speed.py [--against SRC] [--rounds 4]``

The problem is ``planner_speed.py``'s (map2 64^3, seed 3), the region-based samplers
take its A* corridor as region (the network's probabilities shaped the same way), and
the solution handed to the samplers is RBI-RRT*'s after 3,000 iterations (seed 0),
its cost raised by 2 % so the informed sets are not degenerate. Each sampler fills 256
rows (the planners' largest chunk) again and again from one generator; the figure is
the median over 5 repeats of the mean time per fill, in microseconds. A sampler's
state that changes with its samples (a handover's count) is reset before each repeat.

``--against SRC`` makes the same measurements with another checkout's ``src`` folder
(e.g. a ``git worktree`` of the previous commit): one process per checkout, every
measurement made by both in turn, for ``--rounds`` rounds, and prints this checkout's
time over the other's (the median of the paired ratios): a kernel change is judged on
the same machine at the same moment.
"""

from __future__ import annotations

import argparse
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from paired import Worker, in_turn  # noqa: E402

FILL = 256
"""Rows per fill: the strategies' largest chunk."""

WORKER = """
import json, sys, time
import numpy as np
from pierguard.heuristic.labels import corridor
from pierguard.planners.api import plan
from pierguard.planners.registry import PLANNERS
from pierguard.planners.result import Budget
from pierguard.problems.generate import sample_problems
from pierguard.sampling.rng import seed_state
from pierguard.world import scenes
problem = sample_problems(scenes.map2(1, shape=(64, 64, 64)), 1, rng=3, hard=True)[0]
grid = problem.grid
region = corridor(problem)
solution = plan(problem, "rbi_rrt_star", budget=Budget(max_iterations=3000), rng=0)
path = grid.world_to_voxel(solution.path)
cost = 1.02 * solution.cost / grid.resolution
out = np.empty((%(fill)d, 3))
samplers = {}
for name, spec in PLANNERS.items():
    samplers[name] = spec.sampler(problem, region if spec.needs_heuristic else None)
    samplers[name].warm_up(seed_state(0))
print(json.dumps(list(samplers)), flush=True)
for line in sys.stdin:
    name, when = json.loads(line)
    sampler = samplers[name]
    c, p = (np.inf, path[:0]) if when == "before" else (cost, path)
    state, repeats = seed_state(1), []
    for _ in range(5):
        sampler.begin()
        began = time.perf_counter()
        for _ in range(200):
            sampler.fill(out, state, c, p)
        repeats.append((time.perf_counter() - began) / 200 * 1e6)
    print(json.dumps(float(np.median(repeats))), flush=True)
""" % {"fill": FILL}
"""A :class:`paired.Worker` script that times fills: ``[planner, "before" | "after"]`` in, the median over 5 repeats
of the mean microseconds per fill out; its first line lists the planners."""


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--against", metavar="SRC", help="another checkout's src folder to compare with")
    parser.add_argument("--rounds", type=int, default=4, help="turns of the two checkouts with --against (default 4)")
    args = parser.parse_args()
    if args.rounds < 1:
        print("error: --rounds must be at least 1", file=sys.stderr)
        return 2
    if args.against and not os.path.isdir(os.path.join(args.against, "pierguard")):
        print(f"error: {args.against} holds no pierguard package", file=sys.stderr)
        return 2
    here = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "src")
    mine = Worker(WORKER, here)
    if not args.against:
        print(f"microseconds per fill of {FILL} samples, map2 64^3 (seed-3 problem), median of 5 repeats")
        print(f"{'sampler of':20s} {'before':>8s} {'after':>8s}")
        for name in mine.names:
            print(f"{name:20s} {mine.ask(name, 'before'):8.2f} {mine.ask(name, 'after'):8.2f}")
        mine.close()
        return 0
    other = Worker(WORKER, args.against)
    keys = [(name, when) for name in mine.names if name in other.names for when in ("before", "after")]
    times: dict[tuple[str, str], list[tuple[float, float]]] = {key: [] for key in keys}
    for r in range(args.rounds):
        for k, key in enumerate(keys):
            times[key].append(in_turn(mine, other, r + k, *key))
        print(f"round {r + 1}/{args.rounds} done", file=sys.stderr)
    mine.close()
    other.close()
    print(f"microseconds per fill of {FILL} samples, map2 64^3 (seed-3 problem); each measurement made by both "
          f"checkouts in turn, {args.rounds} rounds; medians; ratio: this checkout's time over the other's")
    print(f"{'sampler of':20s} {'when':7s} {'this':>8s} {'other':>8s} {'ratio':>6s}")
    for (name, when), pairs in times.items():
        pairs = np.array(pairs)
        print(f"{name:20s} {when:7s} {np.median(pairs[:, 0]):8.2f} {np.median(pairs[:, 1]):8.2f} "
              f"{np.median(pairs[:, 0] / pairs[:, 1]):6.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
