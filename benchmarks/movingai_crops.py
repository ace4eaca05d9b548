"""Write the crops of a Moving AI voxel map that ``benchmarks/suites/movingai.toml`` plans on.

The suite's maps are cut from the Warframe map ``A1.3dmap`` of the Moving AI 3-D
benchmarks (Brewer & Sturtevant 2018), which is not redistributed here. Download it
from https://movingai.com/benchmarks/voxels/ and run

    python benchmarks/movingai_crops.py A1.3dmap --out benchmarks/suites/maps/movingai

The rule looks at the map's geometry only, never at how any planner does on it: of
the ``--size``^3 windows on a lattice of half that step, take the ``--count`` most
blocked ones that do not overlap, in that order. Each is written with PierGuard's own
``.3dmap`` writer as ``<map>-<i>-<j>-<k>.3dmap`` (its first voxel).
"""

from __future__ import annotations

import argparse
import hashlib
from pathlib import Path

import numpy as np

from pierguard.world import read_3dmap, write_3dmap

A1_SHA256 = "de55361776cb537ec2b29bccb2621e7c10dd264e89ab47536015c38329d9485c"
"""SHA-256 of the ``A1.3dmap`` the suite was made from."""


def windows(occupancy: np.ndarray, size: int, count: int) -> list[tuple[float, tuple[int, int, int]]]:
    """The ``count`` most blocked non-overlapping ``size``^3 windows on a ``size // 2`` lattice.

    Returns
    -------
    list of (blocked fraction, first voxel)
        Most blocked first; ties go to the smaller first voxel.
    """
    step = max(size // 2, 1)
    starts = [range(0, n - size + 1, step) for n in occupancy.shape]
    found = [(-int(np.count_nonzero(occupancy[i:i + size, j:j + size, k:k + size])), (i, j, k))
             for i in starts[0] for j in starts[1] for k in starts[2]]
    chosen: list[tuple[float, tuple[int, int, int]]] = []
    for blocked, lo in sorted(found):
        if all(any(abs(lo[x] - other[x]) >= size for x in range(3)) for _, other in chosen):
            chosen.append((-blocked / size**3, lo))
        if len(chosen) == count:
            break
    return chosen


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("map", type=Path, help="A Moving AI .3dmap file (the suite uses A1.3dmap)")
    parser.add_argument("--out", type=Path, required=True, help="folder for the crops")
    parser.add_argument("--size", type=int, default=64, help="window edge, voxels")
    parser.add_argument("--count", type=int, default=2, help="windows to write")
    args = parser.parse_args()
    digest = hashlib.sha256(args.map.read_bytes()).hexdigest()
    if args.map.name == "A1.3dmap" and digest != A1_SHA256:
        print(f"warning: {args.map} differs from the A1.3dmap the suite was made from (sha256 {digest[:12]}...)")
    grid = read_3dmap(args.map)
    args.out.mkdir(parents=True, exist_ok=True)
    for fraction, lo in windows(grid.occupancy, args.size, args.count):
        path = args.out / f"{args.map.stem}-{lo[0]}-{lo[1]}-{lo[2]}.3dmap"
        write_3dmap(grid.crop(lo, (args.size,) * 3, clearance=0.0), path)  # a point robot, as in the suite
        print(f"wrote {path}: {args.size}^3 from voxel {lo}, {100 * fraction:.2f} % blocked")


if __name__ == "__main__":
    main()
