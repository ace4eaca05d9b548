"""Screen planner recipes against each other on the benchmark suites' problems, in one process.

Run: ``python benchmarks/recipe_trial.py PLANNER PLANNER ... [--recipes FILE] [--suites paper,generalisation,scalability]
[--problems NAME,...] [--seeds 10] [--first-seed 0] [--seconds 3] [--results results] [--csv FILE]``

A planner is a registered name (``pierguard planners``) or a recipe from ``--recipes``:
a Python file that defines ``RECIPES``, a list of
:class:`~pierguard.planners.registry.PlannerSpec` (``examples/region_guard.py`` is one).
Every problem of the suites is planned by every planner, seed after seed, the planners
taking turns within a seed, each run as ``pierguard bench`` runs it
(:func:`pierguard.bench.runner.run_one`: a region computed on the worker thread while
the trees grow, inference included, the target 1 % above the reference optimum), with
a budget of ``--seconds`` and no iteration limit. The reference optima come from
``<--results>/<suite>/references.json`` (``results/`` by default) of an earlier ``pierguard bench`` run; those missing
are computed and added the same way (two 5-10 s runs of four planners each, so about
40-80 s a problem).

It prints, per problem, each planner's median time to 1 % (a run that never got there
counts as infinite) and how many runs got there; then, for each planner after the
first, the geometric mean over the problems where both medians are finite of its
median over the first planner's (below 1: faster than the first), and on how many
problems it was faster. ``--csv`` writes every run's row. This screens an idea in
minutes; only a full run of the suites (``benchmarks/RESULTS.md``) measures a recipe.
Ctrl-C stops after the current run; the summary then covers the problems finished (exit 130).
"""

from __future__ import annotations

import argparse
import csv
import importlib.util
import io
import math
import signal
import sys
import tempfile
from pathlib import Path

import numpy as np

from pierguard.bench.runner import COLUMNS, references, run_one
from pierguard.bench.suite import Suite, SuiteError
from pierguard.fileio import atomic_write_text
from pierguard.planners.registry import ALL_PLANNERS, PlannerSpec
from pierguard.planners.result import Budget

SUITES = Path(__file__).parent / "suites"
DEFAULT_SUITES = "paper,generalisation,scalability"


class TrialError(Exception):
    """Bad input: the message is printed on one line and the exit status is 2."""


def load_recipes(path: Path) -> dict[str, PlannerSpec]:
    """The ``RECIPES`` of the Python file at ``path``, by name (running the file)."""
    if not path.is_file():
        raise TrialError(f"recipe file {path} does not exist")
    spec = importlib.util.spec_from_file_location(path.stem, path)
    module = importlib.util.module_from_spec(spec)
    try:
        spec.loader.exec_module(module)
    except Exception as exc:  # the file is the user's code: any error it raises is bad input here
        raise TrialError(f"{path} does not run: {type(exc).__name__}: {exc}") from None
    recipes = getattr(module, "RECIPES", None)
    if not isinstance(recipes, list) or not all(isinstance(r, PlannerSpec) for r in recipes):
        raise TrialError(f"{path} must define RECIPES, a list of PlannerSpec")
    found = {}
    for recipe in recipes:
        if recipe.name in ALL_PLANNERS or recipe.name in found:
            raise TrialError(f"recipe {recipe.name!r} in {path} has the name of another planner")
        found[recipe.name] = recipe
    return found


def _suite(name: str) -> Suite:
    path = Path(name) if name.endswith(".toml") else SUITES / f"{name}.toml"
    if not path.is_file():
        raise TrialError(f"no suite {name!r} (looked for {path})")
    return Suite.load(path)


def _problems(suites: list[Suite], only: set[str] | None, results: Path) -> list[tuple]:
    """(problem, reference, eps) of every problem of ``suites`` (those named in ``only``), the references cached in
    ``results``."""
    chosen = []
    for suite in suites:
        problems = [p for p in suite.problems() if only is None or p.name in only]
        if not problems:
            continue
        out = results / suite.name
        out.mkdir(parents=True, exist_ok=True)
        held = references(suite, problems, out)
        chosen += [(p, held[p.name]["cost"], suite.eps) for p in problems]
    if not chosen:
        raise TrialError("no problem of the suites matches --problems")
    return chosen


def _median(times: list[float]) -> float:
    return float(np.median(times)) if times else math.inf


def summary(planners: list[str], times: dict[str, dict[str, list[float]]]) -> list[str]:
    """The closing lines: each planner after the first against the first, over the problems measured."""
    first = planners[0]
    lines = []
    for name in planners[1:]:
        ratios, faster = [], 0
        for by_planner in times.values():
            a, b = _median(by_planner[first]), _median(by_planner[name])
            if math.isfinite(a) and math.isfinite(b):
                ratios.append(b / a)
                faster += b < a
        if ratios:
            lines.append(f"{name} / {first}: {math.exp(np.mean(np.log(ratios))):.3f} (geometric mean of medians over "
                         f"{len(ratios)} problems; faster on {faster})")
        else:
            lines.append(f"{name} / {first}: no problem where both medians are finite")
    return lines


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("planners", nargs="+", help="registered planner names or names from --recipes (two or more)")
    parser.add_argument("--recipes", type=Path, action="append", default=[], help="a Python file defining RECIPES")
    parser.add_argument("--suites", default=DEFAULT_SUITES, help="suite names in benchmarks/suites, or .toml paths")
    parser.add_argument("--problems", help="only these problems (comma-separated names such as map1-0)")
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--first-seed", type=int, default=0)
    parser.add_argument("--seconds", type=float, default=3.0, help="budget of each run")
    parser.add_argument("--results", type=Path, default=Path("results"), help="where the suites' references are cached")
    parser.add_argument("--csv", type=Path, help="write every run's row here")
    args = parser.parse_args(argv)
    stop = []
    previous = signal.signal(signal.SIGINT, lambda *_: stop.append(True))  # a run in progress finishes first
    try:
        return _trial(args, stop)
    finally:
        signal.signal(signal.SIGINT, previous)


def _trial(args: argparse.Namespace, stop: list) -> int:
    try:
        if len(args.planners) < 2 or len(set(args.planners)) < len(args.planners):
            raise TrialError("name two or more different planners")
        if args.seeds < 1 or not args.seconds > 0:
            raise TrialError("--seeds must be at least 1 and --seconds positive")
        recipes = {}
        for path in args.recipes:
            recipes.update(load_recipes(path))
        unknown = [n for n in args.planners if n not in ALL_PLANNERS and n not in recipes]
        if unknown:
            raise TrialError(f"unknown planner {unknown[0]!r}; registered: {', '.join(ALL_PLANNERS)}"
                             + (f"; from --recipes: {', '.join(recipes)}" if recipes else ""))
        suites = [_suite(name) for name in args.suites.split(",")]
        only = set(args.problems.split(",")) if args.problems else None
        chosen = _problems(suites, only, args.results)
    except (TrialError, SuiteError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    planners = [recipes.get(name, name) for name in args.planners]
    budget = Budget(max_iterations=None, max_time_s=args.seconds)
    times: dict[str, dict[str, list[float]]] = {}
    rows = []
    with tempfile.TemporaryDirectory() as traces:
        for problem, reference, eps in chosen:
            measured = {name: [] for name in args.planners}
            for seed in range(args.first_seed, args.first_seed + args.seeds):
                for name, planner in zip(args.planners, planners):
                    if stop:
                        break
                    row = run_one(problem, planner, seed, budget, reference, eps, Path(traces))
                    rows.append(row)
                    t = row["optimal_time_s"]
                    measured[name].append(math.inf if t is None else t)
            if stop:
                break
            times[problem.name] = measured
            print(f"{problem.name}: " + ", ".join(
                f"{name} {_median(v) * 1e3:.1f} ms ({sum(map(math.isfinite, v))}/{len(v)})" for name, v in measured.items()),
                flush=True)
    if stop:
        print("interrupted: the summary covers the problems finished", file=sys.stderr)
    for line in summary(args.planners, times):
        print(line)
    if args.csv:
        buffer = io.StringIO()
        writer = csv.DictWriter(buffer, fieldnames=COLUMNS)
        writer.writeheader()
        writer.writerows(rows)
        atomic_write_text(args.csv, buffer.getvalue())
    return 130 if stop else 0


if __name__ == "__main__":
    sys.exit(main())
