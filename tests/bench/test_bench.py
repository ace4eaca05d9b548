import shutil
import signal
import subprocess
import sys
import time
import tomllib

import numpy as np
import pytest

from pierguard.bench.figures import best_cost_at, write_figures
from pierguard.bench.runner import COLUMNS, run_suite
from pierguard.bench.suite import Suite, SuiteError
from pierguard.bench.tables import latex, markdown, read_runs, table_one

SUITE = {"name": "mini", "seeds": 2, "planners": ["rrt_star", "rrt_star_connect"], "budget": {"max_iterations": 1500},
         "problems": [{"name": "m1", "scene": "map1", "scene_seed": 1, "shape": [24, 24, 12], "count": 2, "problem_seed": 3}]}


def test_suite_errors():
    with pytest.raises(SuiteError, match="unknown planner"):
        Suite.from_dict({**SUITE, "planners": ["rrt_star", "magic"]})
    with pytest.raises(SuiteError, match="at least one"):
        Suite.from_dict({**SUITE, "problems": []})
    with pytest.raises(SuiteError, match="unique name"):
        Suite.from_dict({**SUITE, "problems": SUITE["problems"] * 2})
    with pytest.raises(SuiteError, match="unknown suite key"):
        Suite.from_dict({**SUITE, "speed": 3})
    assert Suite.from_dict({**SUITE, "budget": {"max_time_s": 2.0}}).budget.max_iterations is None
    with pytest.raises(SuiteError, match="unknown budget key"):
        Suite.from_dict({**SUITE, "budget": {"max_iter": 5}})
    with pytest.raises(SuiteError, match="unknown scene 'atlantis'"):  # on loading, before a results folder exists
        Suite.from_dict({**SUITE, "problems": [{"name": "x", "scene": "atlantis"}]})


def test_scenario_and_map_problems(tmp_path):
    (tmp_path / "room.3dmap").write_text("voxel 8 8 8\n4 4 4\n")
    (tmp_path / "room.3dscen").write_text("version 1\nroom.3dmap\n0 0 0 7 7 7 12.12 1.0\n1 1 1 6 6 6 8.66 1.0\n")
    suite = Suite.from_dict({**SUITE, "problems": [{"name": "scen", "scen": "room.3dscen", "clearance": 0.0}]}, tmp_path)
    problems = suite.problems()
    assert [p.name for p in problems] == ["scen-0", "scen-1"]
    assert problems[1].start.tolist() == [1.5, 1.5, 1.5] and problems[0].metadata["scen_optimal"] == 12.12
    rows = "".join(f"{i} 0 0 7 7 {i % 8} {length} 1.0\n" for i, length in enumerate([3.0, 9.0, 5.0, 9.5, 1.0, 7.0]))
    (tmp_path / "many.3dscen").write_text("version 1\nroom.3dmap\n" + rows)
    entry = {"name": "long", "scen": "many.3dscen", "clearance": 0.0, "longest": 3, "lines": [0, 5]}
    longest = Suite.from_dict({**SUITE, "problems": [entry]}, tmp_path).problems()
    assert [p.metadata["scen_optimal"] for p in longest] == [9.0, 5.0, 9.5]  # the three longest of rows 0-4, in order


def test_runs_resume_and_table(tmp_path):
    suite = Suite.from_dict(SUITE)
    runs = run_suite(suite, tmp_path, jobs=1)
    rows = read_runs(runs)
    assert len(rows) == 2 * 2 * 2 and list(rows[0]) == list(COLUMNS)
    assert [(r["problem"], r["seed"], r["planner"]) for r in rows] == [
        (problem, seed, planner) for problem in ("m1-0", "m1-1") for seed in "01" for planner in SUITE["planners"]]
    assert all(r["path_valid"] == "True" and r["status"] == "solved" for r in rows)
    assert len(list((tmp_path / "traces").iterdir())) == 8
    text = runs.read_text()
    lines = text.splitlines(keepends=True)
    runs.write_text("".join(lines[:4]) + lines[4][:20])
    run_suite(suite, tmp_path, jobs=1)
    again = read_runs(runs)
    key = lambda r: (r["problem"], r["planner"], r["seed"])
    assert sorted(map(key, again)) == sorted(map(key, rows))
    assert [r["cost"] for r in sorted(again, key=key)] == [r["cost"] for r in sorted(rows, key=key)]
    written = write_figures(tmp_path)
    assert [p.name for p in written] == ["boxplots-m1.png", "convergence-m1.png"]
    assert all(p.read_bytes()[:4] == b"\x89PNG" for p in written)


def test_best_cost_at_times():
    trace = np.array([[10, 5, 0.5, 30.0], [20, 9, 1.5, 25.0], [40, 12, 3.0, 24.0]])
    got = best_cost_at(trace, np.array([0.1, 0.5, 1.0, 2.0, 5.0]))
    assert got.tolist() == [np.inf, 30.0, 30.0, 25.0, 24.0]
    assert best_cost_at(np.empty((0, 4)), np.array([1.0])).tolist() == [np.inf]


def test_table_means_over_reached_runs():
    row = dict.fromkeys(COLUMNS, "")
    rows = [{**row, "problem": "m1-0", "planner": "pierguard", "initial_iteration": "10", "optimal_iteration": "100"},
            {**row, "problem": "m1-1", "planner": "pierguard", "initial_iteration": "20", "optimal_iteration": ""},
            {**row, "problem": "m1-0", "planner": "rrt_star", "initial_iteration": "30", "optimal_iteration": ""}]
    summary = table_one(rows)
    assert [(s["planner"], s["initial_iteration"], s["optimal_iteration"], s["reached"], s["runs"]) for s in summary] == [
        ("rrt_star", 30.0, None, 0, 1), ("pierguard", 15.0, 100.0, 1, 2)]
    md = markdown(summary, 0.01)
    assert "within 1 % of the reference" in md and "| m1 | pierguard | 15.0 |" in md and "| 1/2 |" in md
    assert r"pierguard & 15.0" in latex(summary, 0.01)


def test_bench_killed_midway_resumes_without_losing_or_repeating_runs(tmp_path):
    """A real SIGKILL mid-run; the rerun completes every run once, with the costs of an uninterrupted run."""
    suite_text = (
        'name = "kill"\nseeds = 6\nplanners = ["rrt_star", "informed_rrt_star"]\n'
        '[reference]\nseeds = 1\nseconds = 0.2\n[budget]\nmax_iterations = 4000\n'
        '[[problems]]\nname = "m"\nscene = "map1"\nscene_seed = 1\nshape = [24, 24, 12]\ncount = 2\nproblem_seed = 3\n')
    (tmp_path / "kill.toml").write_text(suite_text)
    out = tmp_path / "out"
    command = [sys.executable, "-m", "pierguard", "bench", str(tmp_path / "kill.toml"), "--out", str(out), "--jobs", "1"]
    child = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    runs = out / "runs.csv"
    deadline = time.monotonic() + 120
    while (not runs.exists() or runs.read_text().count("\n") < 4) and time.monotonic() < deadline:
        time.sleep(0.01)
    child.send_signal(signal.SIGKILL)
    child.wait()
    assert runs.read_text().count("\n") - 1 >= 3  # killed after three runs at the earliest, whenever it landed
    done = subprocess.run(command, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    rows = read_runs(runs)
    keys = [(r["problem"], r["planner"], r["seed"]) for r in rows]
    assert len(keys) == len(set(keys)) == 2 * 2 * 6
    assert all(r["status"] == "solved" and r["path_valid"] == "True" for r in rows)
    fresh = tmp_path / "fresh"
    fresh.mkdir()
    shutil.copyfile(out / "references.json", fresh / "references.json")
    again = read_runs(run_suite(Suite.from_dict(tomllib.loads(suite_text)), fresh, jobs=1))
    key = lambda r: (r["problem"], r["planner"], r["seed"])
    assert [r["cost"] for r in sorted(rows, key=key)] == [r["cost"] for r in sorted(again, key=key)]
