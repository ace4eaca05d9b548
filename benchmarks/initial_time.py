"""Where PierGuard's time to its first solution goes, against RRT*-Connect's, on the suites' problems.

Run: ``python benchmarks/initial_time.py [--problems map1-0,map2-0,fender_rows-0,64-30-0] [--seeds 10]
[--repeats 10]``

Until a first solution both draw the same samples and find it at the same iteration,
so the difference in time is the work PierGuard does beside the search. Each run
stops at its first solution and is run as ``pierguard bench`` runs it
(:func:`pierguard.bench.runner.run_one`, the region deferred to the worker thread).
Per problem and seed a planner's time is the least of ``--repeats`` runs (the
planners taking turns, in alternating order), which removes most of the machine's
noise; the figure printed is the median over seeds of RRT*-Connect's time over the
planner's (below 1: slower than RRT*-Connect). The rows:

* ``rrt_star_connect``, and a copy of it run beside it: the noise floor;
* ``pierguard``;
* ``pierguard`` without path reconstruction and pruning: its sampler's share;
* ``rrt_star_connect`` with path reconstruction: the reconstruction's share.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import tempfile
from pathlib import Path

import numpy as np

from pierguard.bench.runner import run_one
from pierguard.planners.registry import PLANNERS
from pierguard.planners.result import Budget

sys.path.insert(0, str(Path(__file__).parent))
from recipe_trial import DEFAULT_SUITES, TrialError, _problems, _suite  # noqa: E402

ANY = 1e12
"""A reference cost (metres) every solution meets, so each run stops at its first."""

VARIANTS = {
    "rrt_star_connect": "rrt_star_connect",
    "rrt_star_connect (copy)": dataclasses.replace(PLANNERS["rrt_star_connect"], name="rrt_star_connect_copy"),
    "pierguard": "pierguard",
    "pierguard, no reconstruction or pruning": dataclasses.replace(PLANNERS["pierguard"], name="pierguard_bare",
                                                                    reconstruct=False, prune=False),
    "rrt_star_connect with reconstruction": dataclasses.replace(PLANNERS["rrt_star_connect"], name="rrtc_reconstruct",
                                                                reconstruct=True),
}


def first_times(problem, seeds: range, repeats: int, traces: Path) -> dict[str, np.ndarray]:
    """Per variant, the least first-solution time (s) of ``repeats`` runs of each seed."""
    times = {name: np.full((len(seeds), repeats), np.inf) for name in VARIANTS}
    for r in range(repeats):
        order = list(VARIANTS.items())
        for i, seed in enumerate(seeds):
            for name, planner in order if (r + i) % 2 == 0 else order[::-1]:
                row = run_one(problem, planner, seed, Budget(max_iterations=None, max_time_s=1.0), ANY, 0.0, traces)
                if row["initial_time_s"] is not None:
                    times[name][i, r] = row["initial_time_s"]
    return {name: t.min(axis=1) for name, t in times.items()}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--problems", default="map1-0,map2-0,fender_rows-0,64-30-0")
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--repeats", type=int, default=10)
    parser.add_argument("--results", type=Path, default=Path("results"), help="where the suites' references are")
    args = parser.parse_args()
    if args.seeds < 1 or args.repeats < 1:
        print("error: --seeds and --repeats must be at least 1", file=sys.stderr)
        return 2
    try:
        chosen = _problems([_suite(s) for s in DEFAULT_SUITES.split(",")], set(args.problems.split(",")), args.results)
    except TrialError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(f"first solution, least of {args.repeats} runs per seed, median over {args.seeds} seeds of "
          "RRT*-Connect's time / the row's")
    with tempfile.TemporaryDirectory() as traces:
        for problem, _, _ in chosen:
            times = first_times(problem, range(100, 100 + args.seeds), args.repeats, Path(traces))
            base = times["rrt_star_connect"]
            print(f"\n{problem.name}: RRT*-Connect {np.median(base) * 1e6:.0f} us")
            for name, t in times.items():
                print(f"  {name:42s} {np.median(base / t):.3f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
