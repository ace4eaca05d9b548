import json

import pytest
import torch

from pierguard.errors import TrainError
from pierguard.heuristic import dataset as ds
from pierguard.heuristic.train import TrainConfig, train

from tiny import tiny_config

CONFIG = tiny_config(epochs=2, max_train=12)


@pytest.fixture(scope="module")
def data(tiny_dataset):
    return tiny_dataset(2)


def _weights(run):
    return torch.load(run / "checkpoint.pt", weights_only=True)["model"]


def test_run_writes_metrics_checkpoint_and_model(data, tmp_path):
    history = train(data, TrainConfig.from_dict(CONFIG), tmp_path / "run")
    assert [m["epoch"] for m in history] == [1, 2]
    lines = (tmp_path / "run" / "metrics.jsonl").read_text().splitlines()
    assert [json.loads(line) for line in lines] == history
    assert set(history[0]) >= {"train_loss", "test_loss", "iou", "recall", "connectivity"}
    assert 0.0 <= history[-1]["connectivity"] <= 1.0 and history[-1]["test_samples"] == 4
    assert (tmp_path / "run" / "model.onnx").stat().st_size > 1000


def test_resume_equals_an_uninterrupted_run(data, tmp_path):
    whole = tmp_path / "whole"
    train(data, TrainConfig.from_dict(CONFIG), whole)
    split = tmp_path / "split"
    one = json.loads(json.dumps(CONFIG))
    one["train"]["epochs"] = 1
    train(data, TrainConfig.from_dict(one), split)
    history = train(data, TrainConfig.from_dict(CONFIG), split, resume=True)
    assert [m["epoch"] for m in history] == [1, 2]
    a, b = _weights(whole), _weights(split)
    assert all(torch.equal(a[k], b[k]) for k in a)


def test_existing_run_needs_resume_and_the_same_config(data, tmp_path):
    one = json.loads(json.dumps(CONFIG))
    one["train"]["epochs"] = 1
    train(data, TrainConfig.from_dict(one), tmp_path / "run")
    with pytest.raises(TrainError, match="pass --resume"):
        train(data, TrainConfig.from_dict(one), tmp_path / "run")
    other = json.loads(json.dumps(one))
    other["train"]["learning_rate"] = 0.5
    with pytest.raises(TrainError, match="another config"):
        train(data, TrainConfig.from_dict(other), tmp_path / "run", resume=True)


def test_config_errors(tmp_path):
    with pytest.raises(TrainError, match="unknown config section"):
        TrainConfig.from_dict({"optimizer": {}})
    with pytest.raises(TrainError, match="bad training config"):
        TrainConfig.from_dict({"train": {"epoch": 3}})
    with pytest.raises(TrainError, match="bad training config"):
        TrainConfig.from_dict({"loss": {"kind": "dice"}})
    bad = tmp_path / "bad.toml"
    bad.write_text("[model\n")
    with pytest.raises(TrainError, match="not a TOML file"):
        TrainConfig.load(bad)
    with pytest.raises(TrainError, match="not found"):
        TrainConfig.load(tmp_path / "none.toml")


def test_calibration_picks_the_highest_connected_threshold(data, tmp_path):
    from pierguard.heuristic.calibrate import THRESHOLDS, calibrate
    from pierguard.heuristic.region import connected, region_mask
    from pierguard.heuristic.runtime import HeuristicModel

    one = json.loads(json.dumps(CONFIG))
    one["train"].update(epochs=1, max_train=8)
    run = tmp_path / "run"
    train(data, TrainConfig.from_dict(one), run)
    report = calibrate(data, run, validation=4, test=4, target=0.75)
    passing = [t for t in THRESHOLDS if report["validation"][str(t)]["connectivity"] >= 0.75]
    assert report["threshold"] == (max(passing) if passing else min(THRESHOLDS))
    model = HeuristicModel(run / "model.onnx")
    assert model.threshold == report["threshold"]
    joined = [connected(region_mask(model.probability(s.blocked, s.start, s.goal), s.blocked, s.start, s.goal,
                                    model.threshold), s.start, s.goal) for s in ds.iter_samples(data, "test", 4)]
    assert report["test"]["connectivity"] == sum(joined) / 4 and report["test"]["samples"] == 4
    assert json.loads((run / "calibration.json").read_text()) == json.loads(json.dumps(report))
    with pytest.raises(TrainError, match="fewer than 100 for validation"):
        calibrate(data, run, validation=100)
