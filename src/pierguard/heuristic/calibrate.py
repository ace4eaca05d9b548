"""Choosing the region threshold on validation problems, then measuring it on the test split.

The threshold turns the network's probability into the region the planners sample
(:mod:`pierguard.heuristic.region`). The highest of :data:`THRESHOLDS` whose region
joins start and goal on at least ``target`` of the validation problems is chosen:
validation problems are training-split samples the run did not train on (the ones
after its first ``max_train``), on maps disjoint from both the trained-on and the test
maps. The choice is written into the ONNX model's metadata, and the test split is then
measured at it: connectivity, IoU, path recall and region size.
"""

from __future__ import annotations

import itertools
import json
import os
from collections.abc import Callable
from pathlib import Path

import numpy as np
import onnx

from pierguard.errors import TrainError
from pierguard.fileio import atomic_write, atomic_write_text
from pierguard.heuristic import dataset as ds
from pierguard.heuristic.region import region_mask, region_scores
from pierguard.heuristic.runtime import HeuristicModel
from pierguard.progress import stage_counter

THRESHOLDS = (0.5, 0.4, 0.3, 0.25, 0.2, 0.15, 0.1, 0.05)
DEFAULT_TARGET = 0.99


def _scores(model: HeuristicModel, samples, thresholds, progress: Callable[[int], None] | None) -> dict:
    table = {t: {"connectivity": [], "iou": [], "recall": [], "region_voxels": []} for t in thresholds}
    for sample in samples:
        p = model.probability(sample.blocked, sample.start, sample.goal)
        for t in thresholds:
            mask = region_mask(p, sample.blocked, sample.start, sample.goal, t)
            for key, value in region_scores(mask, sample.mask, sample.path, sample.start, sample.goal).items():
                table[t][key].append(value)
        if progress is not None:
            progress(1)
    return {t: {k: float(np.mean(v)) for k, v in row.items()} | {"samples": len(row["iou"])} for t, row in table.items()}


def calibrate(data: str | os.PathLike, run: str | os.PathLike, *, validation: int = 500, test: int = 1000,
              target: float = DEFAULT_TARGET, progress: Callable[[str, int, int], None] | None = None) -> dict:
    """Choose the threshold of ``run/model.onnx`` on validation problems and measure the test split.

    Writes the threshold into ``run/model.onnx`` and the figures into
    ``run/calibration.json``; returns them.
    """
    run = Path(run)
    config = json.loads((run / "config.json").read_text(encoding="utf-8"))
    manifest = ds.read_manifest(data)
    used = config["train"]["max_train"] or manifest["train"]
    if used + validation > manifest["train"]:
        raise TrainError(f"{data}: the run trained on {used} of {manifest['train']} training samples, "
                         f"leaving fewer than {validation} for validation")
    model = HeuristicModel(run / "model.onnx")
    held_out = itertools.islice(ds.iter_samples(data, "train"), used, used + validation)
    chosen_scores = _scores(model, held_out, THRESHOLDS, stage_counter(progress, "validation", validation))
    passing = [t for t in THRESHOLDS if chosen_scores[t]["connectivity"] >= target]
    threshold = max(passing) if passing else min(THRESHOLDS)
    test_n = min(test, manifest["test"])
    measured = _scores(model, ds.iter_samples(data, "test", test_n), (threshold,), stage_counter(progress, "test", test_n))[threshold]
    _set_threshold(run / "model.onnx", threshold)
    report = {"threshold": threshold, "target": target, "validation": {str(t): s for t, s in chosen_scores.items()},
              "test": measured}
    atomic_write_text(run / "calibration.json", json.dumps(report, indent=1, sort_keys=True))
    return report


def _set_threshold(path: Path, threshold: float) -> None:
    model = onnx.load(path)
    props = {p.key: p.value for p in model.metadata_props}
    props["threshold"] = json.dumps(threshold)
    del model.metadata_props[:]
    onnx.helper.set_model_props(model, props)
    data = model.SerializeToString()
    atomic_write(path, lambda handle: handle.write(data))
