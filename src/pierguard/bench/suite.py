"""Benchmark suites: which problems, planners, seeds and budget, read from TOML.

.. code-block:: toml

    name = "paper"
    report = "table1"               # or "scalability": which paper table the run fills
    seeds = 10                      # seeds 0 .. 9 for every (problem, planner)
    eps = 0.01                      # "optimal" = within (1 + eps) x the reference optimum
    planners = ["rrt_star", "pierguard", "ompl:RRTstar"]   # default: the nine of Table I
    [reference]                     # the reference optimum's runs (default: 2 seeds x 3 s)
    seeds = 2
    seconds = 10.0
    [targets]                       # baseline / PierGuard ratios held to (defaults shown)
    rrt_star = 10.0                 # optimal iteration, RRT*
    best_other = 3.0                # optimal iteration, the other Table I planner with the fewest
    neural = 1.5                    # optimal iteration, Neural RRT*
    time = 1.0                      # median time to optimal, the fastest other Table I planner
    ompl_time = 10.0                # median time to optimal, the fastest OMPL planner
    first_time = 1.0                # median time to the first solution, RRT*-Connect
    [budget]                        # the limits given, and only those (default: 20000 iterations)
    max_iterations = 20000          # and/or max_time_s
    [[problems]]                    # a built-in representative problem ...
    name = "map1"
    builtin = "map1"                # map1 or map2 (pierguard.bench.builtins)
    [[problems]]                    # ... a scene with sampled problems ...
    name = "dense"
    scene = "map1"                  # a registered scene (pierguard generate --help)
    scene_seed = 1                  # and the scene's options: shape, size, density, resolution, length
    count = 2                       # problems sampled on it (seeded by problem_seed)
    problem_seed = 3
    hard = true                     # line blocked, planner-estimated optimum >= 2 % longer
    [[problems]]                    # ... or a map file with explicit end points (metres) ...
    name = "harbour"
    map = "maps/harbour.npz"
    start = [1.0, 2.0, 3.0]
    goal = [20.0, 5.0, 3.0]
    [[problems]]                    # ... a map file with sampled problems (count, problem_seed, hard) ...
    name = "scan"
    map = "maps/demo_scan.npz"
    count = 2
    [[problems]]                    # ... or a Moving AI scenario file (voxel end points)
    name = "A1"
    scen = "maps/A1.3dmap.3dscen"
    lines = [0, 10]                 # scenario rows first .. last (exclusive)
    longest = 20                    # of those, the 20 with the longest optimal lengths

Relative paths are read from the suite file's folder. Every problem gets a name
``<entry>-<index>`` that keys its runs and its cached reference. Planners are the
registered names (``pierguard planners``, variants included) and the OMPL planners
``ompl:<name>`` (:mod:`pierguard.bench.ompl`).
"""

from __future__ import annotations

import dataclasses
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from pierguard.bench.builtins import builtin_problem
from pierguard.bench.ompl import OMPL_PLANNERS, PREFIX
from pierguard.bench.reference import estimate_optimum
from pierguard.bench.tables import Targets
from pierguard.errors import PierGuardError
from pierguard.fileio import read_document
from pierguard.planners.registry import ALL_PLANNERS, PLANNERS
from pierguard.planners.result import Budget
from pierguard.problems.generate import sample_problems
from pierguard.problems.problem import DEFAULT_CLEARANCE, Problem
from pierguard.world import scenes
from pierguard.world.io import load_map
from pierguard.world.movingai import read_3dscen

REPORTS = ("table1", "scalability")


class SuiteError(PierGuardError):
    """A suite file cannot be used."""


@dataclass(frozen=True)
class Suite:
    """A parsed suite; :meth:`problems` builds its problems."""

    name: str
    entries: tuple[dict, ...]
    planners: tuple[str, ...]
    seeds: int = 10
    eps: float = 0.01
    budget: Budget = field(default_factory=Budget)
    folder: Path = Path(".")
    report: str = "table1"
    reference_seeds: int = 2
    reference_seconds: float = 3.0
    targets: Targets = Targets()

    @classmethod
    def load(cls, path: str | os.PathLike) -> Suite:
        path = Path(path)
        data = read_document(path, "toml", SuiteError, f"suite file not found: {path}", f"{path}: not a TOML suite")
        return cls.from_dict(data, path.parent)

    @classmethod
    def from_dict(cls, data: dict, folder: Path = Path(".")) -> Suite:
        unknown = set(data) - {"name", "report", "seeds", "eps", "planners", "budget", "reference", "problems", "targets"}
        if unknown:
            raise SuiteError(f"unknown suite key(s): {', '.join(sorted(unknown))}")
        planners = tuple(data.get("planners", list(PLANNERS)))
        known = set(ALL_PLANNERS) | {PREFIX + name for name in OMPL_PLANNERS}
        bad = [p for p in planners if p not in known]
        if bad:
            raise SuiteError(f"unknown planner(s) {', '.join(bad)}; see 'pierguard planners'")
        entries = tuple(data.get("problems", ()))
        if not entries:
            raise SuiteError("a suite needs at least one [[problems]] entry")
        names = [e.get("name") for e in entries]
        if None in names or len(set(names)) != len(names):
            raise SuiteError("every [[problems]] entry needs a unique name")
        for entry in entries:  # refused here, before any folder is made for the runs
            if "scene" in entry and entry["scene"] not in scenes.SCENES:
                raise SuiteError(f"problem {entry['name']}: unknown scene {entry['scene']!r}; known: "
                                 f"{', '.join(scenes.SCENES)}")
        try:
            limits = data.get("budget", {"max_iterations": 20000})
            unknown_limits = set(limits) - {"max_iterations", "max_time_s"}
            if unknown_limits:
                raise SuiteError(f"unknown budget key(s): {', '.join(sorted(unknown_limits))}")
            budget = Budget(max_iterations=limits.get("max_iterations"), max_time_s=limits.get("max_time_s"))
            seeds, eps = int(data.get("seeds", 10)), float(data.get("eps", 0.01))
            reference = data.get("reference", {})
            unknown_reference = set(reference) - {"seeds", "seconds"}
            if unknown_reference:
                raise SuiteError(f"unknown reference key(s): {', '.join(sorted(unknown_reference))}")
            ref_seeds, ref_seconds = int(reference.get("seeds", 2)), float(reference.get("seconds", 3.0))
            goals = data.get("targets", {})
            unknown_goals = set(goals) - {f.name for f in dataclasses.fields(Targets)}
            if unknown_goals:
                raise SuiteError(f"unknown target key(s): {', '.join(sorted(unknown_goals))}")
            targets = Targets(**{k: float(v) for k, v in goals.items()})
        except (TypeError, ValueError) as exc:
            raise SuiteError(f"bad suite settings: {exc}") from None
        if seeds < 1 or not 0 < eps < 1 or ref_seeds < 1 or not ref_seconds > 0:
            raise SuiteError("seeds must be at least 1, eps between 0 and 1, reference seeds and seconds positive")
        report = str(data.get("report", "table1"))
        if report not in REPORTS:
            raise SuiteError(f"report must be one of {', '.join(REPORTS)}, got {report!r}")
        return cls(str(data.get("name", "suite")), entries, planners, seeds, eps, budget, folder, report,
                   ref_seeds, ref_seconds, targets)

    def problems(self) -> list[Problem]:
        """Every problem of the suite, named ``<entry>-<index>``."""
        found: list[Problem] = []
        for entry in self.entries:
            try:
                found += [p.with_endpoints(p.start, p.goal, f"{entry['name']}-{i}", p.metadata)
                          for i, p in enumerate(self._entry(entry))]
            except KeyError as exc:
                raise SuiteError(f"problem {entry['name']}: missing key {exc}") from None
        return found

    def _entry(self, entry: dict) -> list[Problem]:
        clearance = float(entry.get("clearance", DEFAULT_CLEARANCE))
        if "builtin" in entry:
            return [builtin_problem(str(entry["builtin"]), clearance)]
        if "scene" in entry:
            scene = scenes.SCENES.get(entry["scene"], None)
            if scene is None:
                raise SuiteError(f"problem {entry['name']}: unknown scene {entry['scene']!r}; known: {', '.join(scenes.SCENES)}")
            shape = tuple(entry["shape"]) if "shape" in entry else None
            grid = scene.make(int(entry.get("scene_seed", 0)), shape=shape, size=entry.get("size"), density=entry.get("density"),
                              resolution=entry.get("resolution"), length=entry.get("length"))
            return sample_problems(grid, int(entry.get("count", 1)), int(entry.get("problem_seed", 0)),
                                   clearance=clearance, hard=bool(entry.get("hard", False)), optimum=estimate_optimum)
        if "scen" in entry:
            scen = self.folder / entry["scen"]
            map_name, scenarios = read_3dscen(scen)
            grid = load_map(scen.parent / (entry.get("map") or map_name))
            first, last = entry.get("lines", [0, len(scenarios)])
            chosen = scenarios[first:last]
            if "longest" in entry:  # the rows with the longest optimal lengths, in file order
                keep = set(np.argsort([-s.optimal_length for s in chosen], kind="stable")[: int(entry["longest"])].tolist())
                chosen = [s for i, s in enumerate(chosen) if i in keep]
            centre = lambda v: grid.index_to_world(np.array(v, dtype=np.float64))
            return [Problem(grid, centre(s.start), centre(s.goal), clearance, metadata={"scen_optimal": s.optimal_length})
                    for s in chosen]
        grid = load_map(self.folder / entry["map"])
        if "start" not in entry and "count" in entry:
            return sample_problems(grid, int(entry["count"]), int(entry.get("problem_seed", 0)), clearance=clearance,
                                   hard=bool(entry.get("hard", False)), optimum=estimate_optimum)
        return [Problem(grid, entry["start"], entry["goal"], clearance)]
