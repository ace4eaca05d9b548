"""Peak memory and time of mesh import: PierGuard's triangle rasteriser against trimesh's voxeliser.

A synthetic pier (a 6 x 8 grid of piles and a deck slab, 40 m x 30 m x 12 m) is
voxelised at several resolutions, each in a fresh process so that peak resident
memory (``ru_maxrss``) is the import's own. ``rasterise`` is what ``pierguard
import`` runs (surface voxels, hole filling, seabed, blocked shell); ``trimesh`` is
``mesh.voxelized(pitch).fill()``, the voxeliser the importer used before, for the
same mesh. Both are reported in bytes per voxel of the final grid.

    python benchmarks/import_memory.py
"""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
from pathlib import Path

CHILD = r"""
import json, resource, sys, time
import numpy as np, trimesh
method, path, resolution = sys.argv[1], sys.argv[2], float(sys.argv[3])
mesh = trimesh.load(path)
if method == "rasterise":
    from pierguard.world.importers import import_map
    import_map(path, 1.0, 0.5)  # compile the kernel before measuring
base = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
began = time.perf_counter()
if method == "rasterise":
    voxels = import_map(path, resolution, 0.5).occupancy.size
else:
    grid = mesh.voxelized(pitch=resolution).fill()
    voxels = int(np.prod(grid.shape))
seconds = time.perf_counter() - began
peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
print(json.dumps({"voxels": voxels, "seconds": seconds, "extra_bytes": peak - base}))
"""


def pier_mesh(path: Path) -> Path:
    import trimesh

    parts = [trimesh.creation.box(extents=(40.0, 30.0, 1.0)).apply_translation((20.0, 15.0, 11.5))]
    for i in range(6):
        for j in range(8):
            pile = trimesh.creation.cylinder(radius=0.4, height=11.0, sections=24)
            parts.append(pile.apply_translation((3.0 + 6.8 * i, 2.0 + 3.7 * j, 5.5)))
    trimesh.util.concatenate(parts).export(path)
    return path


def main() -> None:
    with tempfile.TemporaryDirectory() as folder:
        path = pier_mesh(Path(folder) / "pier.stl")
        print(f"{'resolution':>10} {'method':>10} {'voxels':>12} {'seconds':>8} {'MB':>8} {'bytes/voxel':>12}")
        for resolution in (0.5, 0.25, 0.125):
            for method in ("rasterise", "trimesh"):
                done = subprocess.run([sys.executable, "-c", CHILD, method, str(path), str(resolution)],
                                      capture_output=True, text=True, check=True)
                row = json.loads(done.stdout.strip().splitlines()[-1])
                print(f"{resolution:>10} {method:>10} {row['voxels']:>12,} {row['seconds']:>8.2f} "
                      f"{row['extra_bytes'] / 1e6:>8.1f} {row['extra_bytes'] / row['voxels']:>12.1f}")


if __name__ == "__main__":
    main()
