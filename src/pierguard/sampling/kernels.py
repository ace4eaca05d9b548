"""Compiled sampling kernels, all in continuous voxel coordinates.

One entry point, :func:`draw`, serves every sampler so the compiled tree loops can
call it with plain arrays. ``mu > 0`` makes it a mixture: with probability ``mu`` a
uniform sample, otherwise one from ``kind`` (Alg. 2 of the PierGuard paper).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from pierguard.sampling.rng import uniform, unit_ball

UNIFORM, INFORMED, CYLINDER, GUILD, REGION, INFORMED_REGION = 0, 1, 2, 3, 4, 5
_TRIES = 64


@njit(cache=True)
def _in_box(p, lo, hi):
    return lo[0] <= p[0] < hi[0] and lo[1] <= p[1] < hi[1] and lo[2] <= p[2] < hi[2]


@njit(cache=True)
def _uniform(state, lo, hi):
    p = np.empty(3)
    for a in range(3):
        p[a] = lo[a] + (hi[a] - lo[a]) * uniform(state)
    return p


@njit(cache=True)
def _basis(axis):
    """Rotation (3, 3) whose first column is the unit vector ``axis``."""
    a = axis / np.linalg.norm(axis)
    helper = np.array([1.0, 0.0, 0.0]) if abs(a[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    b = np.cross(a, helper)
    b /= np.linalg.norm(b)
    c = np.cross(a, b)
    rot = np.empty((3, 3))
    rot[:, 0], rot[:, 1], rot[:, 2] = a, b, c
    return rot


@njit(cache=True)
def spheroid_volume(f1, f2, c):
    """Volume of the prolate spheroid ``{x: |x - f1| + |x - f2| <= c}``."""
    d = np.linalg.norm(f2 - f1)
    if c <= d:
        return 0.0
    return 4.0 / 3.0 * np.pi * (c / 2.0) * (c * c - d * d) / 4.0


@njit(cache=True)
def _spheroid(state, f1, f2, c, lo, hi):
    """Direct sample of the prolate hyperspheroid with foci ``f1``, ``f2`` and diameter ``c``.

    Gammell, Barfoot & Srinivasa (2018), Informed sampling for asymptotically optimal
    path planning, Alg. 1-2: x = C L x_ball + centre. Whichever of the spheroid and the
    box is smaller is sampled and the other is used to reject.
    """
    d = np.linalg.norm(f2 - f1)
    box_volume = (hi[0] - lo[0]) * (hi[1] - lo[1]) * (hi[2] - lo[2])
    if c <= d or spheroid_volume(f1, f2, c) >= box_volume or d == 0.0:
        for _ in range(_TRIES):
            p = _uniform(state, lo, hi)
            if np.linalg.norm(p - f1) + np.linalg.norm(p - f2) <= c:
                return p
        return _uniform(state, lo, hi)
    rot = _basis(f2 - f1)
    radii = np.array([c / 2.0, np.sqrt(c * c - d * d) / 2.0, np.sqrt(c * c - d * d) / 2.0])
    centre = (f1 + f2) / 2.0
    for _ in range(_TRIES):
        p = rot @ (radii * unit_ball(state)) + centre
        if _in_box(p, lo, hi):
            return p
    return _uniform(state, lo, hi)


@njit(cache=True)
def _tube(state, path, n_path, radius, lo, hi):
    """Uniform over the union of cylinders of ``radius`` around the path's segments.

    The segment is drawn in proportion to its length, the point uniformly along it and
    the offset uniformly in the perpendicular disc.
    """
    lengths = np.empty(n_path - 1)
    total = 0.0
    for s in range(n_path - 1):
        lengths[s] = np.linalg.norm(path[s + 1] - path[s])
        total += lengths[s]
    for _ in range(_TRIES):
        u = uniform(state) * total
        s = 0
        while s < n_path - 2 and u > lengths[s]:
            u -= lengths[s]
            s += 1
        if lengths[s] == 0.0:
            continue
        rot = _basis(path[s + 1] - path[s])
        r = radius * np.sqrt(uniform(state))
        phi = 2.0 * np.pi * uniform(state)
        p = path[s] + (path[s + 1] - path[s]) * uniform(state) + r * (np.cos(phi) * rot[:, 1] + np.sin(phi) * rot[:, 2])
        if _in_box(p, lo, hi):
            return p
    return _uniform(state, lo, hi)


@njit(cache=True)
def _beacons(state, start, goal, c_best, path, n_path, lo, hi):
    """GuILD local subsets (Scalise et al. 2023): two spheroids through a beacon.

    The beacon is a uniformly drawn interior vertex of the current solution; the
    subsets are the spheroids start-beacon and beacon-goal whose diameters are the
    solution's lengths to and from the beacon, chosen in proportion to their volumes.
    """
    if n_path < 3:
        return _spheroid(state, start, goal, c_best, lo, hi)
    b = 1 + int(uniform(state) * (n_path - 2))
    to_beacon = 0.0
    for s in range(b):
        to_beacon += np.linalg.norm(path[s + 1] - path[s])
    from_beacon = 0.0
    for s in range(b, n_path - 1):
        from_beacon += np.linalg.norm(path[s + 1] - path[s])
    v1 = spheroid_volume(start, path[b], to_beacon)
    v2 = spheroid_volume(path[b], goal, from_beacon)
    if v1 + v2 <= 0.0:
        return _spheroid(state, start, goal, c_best, lo, hi)
    if uniform(state) * (v1 + v2) < v1:
        return _spheroid(state, start, path[b], to_beacon, lo, hi)
    return _spheroid(state, path[b], goal, from_beacon, lo, hi)


@njit(cache=True)
def _region(state, cdf, cells):
    """A voxel of ``cells`` drawn in proportion to its probability, then a uniform point inside it."""
    u = uniform(state) * cdf[cdf.shape[0] - 1]
    n = min(np.searchsorted(cdf, u, side="right"), cdf.shape[0] - 1)
    return np.array([cells[n, 0] + uniform(state), cells[n, 1] + uniform(state), cells[n, 2] + uniform(state)])


@njit(cache=True)
def _informed_region(state, cdf, cells, start, goal, c_best, lo, hi):
    """A region sample inside the informed set; a direct informed sample when the two barely meet.

    Region voxels are drawn as in :func:`_region` and kept when the point lies in the
    prolate spheroid of diameter ``c_best``: every state that can improve the solution
    is in that spheroid (Gammell et al. 2018), so samples outside it are wasted.
    """
    for _ in range(_TRIES):
        p = _region(state, cdf, cells)
        if np.linalg.norm(p - start) + np.linalg.norm(p - goal) <= c_best:
            return p
    return _spheroid(state, start, goal, c_best, lo, hi)


@njit(cache=True)
def draw(kind, mu, state, lo, hi, start, goal, c_best, path, n_path, cdf, cells, tube_scale):
    """One sample (shape (3,), voxel coordinates) from sampler ``kind``.

    Parameters
    ----------
    kind : int
        UNIFORM, INFORMED, CYLINDER, GUILD, REGION or INFORMED_REGION.
    mu : float
        Probability of a uniform sample instead (0 for none); for INFORMED_REGION the
        uniform share is drawn from the informed set once a solution exists.
    state : ndarray of uint64, shape (4,)
        Generator state, advanced in place.
    lo, hi : ndarray, shape (3,)
        Sampling box.
    start, goal : ndarray, shape (3,)
        Problem end points (the informed foci).
    c_best : float
        Length of the best solution so far, voxel units (``inf`` when none).
    path : ndarray, shape (m, 3)
        Best solution's vertices; the first ``n_path`` rows are used.
    cdf : ndarray, shape (n,)
        Cumulative probabilities of the region's voxels (REGION and INFORMED_REGION).
    cells : ndarray of int64, shape (n, 3)
        Those voxels' indices.
    tube_scale : float
        CYLINDER radius as a fraction of the informed set's minor diameter.
    """
    if kind == INFORMED_REGION and np.isfinite(c_best):
        if mu > 0.0 and uniform(state) < mu:
            return _spheroid(state, start, goal, c_best, lo, hi)
        return _informed_region(state, cdf, cells, start, goal, c_best, lo, hi)
    if mu > 0.0 and uniform(state) < mu:
        return _uniform(state, lo, hi)
    if kind == REGION or kind == INFORMED_REGION:
        return _region(state, cdf, cells)
    if kind == UNIFORM or not np.isfinite(c_best):
        return _uniform(state, lo, hi)
    if kind == INFORMED:
        return _spheroid(state, start, goal, c_best, lo, hi)
    if kind == CYLINDER:
        d = np.linalg.norm(goal - start)
        radius = max(1.0, tube_scale * np.sqrt(max(c_best * c_best - d * d, 0.0)))
        return _tube(state, path, n_path, radius, lo, hi)
    return _beacons(state, start, goal, c_best, path, n_path, lo, hi)
