"""How well a heuristic model's region serves map families it did and did not train on.

Run: ``python benchmarks/heuristic_generalisation.py [--model other.onnx ...] [--maps 10]
[--label-path any_angle]``.

Per family, problems on fresh maps (dataset seed 1000, which no shipped dataset uses;
two problems per map, one hard) are labelled as a dataset labels them (the
``--label-path`` voxel path, grid A* by default, dilated by 4 voxels in the inflated
free space, 0.5 m clearance), and every model's region at its own calibrated threshold
is scored: connectivity (start and goal joined), IoU with the label, recall of the
label path and region size (the paper's metrics,
:func:`pierguard.heuristic.region.region_scores`). The families are the dataset's
(:data:`pierguard.heuristic.dataset.FAMILY_BUILDERS`), the demo pier imported from
its synthetic scan (``benchmarks/suites/maps/demo_scan.npz``, its own shape) and, when
they have been written (``benchmarks/movingai_crops.py``), the Moving AI suite's crops
(``--maps`` hard problems on each, a point robot as in that suite).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from pierguard.heuristic import dataset as ds
from pierguard.heuristic.labels import LABEL_PATHS, path_mask
from pierguard.heuristic.region import region_mask, region_scores
from pierguard.heuristic.runtime import HeuristicModel, shipped_card, shipped_model
from pierguard.problems.generate import sample_problems
from pierguard.world.io import load_map

SCAN = Path(__file__).parent / "suites" / "maps" / "demo_scan.npz"
CROPS = sorted((Path(__file__).parent / "suites" / "maps" / "movingai").glob("*.3dmap"))


def labelled(family: str, maps: int, label_path: str = "astar") -> list:
    """(blocked, start, goal, path voxels, label) of two problems on each of ``maps`` fresh maps of ``family``."""
    found = []
    if family == "demo_scan":
        problems = sample_problems(load_map(SCAN), 2 * maps, rng=1000, clearance=0.5, hard=True)
    elif family == "movingai":
        problems = [p for crop in CROPS for p in sample_problems(load_map(crop), maps, rng=1000, clearance=0.0, hard=True)]
    else:
        spec = ds.DatasetSpec(samples=2 * maps, size=64, seed=1000, problems_per_map=2, families=(family,))
        problems = [p for k in range(maps) for p in ds.labelled_map(spec, k, 2)[1]]
    for problem in problems:
        blocked = problem.checker.blocked
        voxels = LABEL_PATHS[label_path](problem)
        found.append((blocked, voxels[0], voxels[-1], voxels, path_mask(blocked.shape, voxels, ds.DEFAULT_DILATION, blocked)))
    return found


def scores(model: HeuristicModel, samples: list) -> dict:
    rows = []
    for blocked, start, goal, voxels, label in samples:
        p = model.probability(blocked, start, goal)
        rows.append(region_scores(region_mask(p, blocked, start, goal, model.threshold), label, voxels, start, goal))
    return {k: float(np.mean([r[k] for r in rows])) for k in rows[0]}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--model", action="append", default=[], help="another ONNX model to score beside the shipped one")
    parser.add_argument("--maps", type=int, default=10, help="maps per family (two problems each)")
    parser.add_argument("--label-path", choices=list(LABEL_PATHS), default="astar", help="the path a label dilates")
    args = parser.parse_args()
    models = {"shipped": shipped_model(threads=2), **{Path(m).stem: HeuristicModel(m) for m in args.model}}
    trained = {"shipped": tuple(shipped_card().get("data", {}).get("spec", {}).get("families", ds.FAMILIES))}
    for name, model in models.items():
        families = model.metadata.get("families")
        trained.setdefault(name, tuple(families.split(",")) if families else ("?",))
    print("families each model trained on:", {k: ",".join(v) for k, v in trained.items()})
    print(f"{args.maps} maps x 2 problems per family, {args.label_path} labels; region at each model's threshold\n")
    print(f"{'family':13s} {'model':22s} {'seen':>5s} {'connect':>8s} {'IoU':>6s} {'recall':>7s} {'voxels':>8s}")
    for family in (*ds.FAMILY_BUILDERS, "demo_scan", *(["movingai"] if CROPS else [])):
        samples = labelled(family, args.maps, args.label_path)
        for name, model in models.items():
            s = scores(model, samples)
            seen = "yes" if family in trained[name] else "no"
            print(f"{family:13s} {name:22s} {seen:>5s} {s['connectivity']:8.3f} {s['iou']:6.3f} {s['recall']:7.3f} "
                  f"{s['region_voxels']:8.0f}", flush=True)


if __name__ == "__main__":
    main()
