"""Conservative voxelisation of triangles: every voxel whose closed cube a triangle touches.

The test for one triangle and one cube is the separating-axis theorem (Akenine-Moller,
"Fast 3D triangle-box overlap testing", JGT 2001): a triangle and a box are disjoint
exactly when one of 13 axes separates them: the three box axes, the triangle's normal
and the nine cross products of a box axis with a triangle edge. Comparisons are closed
and the cube is grown by :data:`SLACK` voxel edges, so a triangle lying on a face or
grazing an edge blocks both voxels; rounding can only block more.

Memory is the output grid alone: triangles are visited one at a time over the voxels
of their bounding box.
"""

from __future__ import annotations

import numpy as np
from numba import njit

SLACK = 1e-7
"""Half-size growth of each tested cube, in voxel edges."""


@njit(cache=True, inline="always")
def _separated(p0, p1, p2, radius):
    """Whether an axis with projections ``p0, p1, p2`` and box radius ``radius`` separates."""
    return min(p0, min(p1, p2)) > radius or max(p0, max(p1, p2)) < -radius


@njit(cache=True)
def triangle_touches_cube(v0, v1, v2, half):
    """Whether a triangle (vertices relative to the cube's centre, shape (3,) each) meets the cube.

    Parameters
    ----------
    v0, v1, v2 : ndarray of float64, shape (3,)
    half : float
        Half the cube's edge.
    """
    for a in range(3):
        if _separated(v0[a], v1[a], v2[a], half):
            return False
    e0 = v1 - v0
    e1 = v2 - v1
    e2 = v0 - v2
    normal = np.cross(e0, e1)
    d = normal[0] * v0[0] + normal[1] * v0[1] + normal[2] * v0[2]
    if abs(d) > half * (abs(normal[0]) + abs(normal[1]) + abs(normal[2])):
        return False
    for edge in (e0, e1, e2):
        for a in range(3):
            # axis = unit vector a cross edge
            axis = np.zeros(3)
            b, c = (a + 1) % 3, (a + 2) % 3
            axis[b] = -edge[c]
            axis[c] = edge[b]
            radius = half * (abs(axis[0]) + abs(axis[1]) + abs(axis[2]))
            p0 = axis[0] * v0[0] + axis[1] * v0[1] + axis[2] * v0[2]
            p1 = axis[0] * v1[0] + axis[1] * v1[1] + axis[2] * v1[2]
            p2 = axis[0] * v2[0] + axis[1] * v2[1] + axis[2] * v2[2]
            if _separated(p0, p1, p2, radius):
                return False
    return True


@njit(cache=True)
def rasterise_triangles(triangles, occupancy):
    """Block every voxel of ``occupancy`` whose closed cube a triangle touches.

    Parameters
    ----------
    triangles : ndarray of float64, shape (m, 3, 3)
        Vertices in continuous voxel coordinates (voxel ``i`` spans ``[i, i+1)``).
    occupancy : ndarray of bool, shape (nx, ny, nz)
        Written in place.

    Returns
    -------
    int
        Number of voxels newly blocked.
    """
    nx, ny, nz = occupancy.shape
    half = 0.5 + SLACK
    added = 0
    centre = np.empty(3)
    for t in range(triangles.shape[0]):
        tri = triangles[t]
        lo = np.empty(3, np.int64)
        hi = np.empty(3, np.int64)
        for a in range(3):
            low = min(tri[0, a], min(tri[1, a], tri[2, a]))
            high = max(tri[0, a], max(tri[1, a], tri[2, a]))
            lo[a] = int(np.floor(low - SLACK))  # a vertex on a face touches the voxel below it too
            hi[a] = int(np.floor(high + SLACK))
        lo[0], lo[1], lo[2] = max(lo[0], 0), max(lo[1], 0), max(lo[2], 0)
        hi[0], hi[1], hi[2] = min(hi[0], nx - 1), min(hi[1], ny - 1), min(hi[2], nz - 1)
        for i in range(lo[0], hi[0] + 1):
            centre[0] = i + 0.5
            for j in range(lo[1], hi[1] + 1):
                centre[1] = j + 0.5
                for k in range(lo[2], hi[2] + 1):
                    if occupancy[i, j, k]:
                        continue
                    centre[2] = k + 0.5
                    if triangle_touches_cube(tri[0] - centre, tri[1] - centre, tri[2] - centre, half):
                        occupancy[i, j, k] = True
                        added += 1
    return added
