"""Write ``examples/pier_scan.xyz``: a synthetic sonar scan of the demo pier (seeded).

Run: ``python examples/make_scan.py``. Points lie on the faces of the demo pier's
blocked voxels that border water, with 3 cm of Gaussian range noise and 1 % of
stray returns anywhere in the volume, as a multibeam survey would give.
"""

from pathlib import Path

import numpy as np

from pierguard.viz.surface import exposed_faces
from pierguard.world import scenes


def main(count: int = 60000, seed: int = 5, path: Path | None = None) -> Path:
    grid = scenes.demo_pier()
    rng = np.random.default_rng(seed)
    faces = [(axis, side, voxels) for axis, side, voxels in exposed_faces(grid.occupancy) if len(voxels)]
    sizes = np.array([len(v) for _, _, v in faces])
    picks = rng.choice(len(faces), size=count, p=sizes / sizes.sum())
    points = []
    for f in range(len(faces)):
        axis, side, voxels = faces[f]
        chosen = voxels[rng.integers(0, len(voxels), size=int((picks == f).sum()))].astype(float)
        chosen += rng.random(chosen.shape)
        chosen[:, axis] = np.floor(chosen[:, axis]) + side
        points.append(chosen)
    points = grid.origin + grid.resolution * np.concatenate(points)
    points += rng.normal(0.0, 0.03, points.shape)
    lo, hi = grid.bounds
    stray = rng.uniform(lo, hi, size=(count // 100, 3))
    path = path or Path(__file__).with_name("pier_scan.xyz")
    np.savetxt(path, np.vstack([points, stray]), fmt="%.3f")
    print(f"wrote {path} ({len(points) + len(stray)} points)")
    return path


if __name__ == "__main__":
    main()
