import json

import pytest

from pierguard.bench.ablation import ablation_table, held_out_problems, reference_cost, run_ablation
from pierguard.heuristic.train import TrainConfig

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


def test_four_variants_and_a_table(data, tmp_path):
    rows = run_ablation(data, TrainConfig.from_dict(CONFIG), tmp_path, problems=1, seeds=2, max_iterations=3000, family="map1")
    assert [r["loss"] for r in rows] == ["bce", "path", "haus", "total"]
    for row in rows:
        assert row["runs"] == 2 and row["solved"] == 1.0 and 0.0 <= row["connectivity"] <= 1.0
        assert (tmp_path / row["loss"] / "model.onnx").exists()
    saved = json.loads((tmp_path / "ablation.json").read_text())
    assert saved["rows"] == rows and saved["seeds"] == 2
    table = (tmp_path / "ablation.md").read_text()
    assert table.splitlines()[0].startswith("| Method | Connectivity") and "| L_total |" in table
    assert ablation_table(rows) == table
