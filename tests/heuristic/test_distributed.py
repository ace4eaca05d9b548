"""Data-parallel training under torchrun (2 CPU processes, gloo) ends where one process ends."""

import json
import subprocess
import sys

import pytest
import torch

from pierguard.heuristic.train import TrainConfig, train

from cli_helpers import one_line_error, run
from tiny import tiny_config

TOLERANCE = 1e-5
"""Relative difference allowed between the runs' losses and held-out figures: summation order only."""
WEIGHT_TOLERANCE = 1e-5
"""Absolute difference within which the runs' weights agree, on all but :data:`FLIPPED` of them. Adam divides each
gradient by its own running size, so a component whose gradient is zero but for rounding moves a whole step
(the learning rate) one way or the other on a summation-order difference; the losses show the two networks compute
the same function."""
FLIPPED = 1e-3
"""The largest share of weights allowed beyond :data:`WEIGHT_TOLERANCE` (each by at most two steps a step taken)."""


@pytest.fixture(scope="module")
def data(tiny_dataset):
    return tiny_dataset(7)


def _config(tmp_path):
    config = tiny_config(epochs=2, max_train=12)  # batches of 4: three a epoch, two rows per process
    path = tmp_path / "tiny.toml"
    model = config["model"]
    path.write_text(f"[model]\ngrid = {model['grid']}\nbase_channels = {model['base_channels']}\n"
                    f"attention_strides = {model['attention_strides']}\n[train]\n"
                    + "".join(f"{k} = {v}\n" for k, v in config["train"].items()))
    return TrainConfig.from_dict(config), path


def test_two_processes_train_the_network_one_process_trains(data, tmp_path):
    config, path = _config(tmp_path)
    alone = train(data, config, tmp_path / "alone")
    command = [sys.executable, "-m", "torch.distributed.run", "--standalone", "--nproc-per-node", "2",
               "-m", "pierguard", "train", "--data", str(data), "--config", str(path), "--out", str(tmp_path / "ddp"),
               "--distributed"]
    done = subprocess.run(command, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    spread = [json.loads(line) for line in (tmp_path / "ddp" / "metrics.jsonl").read_text().splitlines()]
    assert [m["epoch"] for m in spread] == [1, 2] and all(m["processes"] == 2 for m in spread)
    for one, two in zip(alone, spread):
        for key in ("train_loss", "test_loss", "iou", "recall", "connectivity"):
            assert two[key] == pytest.approx(one[key], rel=TOLERANCE, abs=1e-7), key
    weights = [torch.load(tmp_path / run / "checkpoint.pt", weights_only=True)["model"] for run in ("alone", "ddp")]
    assert weights[0].keys() == weights[1].keys()
    learned = [k for k, v in weights[0].items() if v.is_floating_point() and "running" not in k]
    gaps = torch.cat([(weights[0][k] - weights[1][k]).abs().flatten() for k in learned])
    steps = 2 * 3  # epochs x batches
    assert float((gaps > WEIGHT_TOLERANCE).float().mean()) <= FLIPPED
    assert float(gaps.max()) <= 2 * config.train.learning_rate * steps
    for name, value in weights[0].items():
        if not value.is_floating_point():
            assert torch.equal(weights[1][name], value), name  # batch counts
    assert (tmp_path / "ddp" / "model.onnx").exists()


def test_distributed_without_torchrun_is_one_line_and_writes_nothing(monkeypatch, capsys, data, tmp_path):
    for variable in ("RANK", "WORLD_SIZE", "LOCAL_RANK", "MASTER_ADDR", "MASTER_PORT"):
        monkeypatch.delenv(variable, raising=False)
    _, path = _config(tmp_path)
    code, _, err = run(monkeypatch, capsys, "train", "--data", data, "--config", path, "--out", tmp_path / "run",
                       "--distributed")
    assert "--distributed runs under torchrun" in one_line_error(code, err)
    assert not (tmp_path / "run").exists()
