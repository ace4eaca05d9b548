"""How well each model's region serves tiles of large maps: connectivity, IoU, path recall and size on held-out tiles.

The tiles are the test split of a tile dataset (``pierguard dataset build --families jetty_tiles,bents_tiles,boxes_tiles
--size 64``: every fifth source map, never trained on), read entry to exit as the tiled heuristic reads them. Each
model's region is its probability at or above its own calibrated threshold, in free space, with the two end points.

    python benchmarks/tile_regions.py --data data/tiles5k --samples 500 [--model tiles=runs/tiles/model.onnx]
"""

from __future__ import annotations

import argparse
from collections import defaultdict

import numpy as np

from pierguard.heuristic import dataset as ds
from pierguard.heuristic.region import region_mask, region_scores
from pierguard.heuristic.runtime import HeuristicModel, shipped_model
from pierguard.world.arrays import resample_nearest


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", required=True)
    parser.add_argument("--samples", type=int, default=500)
    parser.add_argument("--model", action="append", default=[], help="NAME=FILE.onnx (repeatable)")
    args = parser.parse_args()
    models = {"whole-map (shipped)": shipped_model()}
    try:
        models["tiles (shipped)"] = shipped_model(kind="tiles")
    except Exception:  # noqa: BLE001  (an install without the tile model)
        pass
    for spec in args.model:
        name, path = spec.split("=", 1)
        models[name] = HeuristicModel(path)
    scores: dict[str, list[dict]] = defaultdict(list)
    families: dict[str, list[dict]] = defaultdict(list)
    for sample in ds.iter_samples(args.data, "test", args.samples):
        for name, model in models.items():
            p = resample_nearest(model.output(sample.blocked, sample.start, sample.goal), sample.blocked.shape)
            mask = region_mask(p, sample.blocked, sample.start, sample.goal, model.threshold)
            found = region_scores(mask, sample.mask, sample.path, sample.start, sample.goal)
            scores[name].append(found)
            families[(name, sample.family)].append(found)
    print(f"{len(next(iter(scores.values())))} held-out tiles of {args.data}\n")
    print("| model | threshold | connectivity | IoU | path recall | region voxels |\n|---|---|---|---|---|---|")
    for name, rows in scores.items():
        mean = {k: float(np.mean([r[k] for r in rows])) for k in rows[0]}
        print(f"| {name} | {models[name].threshold:g} | {100 * mean['connectivity']:.1f} % | {mean['iou']:.3f} | "
              f"{mean['recall']:.3f} | {mean['region_voxels']:.0f} |")
    print("\n| model | family | tiles | connectivity | IoU | path recall |\n|---|---|---|---|---|---|")
    for (name, family), rows in sorted(families.items()):
        mean = {k: float(np.mean([r[k] for r in rows])) for k in rows[0]}
        print(f"| {name} | {family} | {len(rows)} | {100 * mean['connectivity']:.1f} % | {mean['iou']:.3f} | "
              f"{mean['recall']:.3f} |")


if __name__ == "__main__":
    main()
