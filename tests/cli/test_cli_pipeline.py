"""One planning pipeline for ``plan``, ``inspect`` and ``bench``: fixed by its seed, legs joined, the same path."""

import json

import numpy as np
import pytest

from pierguard.heuristic.resolve import heuristic_source
from pierguard.planners.result import Budget
from pierguard.planners.route import SWITCH_AFTER, RouteOptions, plan_leg, plan_route
from pierguard.problems.generate import sample_problems
from pierguard.world import scenes
from pierguard.world.io import save_grid

from cli_helpers import run


@pytest.fixture(scope="module")
def hard(tmp_path_factory):
    """A seeded map 1 and a hard problem on it (its straight line blocked), saved for the command line."""
    grid = scenes.map1(1, shape=(24, 24, 12))
    problem = sample_problems(grid, 1, 0, hard=True)[0]
    return save_grid(grid, tmp_path_factory.mktemp("pipeline") / "m.npz"), problem


def _plan_args(path, problem, *extra):
    return ["plan", path, "--start", *problem.start, "--goal", *problem.goal, "--clearance", problem.clearance,
            "--max-iter", 4000, "--json", *extra]


@pytest.mark.parametrize("heuristic", ["corridor", "model"])
def test_a_seed_fixes_the_path_of_a_region_planner(monkeypatch, capsys, hard, heuristic):
    path, problem = hard
    args = _plan_args(path, problem, "--planner", "pierguard", "--heuristic", heuristic, "--seed", 3)
    reports = [json.loads(run(monkeypatch, capsys, *args)[1]) for _ in range(2)]
    assert reports[0]["status"] == "solved" and reports[0]["path"] == reports[1]["path"]
    metrics = reports[0]["metrics"]
    assert metrics["heuristic_time_s"] > 0 and metrics["heuristic_ready_s"] > 0
    assert isinstance(metrics["heuristic_waited"], bool)
    assert metrics["sampler"]["deferred_samples"] >= SWITCH_AFTER  # the switch at the fixed count, not when ready


def test_via_points_plan_the_legs_alone_and_join_them(hard):
    _, problem = hard
    safe = problem.checker
    free = sample_problems(problem.grid, 3, 5, clearance=problem.clearance)
    points = [problem.start, free[0].start, free[1].goal, problem.goal]
    options = RouteOptions("pierguard", Budget(max_iterations=1500), 2, heuristic_source("corridor"), "shortcut")
    route = plan_route(safe, points, options)
    alone = [plan_leg(problem.with_endpoints(a, b), options) for a, b in zip(points[:-1], points[1:])]
    assert route.solved and all(leg.solved for leg in alone)
    np.testing.assert_array_equal(route.path, np.vstack([alone[0].path] + [leg.path[1:] for leg in alone[1:]]))
    report = route.to_dict()
    assert report["cost"] == pytest.approx(sum(leg.cost for leg in alone))
    assert report["metrics"]["iterations"] == sum(leg.metrics.iterations for leg in alone)
    assert [leg["cost"] for leg in report["legs"]] == [leg.cost for leg in alone]


@pytest.mark.parametrize("planner", ["pierguard_corridor", "pierguard"])
def test_bench_and_plan_run_the_same_pipeline(monkeypatch, capsys, hard, tmp_path, planner):
    from pierguard.bench import runner

    path, problem = hard
    found = []
    real = runner.plan_leg
    monkeypatch.setattr(runner, "plan_leg", lambda *args, **kwargs: found.append(real(*args, **kwargs)) or found[-1])
    row, _ = runner.run_traced(problem, planner, 4, Budget(max_iterations=4000), 1e-6, 0.01)
    heuristic = ["--heuristic", "corridor"] if planner == "pierguard_corridor" else []
    name = "pierguard" if planner == "pierguard_corridor" else planner
    report = json.loads(run(monkeypatch, capsys, *_plan_args(path, problem, "--planner", name, *heuristic, "--seed", 4,
                                                             "--postprocess", "none"))[1])
    assert row["status"] == report["status"] == "solved" and row["iterations"] == report["metrics"]["iterations"]
    np.testing.assert_allclose(found[-1].path, report["path"], atol=1e-6)


def test_the_inspection_joiner_plans_through_the_pipeline_and_pickles_by_name(hard):
    import pickle

    from pierguard.inspection.join import SEGMENT_BUDGET, PlannedJoin

    _, problem = hard
    join = PlannedJoin("pierguard", heuristic_source("corridor"))
    copy = pickle.loads(pickle.dumps(join))
    alone = plan_leg(problem, RouteOptions("pierguard", SEGMENT_BUDGET, 0, heuristic_source("corridor"), "shortcut"))
    assert alone.solved and copy.heuristic.spec == "corridor"
    assert problem.checker.path_free(copy(problem)) and problem.checker.path_free(join(problem))
    with pytest.raises(Exception, match="needs one"):
        PlannedJoin("pierguard")
