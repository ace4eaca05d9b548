"""A maintainer's release tool: install a training run as the shipped model, with its model card.

Run from a clone: ``python scripts/install_model.py RUN_DIR DATA_DIR [--kind tiles] [--wall-time SECONDS]``.

Copies ``RUN_DIR/model.onnx`` to ``src/pierguard/heuristic/models/`` (or ``--models``)
as the shipped model of its kind (``whole-map``: ``pierguard-g32.onnx``; ``tiles``:
``pierguard-tiles-g32.onnx``) and writes the card twice: the ``.json`` beside it (read by
:func:`pierguard.heuristic.runtime.shipped_model`, with the checksum it checks) and
``MODEL_CARD.md`` (``MODEL_CARD-tiles.md``) for people.
"""

from __future__ import annotations

import argparse
import hashlib
import json
from pathlib import Path

from pierguard.fileio import atomic_write, atomic_write_text
from pierguard.heuristic import dataset as ds
from pierguard.heuristic.runtime import KINDS, HeuristicModel, _names

MODELS = Path(__file__).resolve().parents[1] / "src" / "pierguard" / "heuristic" / "models"


USES = {"whole-map": "used by `pierguard plan\n--planner pierguard` and `--planner neural_rrt_star` unless `--heuristic` says "
                      "otherwise (on a map larger than one tile,\nby the tiles when no tile model is shipped)",
        "tiles": "used by the region planners on maps larger than one\n64^3 tile, tile by tile along a coarse route "
                 "(`pierguard.heuristic.tiles`)"}


def card(run: Path, data: Path, wall_time_s: float | None, config_file: str = "configs/pierguard-g32.toml",
         kind: str = "whole-map") -> dict:
    """The model card of training run ``run`` on dataset ``data``."""
    config = json.loads((run / "config.json").read_text(encoding="utf-8"))
    history = [json.loads(line) for line in (run / "metrics.jsonl").read_text(encoding="utf-8").splitlines()]
    manifest = ds.read_manifest(data)
    model = HeuristicModel(run / "model.onnx")
    calibration_file = run / "calibration.json"
    calibration = json.loads(calibration_file.read_text(encoding="utf-8")) if calibration_file.exists() else None
    return {
        "model": _names(kind)[0],
        "kind": kind,
        "sha256": hashlib.sha256((run / "model.onnx").read_bytes()).hexdigest(),
        "network": config["model"],
        "loss": config["loss"],
        "train": config["train"],
        "threshold": model.threshold,
        "lowering": model.metadata.get("lowering"),
        "data": {"spec": manifest["spec"], "samples": manifest["samples"], "train": manifest["train"],
                 "test": manifest["test"], "generator_version": manifest["generator_version"]},
        "commands": [
            f"pierguard dataset build --out DATA --samples {manifest['spec']['samples']} --size {manifest['spec']['size']} "
            f"--seed {manifest['spec']['seed']}"
            + (f" --families {','.join(manifest['spec']['families'])}" if "families" in manifest["spec"] else "")
            + (f" --label-path {manifest['spec']['label_path']}" if "label_path" in manifest["spec"] else ""),
            f"pierguard train --data DATA --config {config_file} --out RUN",
            "pierguard calibrate --data DATA --run RUN",
        ],
        "calibration": calibration,
        "epochs": history[-1]["epoch"],
        "train_seconds": round(sum(m["train_seconds"] for m in history), 1),
        "wall_time_s": wall_time_s,
        "metrics": history,
    }


def markdown(info: dict) -> str:
    """The card as Markdown."""
    last = info["metrics"][-1]
    net = info["network"]
    rows = "\n".join(
        f"| {m['epoch']} | {m['train_loss']:.4f} | {m['test_loss']:.4f} | {m['iou']:.3f} | {m['recall']:.3f} | "
        f"{100 * m['connectivity']:.1f} % | {m['train_seconds']:.0f} |" for m in info["metrics"])
    wall = f"{info['wall_time_s'] / 60:.1f} min wall time in all" if info["wall_time_s"] else "the wall time was not recorded"
    return f"""# Model card: {info['model']}

The heuristic-region network shipped with PierGuard and {USES[info.get('kind', 'whole-map')]}.

* **Network**: PierGuard Sec. IV.A (two encoders, ASPP, deconvolution decoder with
  self-attention at strides {net['attention_strides']}), grid {net['grid']}^3,
  {net['base_channels']} base channels. Maps of any shape are pooled to the grid and
  the prediction resampled back (`pierguard.heuristic.encoding`); the region is
  probability >= {info['threshold']} in free space.
* **Loss**: `{info['loss']['kind']}` (lambda {info['loss']['lam']}, alpha1 {info['loss']['alpha1']},
  alpha2 {info['loss']['alpha2']}).
* **Data**: {info['data']['samples']} samples at {info['data']['spec']['size']}^3
  (seed {info['data']['spec']['seed']}, {_label_text(info)} dilated by {info['data']['spec']['dilation']} voxels) of the map families
  {', '.join(info['data']['spec'].get('families', ds.FAMILIES))},
  {info['data']['train']} train / {info['data']['test']} test on unseen maps; trained on the
  first {info['train']['max_train'] or info['data']['train']} training samples, measured on the first
  {last['test_samples']} test samples.
* **Training**: {info['epochs']} epochs, batch {info['train']['batch_size']}, Adam at
  {info['train']['learning_rate']}, seed {info['train']['seed']}, {info['train']['threads']} CPU threads;
  {info['train_seconds'] / 60:.1f} min in the batch loops, {wall}.
* **Commands**:

```bash
{chr(10).join(info['commands'])}
```

| epoch | train loss | test loss | IoU | path recall | connectivity | seconds |
|---|---|---|---|---|---|---|
{rows}

{_calibration_text(info)}
{_lowering_text(info)}SHA-256 of the model file: `{info['sha256']}`.
"""


def _label_text(info: dict) -> str:
    if info["data"]["spec"].get("label_path", "astar") == "any_angle":
        return "labels: any-angle Lazy Theta* paths"
    return "labels: grid A* paths"


def _lowering_text(info: dict) -> str:
    if not info.get("lowering"):
        return ""
    by = info.get("lowered_by")
    how = (f" by\n`{by['command']}` after training (largest output difference from the original "
           f"{by['max_abs_difference']:.1e})") if by else " at export"
    return (f"Its 3-D convolutions are computed as 2-D convolutions over depth slices (`{info['lowering']}`,\n"
            f"`pierguard.heuristic.lowering`): the same network, lowered{how}.\n\n")


def _calibration_text(info: dict) -> str:
    found = info.get("calibration")
    if not found:
        return "The threshold was not calibrated; the epoch metrics above are at it.\n"
    test = found["test"]
    rows = "\n".join(f"| {t} | {100 * v['connectivity']:.1f} % | {v['region_voxels']:.0f} | {v['recall']:.3f} |"
                     for t, v in sorted(found["validation"].items(), key=lambda kv: -float(kv[0])))
    reached = found["validation"][str(found["threshold"])]["connectivity"] >= found["target"]
    rule = (f"the highest whose region joins start and goal on at least\n{100 * found['target']:.0f} % of validation problems"
            if reached else
            f"the lowest it tries, since none joins start and goal on\n{100 * found['target']:.0f} % of validation problems")
    return f"""The epoch metrics above are at threshold 0.5. `pierguard calibrate` then chose the
threshold **{found['threshold']}**, {rule} (training-split samples not trained on, on
their own maps):

| threshold | validation connectivity | region voxels | path recall |
|---|---|---|---|
{rows}

At {found['threshold']} on {test['samples']} test problems (unseen maps): connectivity
**{100 * test['connectivity']:.1f} %**, IoU {test['iou']:.3f}, path recall {test['recall']:.3f},
{test['region_voxels']:.0f} region voxels on average (of {info['data']['spec']['size']}^3).
"""


def install(run: Path, data: Path, wall_time_s: float | None = None, models: Path = MODELS,
            config_file: str = "configs/pierguard-g32.toml", kind: str = "whole-map") -> dict:
    """Copy the run's model into ``models`` (the package's by default) as the model of ``kind`` and write both
    cards; return the card."""
    info = card(run, data, wall_time_s, config_file, kind)
    model = (run / "model.onnx").read_bytes()
    name, card_name = _names(kind)
    atomic_write(models / name, lambda handle: handle.write(model))
    atomic_write_text(models / card_name, json.dumps(info, indent=1, sort_keys=True))
    atomic_write_text(models / ("MODEL_CARD.md" if kind == "whole-map" else f"MODEL_CARD-{kind}.md"), markdown(info))
    return info


def main() -> None:
    parser = argparse.ArgumentParser(description="Install a training run as the shipped heuristic model.")
    parser.add_argument("run", type=Path)
    parser.add_argument("data", type=Path)
    parser.add_argument("--wall-time", type=float, default=None, help="Wall time of the training command, seconds.")
    parser.add_argument("--models", type=Path, default=MODELS, help="Folder to install into (default: the package's).")
    parser.add_argument("--config", default="configs/pierguard-g32.toml", help="The training config, as the card cites it.")
    parser.add_argument("--kind", choices=KINDS, default="whole-map", help="Which shipped model the run becomes.")
    args = parser.parse_args()
    info = install(args.run, args.data, args.wall_time, args.models, args.config, args.kind)
    measured = info["calibration"]["test"] if info["calibration"] else info["metrics"][-1]
    print(f"installed {info['model']} ({info['epochs']} epochs, threshold {info['threshold']}, "
          f"test connectivity {100 * measured['connectivity']:.1f} %)")


if __name__ == "__main__":
    main()
