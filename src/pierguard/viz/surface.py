"""Triangle surfaces of voxel sets, for drawing.

Only the faces between a voxel of the set and one outside it (or the map's edge) are
kept, and the corners they share are merged, so a 64^3 pier map draws as tens of
thousands of triangles rather than millions. Sets with more exposed faces than
``max_faces`` are drawn from a block-max pooled copy (coarser, never thinner).
"""

from __future__ import annotations

import numpy as np

from pierguard.world.arrays import pool_max

# For each axis and side: the four corner offsets of that face, counter-clockwise seen from outside.
_QUADS = {
    (0, 0): [(0, 0, 0), (0, 0, 1), (0, 1, 1), (0, 1, 0)],
    (0, 1): [(1, 0, 0), (1, 1, 0), (1, 1, 1), (1, 0, 1)],
    (1, 0): [(0, 0, 0), (1, 0, 0), (1, 0, 1), (0, 0, 1)],
    (1, 1): [(0, 1, 0), (0, 1, 1), (1, 1, 1), (1, 1, 0)],
    (2, 0): [(0, 0, 0), (0, 1, 0), (1, 1, 0), (1, 0, 0)],
    (2, 1): [(0, 0, 1), (1, 0, 1), (1, 1, 1), (0, 1, 1)],
}


def exposed_faces(mask: np.ndarray) -> list[tuple[int, int, np.ndarray]]:
    """(axis, side, voxels (n, 3)) of every face of ``mask`` that borders outside it."""
    padded = np.pad(mask, 1)
    inner = (slice(1, -1),) * 3
    found = []
    for axis in range(3):
        for side, shift in ((0, 1), (1, -1)):
            neighbour = np.roll(padded, shift, axis=axis)[inner]
            found.append((axis, side, np.argwhere(mask & ~neighbour)))
    return found


def surface(mask: np.ndarray, origin: np.ndarray, resolution: float, max_faces: int = 60_000
            ) -> tuple[np.ndarray, np.ndarray]:
    """Vertices (v, 3) in metres and triangles (t, 3) of the exposed surface of ``mask`` (nx, ny, nz)."""
    mask = np.asarray(mask, dtype=bool)
    scale = 1
    faces = exposed_faces(mask)
    while sum(len(v) for _, _, v in faces) > max_faces and min(mask.shape) > 1:
        scale *= 2
        mask = pool_max(mask, tuple(max(1, -(-n // 2)) for n in mask.shape))
        faces = exposed_faces(mask)
    corners = [voxels[:, None, :] + np.array(_QUADS[(axis, side)])[None] for axis, side, voxels in faces if len(voxels)]
    if not corners:
        return np.empty((0, 3)), np.empty((0, 3), np.int64)
    quads = np.concatenate(corners)
    unique, index = np.unique(quads.reshape(-1, 3), axis=0, return_inverse=True)
    index = index.reshape(-1, 4)
    triangles = np.concatenate([index[:, [0, 1, 2]], index[:, [0, 2, 3]]])
    return np.asarray(origin, dtype=np.float64) + unique * resolution * scale, triangles
