import csv
import json

import numpy as np
import pytest

from tests.repo_scripts import ROOT, load_script

SUITE = """name = "mini"
eps = 0.001
planners = ["rrt_star_connect"]
[reference]
seeds = 1
seconds = 0.2
[[problems]]
name = "m1"
scene = "map1"
scene_seed = 1
shape = [24, 24, 12]
count = 2
problem_seed = 3
"""


@pytest.fixture(scope="module")
def trial():
    return load_script("benchmarks/recipe_trial.py")


@pytest.fixture(scope="module")
def guard():
    return load_script("examples/region_guard.py")


def test_share_inside_counts_four_points_per_voxel(guard):
    mask = np.zeros((6, 2, 2), bool)
    mask[:2] = True
    # 17 points at x = 0.5 + 4 b / 17, b = 0..16: x < 2 for b <= 6
    assert guard.share_inside(mask, np.array([[0.5, 0.5, 0.5], [4.5, 0.5, 0.5]]), 2) == 7 / 17
    assert guard.share_inside(mask, np.array([[0.5, 0.5, 0.5], [1.5, 1.5, 1.5]]), 2) == 1.0
    assert guard.share_inside(mask, np.zeros((1, 3)), 1) == 1.0


def test_region_guard_gives_way_only_to_a_cheaper_solution_outside(guard):
    from pierguard.problems.problem import Problem
    from pierguard.sampling import UniformSampler
    from pierguard.world.grid import OccupancyGrid

    problem = Problem(OccupancyGrid(np.zeros((6, 2, 2), bool), 1.0), (0.5, 0.5, 0.5), (5.5, 0.5, 0.5), clearance=0.0)
    mask = np.zeros((6, 2, 2), bool)
    mask[:, 0, 0] = True
    guarded, fallback = UniformSampler(problem), UniformSampler(problem)
    sampler = guard.RegionGuard(guarded, fallback, mask)
    inside = np.array([[0.5, 0.5, 0.5], [5.5, 0.5, 0.5]])
    outside = np.array([[0.5, 0.5, 0.5], [0.5, 1.5, 1.5], [5.5, 1.5, 1.5], [5.5, 0.5, 0.5]])
    assert guard.share_inside(mask, outside, 4) < guard.INSIDE <= guard.share_inside(mask, inside, 2)
    assert sampler._judge(np.inf, inside[:0]) is guarded
    assert sampler._judge(12.0, outside) is guarded  # nothing inside yet to be beaten
    assert sampler._judge(10.0, inside) is guarded and sampler.best_inside == 10.0
    assert sampler._judge(9.0, outside) is fallback
    assert sampler._judge(9.0, outside) is fallback
    assert sampler._judge(8.0, inside) is guarded and sampler.best_inside == 8.0


def test_trial_plans_a_recipe_of_ones_own_beside_a_registered_planner(trial, tmp_path, capsys):
    (tmp_path / "mini.toml").write_text(SUITE)
    rows = tmp_path / "runs.csv"
    code = trial.main(["rrt_star_connect", "region_guard", "--recipes", str(ROOT / "examples" / "region_guard.py"),
                       "--suites", str(tmp_path / "mini.toml"), "--seeds", "2", "--seconds", "0.3",
                       "--results", str(tmp_path / "results"), "--csv", str(rows)])
    out = capsys.readouterr().out.splitlines()
    assert code == 0
    assert [line.split(":")[0] for line in out[:2]] == ["m1-0", "m1-1"]
    assert all("rrt_star_connect" in line and "region_guard" in line and "/2)" in line for line in out[:2])
    assert out[2].startswith("region_guard / rrt_star_connect: ")
    held = json.loads((tmp_path / "results" / "mini" / "references.json").read_text())
    assert sorted(held) == ["m1-0", "m1-1"]
    written = list(csv.DictReader(rows.open()))
    assert [(r["problem"], r["seed"], r["planner"]) for r in written] == [
        (p, s, n) for p in ("m1-0", "m1-1") for s in "01" for n in ("rrt_star_connect", "region_guard")]
    assert all(r["status"] == "solved" and r["path_valid"] == "True" for r in written)
    assert all(float(r["target"]) == pytest.approx(1.001 * held[r["problem"]]["cost"]) for r in written)
    guarded = [r for r in written if r["planner"] == "region_guard"]
    assert all(r["heuristic_time_s"] not in ("", "0.0") for r in guarded)  # its region came from the shipped model
    # (the target lies within 0.1 % of the reference, so no run ends before the region is built)


def test_trial_refuses_bad_input_in_one_line(trial, tmp_path, capsys):
    (tmp_path / "clash.py").write_text("from pierguard.planners.registry import PLANNERS\nRECIPES = [PLANNERS['pierguard']]\n")
    (tmp_path / "empty.py").write_text("X = 1\n")
    (tmp_path / "broken.py").write_text("import no_such_module\n")
    cases = [
        (["pierguard", "magic"], "unknown planner 'magic'"),
        (["pierguard", "pierguard"], "two or more different planners"),
        (["pierguard", "rrt_star", "--seeds", "0"], "--seeds must be at least 1"),
        (["pierguard", "rrt_star", "--recipes", str(tmp_path / "none.py")], "does not exist"),
        (["pierguard", "rrt_star", "--recipes", str(tmp_path / "clash.py")], "has the name of another planner"),
        (["pierguard", "rrt_star", "--recipes", str(tmp_path / "empty.py")], "must define RECIPES"),
        (["pierguard", "rrt_star", "--recipes", str(tmp_path / "broken.py")], "does not run: ModuleNotFoundError"),
        (["pierguard", "rrt_star", "--suites", "atlantis"], "no suite 'atlantis'"),
    ]
    for argv, message in cases:
        assert trial.main(argv) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and message in err


def test_trial_stopped_before_a_run_reports_nothing_measured(trial, tmp_path, capsys):
    (tmp_path / "mini.toml").write_text(SUITE)
    args = trial.argparse.Namespace(planners=["rrt_star_connect", "rrt_star"], recipes=[], suites=str(tmp_path / "mini.toml"),
                                    problems="m1-0", seeds=2, first_seed=0, seconds=0.3, results=tmp_path, csv=None)
    assert trial._trial(args, stop=[True]) == 130
    captured = capsys.readouterr()
    assert captured.out == "rrt_star / rrt_star_connect: no problem where both medians are finite\n"
    assert "interrupted" in captured.err
