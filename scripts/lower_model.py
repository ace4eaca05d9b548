"""A maintainer's release tool: lower a heuristic model's 3-D convolutions in place, checked against the original.

Run from a clone: ``python scripts/lower_model.py [MODEL.onnx]`` (default: the shipped
model, whose two cards then get the new checksum and a note of the lowering).

Models exported by :func:`pierguard.heuristic.export.export_onnx` are lowered already;
this converts one exported before (:mod:`pierguard.heuristic.lowering`). The lowered
model must give the original's probabilities within 1e-5 on encoded problems of the
paper's map families and on random inputs, or nothing is written.
"""

from __future__ import annotations

import argparse
import hashlib
import importlib.util
import json
import sys
from pathlib import Path

import numpy as np
import onnx

from pierguard.fileio import atomic_write, atomic_write_text
from pierguard.heuristic.encoding import encode
from pierguard.heuristic.lowering import LOWERING, lower
from pierguard.heuristic.runtime import SHIPPED_CARD, HeuristicModel
from pierguard.problems.generate import sample_problems
from pierguard.world import scenes

MODELS = Path(__file__).resolve().parents[1] / "src" / "pierguard" / "heuristic" / "models"
TOLERANCE = 1e-5


def check_inputs(grid: int, seed: int = 0) -> list[tuple[np.ndarray, np.ndarray]]:
    """Network inputs: two hard problems on each paper map family (64^3) and two random pairs."""
    found = []
    for family in (scenes.map1, scenes.map2):
        for problem in sample_problems(family(seed, shape=(64, 64, 64)), 2, rng=seed, hard=True):
            inflated = problem.checker.inflated
            e1, e2 = encode(problem.checker.blocked, inflated.voxel_of(problem.start), inflated.voxel_of(problem.goal), grid)
            found.append((e1[None], e2[None]))
    rng = np.random.default_rng(seed)
    found += [(rng.random((1, 1, grid, grid, grid), dtype=np.float32),
               (rng.random((1, 1, grid, grid, grid)) < 0.3).astype(np.float32)) for _ in range(2)]
    return found


def lower_file(path: Path) -> float:
    """Lower the model at ``path`` in place; return the largest difference from the original's output."""
    original = path.read_bytes()
    before = HeuristicModel.from_bytes(original, str(path))
    if "lowering" in before.metadata:
        raise SystemExit(f"{path}: lowered already ({before.metadata['lowering']})")
    lowered = lower(onnx.load_from_string(original)).SerializeToString()
    after = HeuristicModel.from_bytes(lowered, "lowered")
    worst = max(float(np.abs(before.run(e1, e2) - after.run(e1, e2)).max()) for e1, e2 in check_inputs(before.grid))
    if worst > TOLERANCE:
        raise SystemExit(f"{path}: the lowered model differs from the original by {worst:.2e}; nothing written")
    atomic_write(path, lambda handle: handle.write(lowered))
    return worst


def _install_tool():
    spec = importlib.util.spec_from_file_location("install_model", Path(__file__).with_name("install_model.py"))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def update_cards(models: Path, worst: float) -> dict:
    """Give the shipped model's cards in ``models`` the lowered file's checksum and a note of the lowering."""
    info = json.loads((models / SHIPPED_CARD).read_text(encoding="utf-8"))
    info["sha256"] = hashlib.sha256((models / info["model"]).read_bytes()).hexdigest()
    info["lowering"] = LOWERING
    info["lowered_by"] = {"command": "python scripts/lower_model.py", "max_abs_difference": worst}
    atomic_write_text(models / SHIPPED_CARD, json.dumps(info, indent=1, sort_keys=True))
    atomic_write_text(models / "MODEL_CARD.md", _install_tool().markdown(info))
    return info


def main() -> None:
    parser = argparse.ArgumentParser(description="Lower a heuristic model's 3-D convolutions in place.")
    parser.add_argument("model", type=Path, nargs="?", default=None, help="Default: the shipped model.")
    args = parser.parse_args()
    shipped = args.model is None
    path = MODELS / json.loads((MODELS / SHIPPED_CARD).read_text(encoding="utf-8"))["model"] if shipped else args.model
    if not path.is_file():
        sys.exit(f"{path}: no such model file")
    worst = lower_file(path)
    if shipped:
        update_cards(MODELS, worst)
    print(f"lowered {path} (largest difference from the original {worst:.1e})")


if __name__ == "__main__":
    main()
