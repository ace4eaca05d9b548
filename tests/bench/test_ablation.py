import json

import numpy as np
import pytest

from pierguard.bench.ablation import OPTIMAL_FACTOR, ablation_table, held_out_problems, reference_cost, run_ablation
from pierguard.heuristic.train import TrainConfig
from pierguard.planners.api import plan
from pierguard.planners.result import Budget

from tiny import tiny_config

CONFIG = tiny_config(epochs=1, max_train=8)


@pytest.fixture(scope="module")
def data(tiny_dataset):
    return tiny_dataset(3)


def test_problems_come_from_unseen_maps(data):
    problems = held_out_problems(data, 3, family=None)
    assert [p.name.split("-")[-1] for p in problems] == ["4", "4", "9"]
    for problem in problems:
        assert problem.clearance == 0.0
        assert reference_cost(problem) >= problem.straight_line_distance - 1e-9


def test_four_variants_the_run_without_a_region_and_a_table(data, tmp_path):
    rows = run_ablation(data, TrainConfig.from_dict(CONFIG), tmp_path, problems=1, seeds=2, max_iterations=3000, family="map1")
    assert [r["loss"] for r in rows] == ["bce", "path", "haus", "total", "none"]
    for row in rows[:4]:
        assert row["runs"] == 2 and row["solved"] == 1.0 and 0.0 <= row["connectivity"] <= 1.0
        assert (tmp_path / row["loss"] / "model.onnx").exists()
    (problem,) = held_out_problems(data, 1, family="map1")
    budget = Budget(max_iterations=3000, target_cost=OPTIMAL_FACTOR * reference_cost(problem))
    direct = [plan(problem, "pierguard_unguided", budget=budget, rng=seed).metrics for seed in range(2)]
    none = rows[4]
    assert none["connectivity"] is None and none["runs"] == 2 and none["solved"] == 1.0
    assert none["initial_iteration"] == np.mean([m.initial_iteration for m in direct])
    reached = [m.optimal_iteration for m in direct if m.optimal_iteration is not None]
    assert none["optimal_reached"] == len(reached) / 2
    assert none["optimal_iteration"] == (np.mean(reached) if reached else None)
    saved = json.loads((tmp_path / "ablation.json").read_text())
    assert saved["rows"] == rows and saved["seeds"] == 2
    table = (tmp_path / "ablation.md").read_text()
    assert table.splitlines()[0].startswith("| Method | Connectivity") and "| L_total |" in table
    assert table.splitlines()[-1].startswith("| no region | - |")
    assert ablation_table(rows) == table


def test_variants_trained_side_by_side_on_ray_give_the_rows_of_a_sequential_run(data, tmp_path, ray_local):
    config = TrainConfig.from_dict(CONFIG)
    alone = run_ablation(data, config, tmp_path / "alone", problems=1, seeds=1, max_iterations=2000, family="map1")
    spread = run_ablation(data, config, tmp_path / "ray", problems=1, seeds=1, max_iterations=2000, family="map1",
                          jobs=2, ray=ray_local)
    assert [r["loss"] for r in spread] == ["bce", "path", "haus", "total", "none"] and spread == alone
    for kind in ("bce", "total"):
        assert (tmp_path / "ray" / kind / "model.onnx").read_bytes() == (tmp_path / "alone" / kind / "model.onnx").read_bytes()


def test_the_spec_takes_its_fields_one_by_one_and_refuses_others(tmp_path):
    from pierguard.bench.ablation import AblationSpec

    assert AblationSpec(problems=1).seeds == AblationSpec().seeds
    with pytest.raises(TypeError):
        run_ablation(tmp_path, TrainConfig.from_dict(CONFIG), tmp_path, runs=3)
