"""Time per fill of every Table I planner's sampler, before and after a first solution, on one problem.

Run: ``python benchmarks/sampler_speed.py [--against SRC] [--rounds 4]``

The problem is ``planner_speed.py``'s (map2 64^3, seed 3), the region-based samplers
take its A* corridor as region (the network's probabilities shaped the same way), and
the solution handed to the samplers is RBI-RRT*'s after 3,000 iterations (seed 0),
its cost raised by 2 % so the informed sets are not degenerate. Each sampler fills 256
rows (the planners' largest chunk) again and again from one generator; the figure is
the median over 5 repeats of the mean time per fill, in microseconds. A sampler's
state that changes with its samples (a handover's count) is reset before each repeat.

``--against SRC`` runs the same measurement with another checkout's ``src`` folder
(e.g. a ``git worktree`` of the previous commit) in fresh processes, the two taking
turns for ``--rounds`` rounds, and prints this checkout's time over the other's: a
kernel change is judged on the same machine at the same time.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys

import numpy as np

FILL = 256
"""Rows per fill: the strategies' largest chunk."""

MEASURE = """
import json, time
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
times = {}
for name, spec in PLANNERS.items():
    sampler = spec.sampler(problem, region if spec.needs_heuristic else None)
    sampler.warm_up(seed_state(0))
    for label, c, p in (("before", np.inf, path[:0]), ("after", cost, path)):
        state, repeats = seed_state(1), []
        for _ in range(5):
            sampler.begin()
            began = time.perf_counter()
            for _ in range(200):
                sampler.fill(out, state, c, p)
            repeats.append((time.perf_counter() - began) / 200 * 1e6)
        times[name + " " + label] = float(np.median(repeats))
print(json.dumps(times))
""" % {"fill": FILL}


def measure(src: str | None) -> dict[str, float]:
    """Microseconds per fill of each planner's sampler, before and after a solution (``src``: another checkout)."""
    env = {**os.environ, **({"PYTHONPATH": src} if src else {})}
    done = subprocess.run([sys.executable, "-c", MEASURE], capture_output=True, text=True, env=env)
    if done.returncode != 0:
        raise SystemExit(f"error: the measurement failed{' with ' + src if src else ''}: "
                         f"{(done.stderr.strip().splitlines() or ['no message'])[-1]}")
    return json.loads(done.stdout.splitlines()[-1])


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
    if not args.against:
        times = measure(here)
        print(f"microseconds per fill of {FILL} samples, map2 64^3 (seed-3 problem), median of 5 repeats")
        print(f"{'sampler of':20s} {'before':>8s} {'after':>8s}")
        for name in dict.fromkeys(key.rsplit(" ", 1)[0] for key in times):
            print(f"{name:20s} {times[name + ' before']:8.2f} {times[name + ' after']:8.2f}")
        return 0
    runs: dict[str, list[dict[str, float]]] = {"this": [], "other": []}
    for r in range(args.rounds):
        order = [("other", args.against), ("this", here)] if r % 2 == 0 else [("this", here), ("other", args.against)]
        for label, src in order:
            runs[label].append(measure(src))
        print(f"round {r + 1}/{args.rounds} done", file=sys.stderr)
    print(f"microseconds per fill of {FILL} samples, map2 64^3 (seed-3 problem); medians over {args.rounds} rounds; "
          "ratio: this checkout's time over the other's")
    print(f"{'sampler of':20s} {'when':7s} {'this':>8s} {'other':>8s} {'ratio':>6s}")
    for key in runs["this"][0]:
        if key not in runs["other"][0]:
            continue
        mine = float(np.median([run[key] for run in runs["this"]]))
        theirs = float(np.median([run[key] for run in runs["other"]]))
        name, when = key.rsplit(" ", 1)
        print(f"{name:20s} {when:7s} {mine:8.2f} {theirs:8.2f} {mine / theirs:6.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
