"""Shortcutting of polylines against exact segment validity.

:func:`sight_indices`: from each kept vertex the path jumps to the farthest later
vertex in straight-line sight (checked with
:func:`pierguard.collision.traversal.segment_free`), the "string pulling" used to turn
grid paths into any-angle paths. :func:`point_shortcuts` joins two points anywhere on
the path (inside segments, not only at vertices) by a straight segment when it is
free, which pulls a path towards the shortest one of its homotopy class. Neither
result is ever longer than its input, and every one of its segments is free when
the input's were.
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


PLASTIC = 1.324717957244746
"""The plastic number: ``(1/p, 1/p^2)`` steps give the most even two-dimensional additive sequence (Roberts' R2)."""


@njit(cache=True, inline="always")
def _at(points, n, t):
    """Segment index and point at arc length ``t`` along ``points[:n]``."""
    walked = 0.0
    for i in range(n - 1):
        d0, d1, d2 = points[i + 1, 0] - points[i, 0], points[i + 1, 1] - points[i, 1], points[i + 1, 2] - points[i, 2]
        seg = np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
        if walked + seg >= t or i == n - 2:
            f = 0.0 if seg == 0.0 else min(1.0, max(0.0, (t - walked) / seg))
            return i, points[i, 0] + f * d0, points[i, 1] + f * d1, points[i, 2] + f * d2
        walked += seg
    return 0, points[0, 0], points[0, 1], points[0, 2]


@njit(cache=True)
def polyline_length(points, n):
    """Length of the polyline ``points[:n]`` (n, 3), in its own units (compiled; :func:`path_length` for any array)."""
    total = 0.0
    for i in range(n - 1):
        d0, d1, d2 = points[i + 1, 0] - points[i, 0], points[i + 1, 1] - points[i, 1], points[i + 1, 2] - points[i, 2]
        total += np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
    return total


@njit(cache=True)
def point_shortcuts(blocked, points, n, trials, offset):
    """Shorten ``points[:n]`` (voxel coordinates) in place by ``trials`` two-point shortcuts; return its new vertex
    count and the segment checks made.

    Random shortcutting between points anywhere on the path (Geraerts & Overmars,
    IJRR 2007): a trial takes two arc lengths, and when the straight segment between
    the points there is free it replaces the path between them. The pairs are the
    terms ``offset + 1 ..`` of the additive R2 sequence (quasi-random, so a run is
    fixed by its inputs). A trial may add up to two vertices; ``points`` needs room for
    them (rows past ``n``), and a trial that would overflow is skipped. The vertices made
    redundant are dropped at the end (:func:`sight_indices`).
    """
    g1, g2 = 1.0 / PLASTIC, 1.0 / (PLASTIC * PLASTIC)
    a, b = np.empty(3), np.empty(3)
    checks = 0
    for trial in range(trials):
        if n < 3 or n + 2 > points.shape[0]:
            break
        j = offset + trial + 1
        total = polyline_length(points, n)
        u, v = (0.5 + j * g1) % 1.0 * total, (0.5 + j * g2) % 1.0 * total
        if u > v:
            u, v = v, u
        i, a[0], a[1], a[2] = _at(points, n, u)
        k, b[0], b[1], b[2] = _at(points, n, v)
        if k <= i:
            continue
        checks += 1
        if not segment_free(blocked, a, b):
            continue
        # points[i+1 .. k] become a, b: the tail from k + 1 moves to i + 3.
        shift = i + 3 - (k + 1)
        if shift > 0:
            for r in range(n - 1, k, -1):
                points[r + shift] = points[r]
        elif shift < 0:
            for r in range(k + 1, n):
                points[r + shift] = points[r]
        points[i + 1] = a
        points[i + 2] = b
        n += shift
    keep, more = sight_indices(blocked, points, n)
    for r in range(len(keep)):
        points[r] = points[keep[r]]
    return len(keep), checks + more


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
