"""The maintainers' release tool installs a run as a model the runtime accepts, with its card."""

import hashlib
import json
from pathlib import Path

from pierguard.heuristic.runtime import SHIPPED_CARD, SHIPPED_MODEL, HeuristicModel
from pierguard.heuristic.train import TrainConfig, train

from repo_scripts import load_script
from tiny import tiny_config


def _tool():
    return load_script("scripts/install_model.py")


def test_install_writes_the_model_and_both_cards(tiny_dataset, tmp_path):
    data = tiny_dataset(5)
    config = tiny_config(epochs=1, max_train=8)
    run = tmp_path / "run"
    history = train(data, TrainConfig.from_dict(config), run)
    models = tmp_path / "models"
    info = _tool().install(run, data, 123.0, models)
    assert (models / SHIPPED_MODEL).read_bytes() == (run / "model.onnx").read_bytes()
    held = json.loads((models / SHIPPED_CARD).read_text())
    assert held == info and held["sha256"] == hashlib.sha256((run / "model.onnx").read_bytes()).hexdigest()
    assert held["epochs"] == 1 and held["metrics"] == history and held["wall_time_s"] == 123.0
    assert held["data"]["samples"] == 20 and held["calibration"] is None
    text = (models / "MODEL_CARD.md").read_text()
    assert f"SHA-256 of the model file: `{held['sha256']}`" in text and "2.0 min wall time" in text
    assert HeuristicModel(models / SHIPPED_MODEL).threshold == held["threshold"]
    assert _tool().MODELS == Path(__file__).resolve().parents[2] / "src" / "pierguard" / "heuristic" / "models"
    assert "labels: grid A* paths" in text and all("--label-path" not in c for c in held["commands"])


def test_the_card_names_any_angle_labels(tmp_path):
    from pierguard.heuristic import dataset as ds

    data = tmp_path / "data"
    ds.build(ds.DatasetSpec(samples=20, size=16, seed=3, problems_per_map=2, maps_per_shard=5, label_path="any_angle"),
             data, jobs=1)
    run = tmp_path / "run"
    train(data, TrainConfig.from_dict(tiny_config(epochs=1, max_train=8)), run)
    info = _tool().install(run, data, None, tmp_path / "models")
    assert info["commands"][0].endswith("--label-path any_angle")
    text = (tmp_path / "models" / "MODEL_CARD.md").read_text()
    assert "labels: any-angle Lazy Theta* paths" in text and "the wall time was not recorded." in text


def test_the_card_says_whether_the_chosen_threshold_reached_the_target():
    def calibration(connectivity: float) -> dict:
        row = {"connectivity": connectivity, "region_voxels": 900.0, "recall": 0.97}
        return {"calibration": {"threshold": 0.05, "target": 0.99, "validation": {"0.1": row | {"connectivity": 0.9},
                                                                                   "0.05": row},
                                "test": {"samples": 10, "connectivity": 0.995, "iou": 0.25, "recall": 0.99,
                                         "region_voxels": 950.0}},
                "data": {"spec": {"size": 64}}}

    reached = _tool()._calibration_text(calibration(0.99))
    missed = _tool()._calibration_text(calibration(0.976))
    assert "**0.05**, the highest whose region joins start and goal on at least\n99 % of validation problems" in reached
    assert "**0.05**, the lowest it tries, since none joins start and goal on\n99 % of validation problems" in missed
    assert "| 0.05 | 97.6 % | 900 | 0.970 |" in missed and "highest" not in missed
