"""The maintainers' lowering tool rewrites a model in place only when it computes the same probabilities."""

import hashlib
import json
import shutil
from pathlib import Path

import onnx
import pytest
import torch

from pierguard.heuristic.lowering import LOWERING
from pierguard.heuristic.network import build_network
from pierguard.heuristic.runtime import SHIPPED_CARD, HeuristicModel

from repo_scripts import load_script
from tiny import unlowered_export

ROOT = Path(__file__).resolve().parents[2]


def _tool(name):
    return load_script(f"scripts/{name}.py")


def _unlowered(path: Path) -> Path:
    torch.manual_seed(0)
    onnx.save(unlowered_export(build_network(grid=16, base_channels=2, attention_strides=(8,)).eval()), path)
    return path


def test_lower_file_rewrites_once_and_the_cards_follow(tmp_path):
    tool = _tool("lower_model")
    models = tmp_path / "models"
    models.mkdir()
    shutil.copy(ROOT / "src" / "pierguard" / "heuristic" / "models" / SHIPPED_CARD, models / SHIPPED_CARD)
    card = json.loads((models / SHIPPED_CARD).read_text())
    path = _unlowered(models / card["model"])
    worst = tool.lower_file(path)
    assert 0 <= worst <= tool.TOLERANCE
    assert HeuristicModel(path).metadata["lowering"] == LOWERING
    with pytest.raises(SystemExit, match="lowered already"):
        tool.lower_file(path)
    info = tool.update_cards(models, worst)
    assert info["sha256"] == hashlib.sha256(path.read_bytes()).hexdigest() == json.loads((models / SHIPPED_CARD).read_text())["sha256"]
    assert info["lowering"] == LOWERING and info["lowered_by"]["max_abs_difference"] == worst
    assert "python scripts/lower_model.py" in (models / "MODEL_CARD.md").read_text()
