import json

import numpy as np
import pytest

from pierguard.bench.builtins import BUILTINS, builtin_problem
from pierguard.bench.ompl import OMPL_PLANNERS, run_ompl
from pierguard.bench.reference import REFERENCE_PLANNERS, reference_optimum
from pierguard.bench.runner import COLUMNS, fingerprint, references, run_suite
from pierguard.bench.suite import Suite, SuiteError
from pierguard.bench.tables import (
    ratios,
    read_runs,
    scalability,
    table_one,
    time_ratio_interval,
    times,
    times_markdown,
)
from pierguard.errors import PierGuardError
from pierguard.planners.api import plan
from pierguard.planners.registry import ALL_PLANNERS, PLANNERS, VARIANTS, resolve
from pierguard.planners.result import Budget
from pierguard.problems.generate import sample_problems
from pierguard.problems.problem import Problem
from pierguard.world import scenes
from pierguard.world.grid import OccupancyGrid


@pytest.fixture(scope="module")
def wall():
    occ = np.zeros((24, 12, 6), bool)
    occ[10:14, 0:9, :] = True
    return Problem(OccupancyGrid(occ, 0.5), (1.25, 1.25, 1.25), (10.75, 1.25, 1.25), clearance=0.0)


@pytest.mark.parametrize("name", sorted(BUILTINS))
def test_builtin_problems_are_hard(name):
    problem = builtin_problem(name)
    assert problem.grid.shape == (64, 64, 64) and problem.name == name
    assert problem.checker.points_free(np.array([problem.start, problem.goal])).all()
    assert not problem.checker.segment_free(problem.start, problem.goal)
    assert problem.grid.metadata["generator"] == BUILTINS[name].scene


def test_unknown_builtin_is_refused():
    with pytest.raises(PierGuardError, match="unknown built-in problem 'map3'"):
        builtin_problem("map3")


def test_variants_switch_off_one_device_each():
    assert list(PLANNERS)[-1] == "pierguard" and len(PLANNERS) == 9
    assert set(ALL_PLANNERS) == set(PLANNERS) | set(VARIANTS)
    ours = PLANNERS["pierguard"]
    assert ours.reconstruct and ours.needs_heuristic and ours.tighten > 0
    assert {n: (v.reconstruct, v.tighten == ours.tighten, v.strategy is ours.strategy) for n, v in VARIANTS.items()} == {
        "pierguard_paper": (False, False, True), "pierguard_informed": (False, False, True),
        "pierguard_reconstruct": (True, False, True), "pierguard_global": (True, True, True),
        "pierguard_untightened": (True, False, True), "pierguard_no_handover": (True, True, True),
        "pierguard_unsharpened": (True, True, True), "pierguard_corridor": (True, True, True),
        "pierguard_unguided": (True, True, True)}
    assert VARIANTS["pierguard_untightened"].tighten == 0 and all(not v.tighten for v in PLANNERS.values() if v is not ours)
    assert [n for n, v in ALL_PLANNERS.items() if not v.needs_heuristic and v.strategy is ours.strategy] == [
        "rrt_star_connect", "brrt_star_dwa", "rbi_rrt_star", "pierguard_unguided"]
    assert resolve("pierguard_paper") is VARIANTS["pierguard_paper"]
    from pierguard.planners.registry import HANDOVER, SHARPEN
    from pierguard.sampling import (
        GuildSampler,
        HandoverSampler,
        InformedSampler,
        MixtureSampler,
        RegionSampler,
        UniformSampler,
    )

    problem = sample_problems(scenes.map1(1, shape=(16, 16, 8)), 1, 0)[0]
    volume = np.full(problem.grid.shape, 2.0)

    def shape(sampler):
        if isinstance(sampler, InformedSampler):
            return ("informed", shape(sampler.inner))
        if isinstance(sampler, MixtureSampler):
            return ("mixture", sampler.mu, shape(sampler.inner), shape(sampler.other))
        if isinstance(sampler, HandoverSampler):
            return ("handover", sampler.after, shape(sampler.first), shape(sampler.then))
        if isinstance(sampler, RegionSampler):
            return ("region", float(sampler.weights[0]))  # the volume is 2: its weights are 2 to the region's power
        return {GuildSampler: "guild", UniformSampler: "uniform"}[type(sampler)]

    built = {name: shape(ALL_PLANNERS[name].sampler(problem, volume)) for name in ("pierguard", *VARIANTS)}
    assert built.pop("pierguard_corridor") == built.pop("pierguard_untightened") == built["pierguard"]
    assert built.pop("pierguard_unguided") == shape(ours.waiting(problem)) == (
        "informed", ("mixture", 0.1, "guild", "uniform"))
    sources = {n: v.heuristic_source for n, v in ALL_PLANNERS.items() if v.needs_heuristic}
    assert {n for n, s in sources.items() if s == "corridor"} == {"pierguard_corridor"}
    assert {n for n, s in sources.items() if s == "whole-map"} == {  # the paper's network and its direct ablations
        "neural_rrt_star", "pierguard_paper", "pierguard_informed", "pierguard_reconstruct"}
    assert SHARPEN == 3.0
    sharp, plain = ("region", 8.0), ("region", 2.0)
    paper = ("mixture", 0.1, plain, "uniform")
    kept, kept_plain = ("mixture", 0.3, sharp, "guild"), ("mixture", 0.3, plain, "guild")
    assert built == {"pierguard": ("informed", ("mixture", 0.1, ("handover", HANDOVER, kept, "guild"), "uniform")),
                     "pierguard_no_handover": ("informed", ("mixture", 0.1, kept, "uniform")),
                     "pierguard_unsharpened": ("informed", ("mixture", 0.1, ("handover", HANDOVER, kept_plain, "guild"),
                                                            "uniform")),
                     "pierguard_paper": paper, "pierguard_informed": ("informed", paper), "pierguard_reconstruct": paper,
                     "pierguard_global": ("informed", ("mixture", 0.1, sharp, "uniform"))}


def test_hard_filter_uses_the_given_optimum_estimate():
    grid = scenes.map2(1, shape=(32, 32, 16))
    kept = sample_problems(grid, 1, 3, hard=True, optimum=lambda p: 2.0 * p.straight_line_distance)[0]
    assert kept.metadata["optimum_estimate"] == pytest.approx(min(kept.metadata["shortcut_cost"],
                                                                  2.0 * kept.straight_line_distance))
    with pytest.raises(PierGuardError, match="no hard problem"):
        sample_problems(grid, 1, 3, hard=True, optimum=lambda p: p.straight_line_distance, max_tries=20)


def test_suite_reads_builtins_variants_ompl_and_reference_settings():
    suite = Suite.from_dict({"planners": ["pierguard_paper", "ompl:AORRTC"], "report": "scalability",
                             "reference": {"seeds": 1, "seconds": 0.5}, "problems": [{"name": "a", "builtin": "map2"}]})
    assert (suite.planners, suite.report, suite.reference_seeds, suite.reference_seconds) == (
        ("pierguard_paper", "ompl:AORRTC"), "scalability", 1, 0.5)
    assert [p.name for p in suite.problems()] == ["a-0"]
    for bad, message in ((dict(planners=["ompl:PRM"]), "unknown planner"), (dict(report="table2"), "report must be"),
                         (dict(reference={"runs": 2}), "unknown reference key")):
        with pytest.raises(SuiteError, match=message):
            Suite.from_dict({"problems": [{"name": "a", "builtin": "map1"}], **bad})


def test_references_are_recomputed_when_the_problem_changes(tmp_path, wall):
    suite = Suite.from_dict({"reference": {"seeds": 1, "seconds": 0.2}, "problems": [{"name": "a", "builtin": "map1"}]})
    moved = wall.with_endpoints(wall.start, (10.75, 2.25, 1.25), wall.name)
    assert fingerprint(wall) != fingerprint(moved) and fingerprint(wall) == fingerprint(wall.with_endpoints(wall.start, wall.goal))
    first = references(suite, [wall], tmp_path)["" if not wall.name else wall.name]
    again = references(suite, [wall], tmp_path)[wall.name]
    assert again == first
    changed = references(suite, [moved], tmp_path)[wall.name]
    assert changed["fingerprint"] == fingerprint(moved) and changed["straight_line"] == pytest.approx(np.hypot(9.5, 1.0))
    longer = Suite.from_dict({"reference": {"seeds": 1, "seconds": 0.3}, "problems": [{"name": "a", "builtin": "map1"}]})
    redone = references(longer, [moved], tmp_path)[wall.name]
    assert redone["computed_at"] >= changed["computed_at"] and "1 x 0.3 s runs of" in redone["method"]
    assert redone["method"] != changed["method"] and references(longer, [moved], tmp_path)[wall.name] == redone
    assert redone["method"] == ("best of shortcut A* and 1 x 0.3 s runs of rbi_rrt_star, informed_rrt_star, "
                                "guild_rrt_star, pierguard_unguided (tightened), each shortcut")


def test_the_reference_is_the_best_of_shortcut_astar_and_every_reference_planner(wall):
    budget = Budget(max_iterations=3000)
    runs = [plan(wall, name, budget=budget, rng=1000 + seed, postprocess="shortcut").cost
            for name in REFERENCE_PLANNERS for seed in range(2)]
    assert {"guild_rrt_star", "pierguard_unguided"} <= set(REFERENCE_PLANNERS)
    assert reference_optimum(wall, seeds=2, seconds=None, max_iterations=3000) == min([wall.grid_path().cost, *runs])


@pytest.mark.parametrize("name", OMPL_PLANNERS)
def test_ompl_runs_are_rechecked_and_measured(name, wall):
    row, trace = run_ompl(wall, "ompl:" + name, 0, Budget(max_iterations=None, max_time_s=0.5), target=1e9)
    assert row["status"] == "solved" and row["path_valid"] in (True, False)
    assert row["initial_time_s"] == row["optimal_time_s"] and 0 < row["initial_time_s"] <= row["time_s"]
    assert row["cost"] >= wall.straight_line_distance and row["initial_cost"] >= row["cost"] - 1e-9
    assert trace.shape[1] == 4 and len(trace) >= 1 and trace[-1, 3] == pytest.approx(row["cost"], rel=1e-6)
    assert set(row) | {"problem", "planner", "seed", "reference", "eps", "target"} == set(COLUMNS)


def test_ompl_same_seed_same_path(wall):
    budget = Budget(max_iterations=None, max_time_s=1.0)
    costs = [run_ompl(wall, "RRTConnect", seed, budget, 1e9)[0]["cost"] for seed in (3, 3, 4)]
    assert costs[0] == costs[1] != costs[2]


def test_ompl_unknown_planner(wall):
    with pytest.raises(PierGuardError, match="unknown OMPL planner 'PRM'"):
        run_ompl(wall, "ompl:PRM", 0, Budget(max_time_s=0.1), 1e9)


def _row(problem, planner, **values):
    return {**dict.fromkeys(COLUMNS, ""), "problem": problem, "planner": planner, "eps": "0.01", **values}


def test_times_ratios_and_targets():
    rows = [_row("m-0", "rrt_star", optimal_iteration="1000", optimal_time_s="2.0", initial_time_s="0.1", path_valid="True"),
            _row("m-0", "rbi_rrt_star", optimal_iteration="200", optimal_time_s="0.5", initial_time_s="0.1", path_valid="True"),
            _row("m-0", "neural_rrt_star", optimal_iteration="150", optimal_time_s="0.4", initial_time_s="0.1", path_valid="True"),
            _row("m-0", "pierguard", optimal_iteration="100", optimal_time_s="0.25", initial_time_s="0.05", path_valid="True",
                 heuristic_time_s="0.02", seed="0"),
            _row("m-0", "pierguard", optimal_iteration="", optimal_time_s="", initial_time_s="0.05", path_valid="True", seed="1"),
            _row("m-0", "pierguard", optimal_iteration="100", optimal_time_s="0.2", initial_time_s="0.05", path_valid="True",
                 seed="2"),
            _row("m-0", "ompl:AORRTC", optimal_time_s="0.1", initial_time_s="0.01", path_valid="False"),
            _row("m-0", "ompl:RRTstar", initial_time_s="0.01", path_valid="True")]
    summary, found = table_one(rows), times(rows)
    assert [s["planner"] for s in summary] == ["rrt_star", "rbi_rrt_star", "neural_rrt_star", "pierguard"]
    mine = next(f for f in found if f["planner"] == "pierguard")
    assert (mine["optimal"], mine["reached"], mine["runs"], mine["inference"]) == (0.25, 2, 3, 0.0)
    aorrtc = next(f for f in found if f["planner"] == "ompl:AORRTC")
    assert (aorrtc["colliding"], aorrtc["paths"]) == (1, 1)
    md = times_markdown(found, 0.01)
    assert "| m | ompl:RRTstar | 0.0100 | not reached | 0.0000 | 1/1 | 0/1 | 0/1 |" in md
    text = ratios(summary, found)
    assert "| rrt_star | 10.00 | 8.00 |" in text and "| ompl:AORRTC | – | 0.40 |" in text
    assert "- PierGuard best on every Table I metric: 7/7, met" in text
    rows[1]["optimal_iteration"] = "50"
    assert ("- PierGuard best on every Table I metric: 6/7, MISSED on Optimal Iteration (100.0 vs rbi_rrt_star 50.0)"
            in ratios(table_one(rows), found))
    assert "- RRT* / PierGuard optimal iteration: 10.00 (target >= 10) met" in text
    assert "- best other (neural_rrt_star) / PierGuard optimal iteration: 1.50 (target >= 3) MISSED by 2.00x" in text
    assert "- Neural RRT* / PierGuard optimal iteration: 1.50 (target >= 1.5) met" in text
    assert "- fastest other (neural_rrt_star) / PierGuard median time to optimal: 1.60" in text
    assert "(target >= 1) met" in text.split("fastest other")[1].splitlines()[0]
    assert "- fastest OMPL (ompl:AORRTC) / PierGuard median time to optimal: 0.40" in text
    assert text.split("fastest OMPL")[1].splitlines()[0].endswith("(target >= 10) MISSED by 25.00x")
    assert "- PierGuard's colliding paths: 0/3 (target 0) met" in text
    assert "| m | pierguard | – | – | 100.0 | – | 2/3 |" in scalability(summary, 0.01)
    stricter = ratios(summary, found, targets=Suite.from_dict({**MINIMAL, "targets": {"rrt_star": 20, "neural": 1}}).targets)
    assert "- RRT* / PierGuard optimal iteration: 10.00 (target >= 20) MISSED by 2.00x" in stricter
    assert "- Neural RRT* / PierGuard optimal iteration: 1.50 (target >= 1) met" in stricter
    assert "(target >= 3) MISSED by 2.00x" in stricter
    with pytest.raises(SuiteError, match="unknown target key"):
        Suite.from_dict({**MINIMAL, "targets": {"speed": 2}})



def _runs(planner, times, problem="m-0", metric="optimal_time_s"):
    return [_row(problem, planner, seed=str(seed), **{metric: "" if t is None else str(t), "path_valid": "True"})
            for seed, t in enumerate(times)]


def test_time_ratio_interval_is_paired_seeded_and_exact_on_constant_ratios():
    mine = _runs("pierguard", [0.1, 0.3, 0.2, 0.5, 0.4])
    assert time_ratio_interval(mine, mine) == (1.0, 1.0)
    doubled = _runs("guild_rrt_star", [0.2, 0.6, 0.4, 1.0, 0.8])
    assert time_ratio_interval(doubled, mine) == pytest.approx((2.0, 2.0))
    assert time_ratio_interval(_runs("x", [None] * 5), mine) == (np.inf, np.inf)
    assert time_ratio_interval(mine, _runs("x", [None] * 5)) == (0.0, 0.0)
    assert np.isnan(time_ratio_interval(_runs("x", [None] * 5), _runs("y", [None] * 5))).all()
    noisy = _runs("guild_rrt_star", [0.1, 0.9, 0.15, 0.7, 0.3])
    lo, hi = time_ratio_interval(noisy, mine)
    assert lo < 1.0 < hi and (lo, hi) == time_ratio_interval(noisy, mine)
    assert np.isnan(time_ratio_interval([], [])).all()
    # every resampled ratio lies between the smallest and largest ratio any bootstrap sample can give
    medians = lambda v: sorted(np.median(np.array(v)[list(i)]) for i in np.ndindex(*(5,) * 5))
    a, b = medians([0.1, 0.9, 0.15, 0.7, 0.3]), medians([0.1, 0.3, 0.2, 0.5, 0.4])
    assert a[0] / b[-1] <= lo and hi <= a[-1] / b[0]


def test_targets_check_solves_per_problem_and_report_the_variants():
    rows = (_runs("rrt_star_connect", [0.1, 0.1], metric="initial_time_s")
            + _runs("rrt_star_connect", [0.1, 0.1], problem="m-1", metric="initial_time_s")
            + _runs("pierguard", [0.2, 0.2], metric="initial_time_s")
            + _runs("pierguard", [0.2, None], problem="m-1", metric="initial_time_s"))
    for row in rows:
        row["optimal_time_s"] = row["initial_time_s"]
    rows += _runs("pierguard_unguided", [0.4, 0.4]) + _runs("pierguard_unguided", [0.4, 0.4], problem="m-1")
    text = ratios(table_one(rows), times(rows))
    assert ("- solved at least as often as rrt_star_connect on every problem: PierGuard 3/4, rrt_star_connect 4/4, "
            "MISSED on m-1 (1 vs 2)") in text
    assert "- rrt_star_connect / PierGuard median time to first solution: 0.50 (90 % interval" in text
    assert text.split("time to first solution")[1].splitlines()[0].endswith("(target >= 1) MISSED by 2.00x")
    assert ("- pierguard_unguided (no region at all) / PierGuard median time to optimal: 2.00 (90 % interval "
            in text) and "reached 4/4 against 3/4" in text
    never = rows + _runs("pierguard_corridor", [None, None]) + _runs("pierguard_corridor", [None, None], problem="m-1")
    for row in never:
        if row["planner"] == "pierguard":
            row["optimal_time_s"] = ""
    assert ("- pierguard_corridor (the A* corridor computed at run time instead of the network) / PierGuard median "
            "time to optimal: – (neither median gets there); reached 0/4 against 0/4") in ratios(table_one(never), times(never))

MINIMAL = {"problems": [{"name": "m", "builtin": "map1"}]}


@pytest.mark.parametrize("planner", ["pierguard", "pierguard_corridor"])
def test_runner_hands_the_region_to_the_run_to_compute_and_records_it(planner, monkeypatch, tmp_path):
    """The runner plans through the pipeline of ``pierguard plan`` (the heuristic a function computed on the worker
    thread inside the planner's clock, the model's region or the A* corridor by the recipe's source, switched to at
    the pipeline's fixed count), and its row carries the sampler's own report."""
    from pierguard.bench import runner
    from pierguard.heuristic.labels import corridor
    from pierguard.heuristic.resolve import heuristic_source
    from pierguard.planners import route

    problem = sample_problems(scenes.map1(1, shape=(24, 24, 12)), 1, 0, hard=True)[0]
    seen = {}
    real_plan = route.plan

    def recording(problem, name, **kwargs):
        seen["heuristic"], seen["switch_after"] = kwargs["heuristic"], kwargs["switch_after"]
        result = real_plan(problem, name, **{**kwargs, "budget": Budget(max_iterations=3000)})
        seen["report"] = result.metrics.sampler
        return result

    monkeypatch.setattr(route, "plan", recording)
    row = runner.run_one(problem, planner, 0, Budget(max_iterations=3000), 1.0, 0.01, tmp_path)
    volume = seen["heuristic"]()
    expected = corridor(problem) if planner == "pierguard_corridor" else heuristic_source("model", 1)(problem)
    assert callable(seen["heuristic"]) and np.array_equal(volume, expected)
    assert seen["switch_after"] == route.SWITCH_AFTER
    assert {"deferred_started_s", "deferred_build_s"} <= set(seen["report"])  # 3,000 samples: the build started
    assert row["heuristic_time_s"] == seen["report"]["deferred_build_s"]
    assert row["heuristic_ready_s"] == seen["report"].get("deferred_ready_s")


def test_suite_with_ompl_writes_rows_traces_and_tables(tmp_path):
    suite = Suite.from_dict({"seeds": 1, "planners": ["pierguard", "ompl:RRTConnect"], "budget": {"max_time_s": 1.0},
                             "reference": {"seeds": 1, "seconds": 0.2},
                             "problems": [{"name": "m", "scene": "map1", "scene_seed": 1, "shape": [24, 24, 12]}]})
    rows = read_runs(run_suite(suite, tmp_path, jobs=1))
    assert [(r["planner"], r["status"]) for r in rows] == [("pierguard", "solved"), ("ompl:RRTConnect", "solved")]
    assert rows[1]["heuristic_time_s"] == "0.0" and rows[1]["heuristic_ready_s"] == ""
    assert sorted(p.name for p in (tmp_path / "traces").iterdir()) == ["m-0.ompl-RRTConnect.0.csv", "m-0.pierguard.0.csv"]
    run_suite(suite, tmp_path, jobs=1)
    sessions = json.loads((tmp_path / "sessions.json").read_text())
    assert [(s["suite"], s["jobs"]) for s in sessions] == [("suite", 1), ("suite", 1)]
    assert {"python", "numpy", "numba", "onnxruntime", "ompl"} <= set(sessions[0]["versions"])


def test_a_region_planner_is_warmed_before_its_first_timed_run():
    # In a fresh process nothing is compiled yet: the corridor's A* search and the region
    # sampler's kernel must be ready after the warm-up, not first called in a timed run.
    import subprocess
    import sys

    script = """
import importlib
from pierguard.bench import runner
from pierguard.sampling import kernels
astar = importlib.import_module("pierguard.search.astar")
before = (len(astar._search.signatures), len(kernels.fill_region.signatures))
runner._warmed("pierguard_corridor")
print(before, (len(astar._search.signatures), len(kernels.fill_region.signatures)))
"""
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True)
    assert done.stdout.split("\n")[-2] == "(0, 0) (1, 1)"


def test_a_crash_inside_ompl_ends_that_run_not_the_suite(monkeypatch, tmp_path):
    import os
    import signal

    from pierguard.bench import ompl, runner

    problem = sample_problems(scenes.map1(1, shape=(16, 16, 8)), 1, 0)[0]
    monkeypatch.setattr(ompl, "run_ompl", lambda *args: os.kill(os.getpid(), signal.SIGSEGV))
    row = runner.run_one(problem, "ompl:AORRTC", 0, Budget(max_time_s=0.5), 1.0, 0.01, tmp_path)
    assert row["status"] == "crashed" and row["cost"] is None and row["initial_time_s"] is None
    def out_of_memory(*args):
        raise MemoryError("std::bad_alloc")

    monkeypatch.setattr(ompl, "run_ompl", out_of_memory)
    assert runner.run_one(problem, "ompl:AORRTC", 0, Budget(max_time_s=0.5), 1.0, 0.01, tmp_path)["status"] == "crashed"

    def refused(*args):
        raise PierGuardError("unknown OMPL planner 'X'")

    monkeypatch.setattr(ompl, "run_ompl", refused)
    with pytest.raises(PierGuardError, match="unknown OMPL planner"):
        runner.run_one(problem, "ompl:AORRTC", 0, Budget(max_time_s=0.5), 1.0, 0.01, tmp_path)
    monkeypatch.undo()
    row = runner.run_one(problem, "ompl:AORRTC", 0, Budget(max_time_s=0.5), 1.0, 0.01, tmp_path)
    assert row["status"] == "solved" and row["path_valid"] is True  # a run that does not crash, through the child
