"""Greedy shortcutting of polylines against exact segment validity.

From each kept vertex the path jumps to the farthest later vertex in straight-line
sight (checked with :func:`pierguard.collision.traversal.segment_free`), the
"string pulling" used to turn grid paths into any-angle paths. The result is never
longer than the input and every one of its segments is free when the input's were.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from pierguard.collision.traversal import segment_free


@njit(cache=True)
def sight_indices(blocked, points, n):
    """Vertices of ``points[:n]`` (voxel coordinates) a greedy shortcut keeps, and the segment checks it made.

    Returns
    -------
    keep : ndarray of int64, shape (m,)
        Increasing indices, first 0 and last ``n - 1``.
    checks : int
    """
    keep = np.empty(max(n, 1), np.int64)
    keep[0] = 0
    kept = 1
    checks = 0
    i = 0
    while i < n - 1:
        j = n - 1
        while j > i + 1:
            checks += 1
            if segment_free(blocked, points[i], points[j]):
                break
            j -= 1
        keep[kept] = j
        kept += 1
        i = j
    return keep[:kept], checks


def shortcut(blocked: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Shortcut a polyline given in voxel coordinates.

    Parameters
    ----------
    blocked : ndarray of bool, shape (nx, ny, nz)
        Blocked voxels (inflated).
    points : ndarray of float, shape (k, 3)
        Polyline vertices in continuous voxel coordinates; consecutive vertices
        must see each other.

    Returns
    -------
    ndarray of float, shape (m, 3)
        A subsequence of ``points`` with the same end points, ``m <= k``.
    """
    points = np.ascontiguousarray(points, dtype=np.float64)
    if len(points) <= 2:
        return points.copy()
    return points[sight_indices(blocked, points, len(points))[0]]


def path_length(points: np.ndarray) -> float:
    """Sum of segment lengths of a polyline, shape (k, 3), in its own units."""
    points = np.asarray(points, dtype=np.float64)
    return float(np.linalg.norm(np.diff(points, axis=0), axis=1).sum()) if len(points) > 1 else 0.0
