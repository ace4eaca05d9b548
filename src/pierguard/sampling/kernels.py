"""Compiled sampling kernels, all in continuous voxel coordinates.

Each ``fill_*`` kernel writes ``out[:n]`` (shape (m, 3)) from one distribution and
advances the generator ``state`` (shape (4,) uint64) in place; the samplers of
:mod:`pierguard.sampling.samplers` call them, one kernel per sampler, and the
combinators (mixture, informed intersection) are built from :func:`choose` and
:func:`keep_informed`.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from pierguard.sampling.rng import uniform, unit_ball

TRIES = 64
"""Rejection rounds before a kernel falls back to a direct draw."""


@njit(cache=True, nogil=True)
def _in_box(p, lo, hi):
    return lo[0] <= p[0] < hi[0] and lo[1] <= p[1] < hi[1] and lo[2] <= p[2] < hi[2]


@njit(cache=True, nogil=True, inline="always")
def _dist(p, q):
    """Euclidean distance of two points, shape (3,) (no temporaries)."""
    d0, d1, d2 = p[0] - q[0], p[1] - q[1], p[2] - q[2]
    return np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)


@njit(cache=True, nogil=True, inline="always")
def _uniform(out, s, state, lo, hi):
    """Write a uniform point of the box into ``out[s]``."""
    for a in range(3):
        out[s, a] = lo[a] + (hi[a] - lo[a]) * uniform(state)


@njit(cache=True, nogil=True)
def _basis(x, y, z):
    """Rotation (3, 3) whose first column is the unit vector along ``(x, y, z)``, the others ``a x h`` and
    ``a x (a x h)`` normalised, ``h`` the x axis (the y axis when ``a`` is near it).

    Written out in scalars, in ``np.cross``'s order of operations: numba compiles
    array arithmetic on 3-vectors with shape checks and their error messages, which
    lengthen a first run's compilation.
    """
    n = np.sqrt(x ** 2 + y ** 2 + z ** 2)
    a0, a1, a2 = x / n, y / n, z / n
    h0, h1, h2 = (1.0, 0.0, 0.0) if abs(a0) < 0.9 else (0.0, 1.0, 0.0)
    b0, b1, b2 = a1 * h2 - a2 * h1, a2 * h0 - a0 * h2, a0 * h1 - a1 * h0
    m = np.sqrt(b0 ** 2 + b1 ** 2 + b2 ** 2)
    b0, b1, b2 = b0 / m, b1 / m, b2 / m
    rot = np.empty((3, 3))
    rot[0, 0], rot[1, 0], rot[2, 0] = a0, a1, a2
    rot[0, 1], rot[1, 1], rot[2, 1] = b0, b1, b2
    rot[0, 2], rot[1, 2], rot[2, 2] = a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0
    return rot


@njit(cache=True, nogil=True)
def spheroid_volume(f1, f2, c):
    """Volume of the prolate spheroid ``{x: |x - f1| + |x - f2| <= c}``."""
    d = _dist(f2, f1)
    if c <= d:
        return 0.0
    return 4.0 / 3.0 * np.pi * (c / 2.0) * (c * c - d * d) / 4.0


@njit(cache=True, nogil=True)
def _frame(f1, f2, c, lo, hi):
    """How :func:`_draw` samples the prolate hyperspheroid with foci ``f1``, ``f2`` and diameter ``c`` in the box.

    Returns ``(direct, rot (3, 3), radii (3,), centre (3,))``: whichever of the
    spheroid and the box is smaller is sampled and the other is used to reject; the
    spheroid (``direct``) as ``x = C L x_ball + centre`` (Gammell, Barfoot &
    Srinivasa 2018, Informed sampling for asymptotically optimal path planning,
    Alg. 1-2).
    """
    d = _dist(f2, f1)
    box_volume = (hi[0] - lo[0]) * (hi[1] - lo[1]) * (hi[2] - lo[2])
    rot, radii, centre = np.empty((3, 3)), np.empty(3), np.empty(3)
    if c <= d or spheroid_volume(f1, f2, c) >= box_volume or d == 0.0:
        return False, rot, radii, centre
    rot = _basis(f2[0] - f1[0], f2[1] - f1[1], f2[2] - f1[2])
    radii[0], radii[1], radii[2] = c / 2.0, np.sqrt(c * c - d * d) / 2.0, np.sqrt(c * c - d * d) / 2.0
    for a in range(3):
        centre[a] = (f1[a] + f2[a]) / 2.0
    return True, rot, radii, centre


@njit(cache=True, nogil=True)
def _draw(out, s, state, direct, rot, radii, centre, f1, f2, c, lo, hi):
    """Write one sample of the spheroid of :func:`_frame`'s result into ``out[s]`` (uniform in the box if
    rejection fails)."""
    p = out[s]
    if not direct:
        for _ in range(TRIES):
            _uniform(out, s, state, lo, hi)
            if _dist(p, f1) + _dist(p, f2) <= c:
                return
        _uniform(out, s, state, lo, hi)
        return
    for _ in range(TRIES):
        x, y, z = unit_ball(state)
        x, y, z = radii[0] * x, radii[1] * y, radii[2] * z
        for a in range(3):
            p[a] = rot[a, 0] * x + rot[a, 1] * y + rot[a, 2] * z + centre[a]
        if _in_box(p, lo, hi):
            return
    _uniform(out, s, state, lo, hi)


@njit(cache=True, nogil=True)
def _tube(out, s, state, path, lengths, total, radius, lo, hi):
    """Write a point uniform over the union of cylinders of ``radius`` around the path's segments into ``out[s]``.

    The segment is drawn in proportion to its length (``lengths``, summing to
    ``total``), the point uniformly along it and the offset uniformly in the
    perpendicular disc.
    """
    n = lengths.shape[0]
    p = out[s]
    for _ in range(TRIES):
        u = uniform(state) * total
        k = 0
        while k < n - 1 and u > lengths[k]:
            u -= lengths[k]
            k += 1
        if lengths[k] == 0.0:
            continue
        rot = _basis(path[k + 1, 0] - path[k, 0], path[k + 1, 1] - path[k, 1], path[k + 1, 2] - path[k, 2])
        r = radius * np.sqrt(uniform(state))
        phi = 2.0 * np.pi * uniform(state)
        t = uniform(state)
        cos, sin = r * np.cos(phi), r * np.sin(phi)
        for a in range(3):
            p[a] = path[k, a] + (path[k + 1, a] - path[k, a]) * t + (cos * rot[a, 1] + sin * rot[a, 2])
        if _in_box(p, lo, hi):
            return
    _uniform(out, s, state, lo, hi)


@njit(cache=True, nogil=True)
def fill_uniform(out, state, lo, hi):
    """Rows of ``out`` (m, 3) uniform over the box ``[lo, hi)``."""
    for s in range(out.shape[0]):
        _uniform(out, s, state, lo, hi)


@njit(cache=True, nogil=True)
def fill_spheroid(out, state, f1, f2, c, lo, hi):
    """The prolate spheroid with foci ``f1``, ``f2`` and diameter ``c`` in the box (uniform when ``c`` is inf)."""
    if not np.isfinite(c):
        fill_uniform(out, state, lo, hi)
        return
    direct, rot, radii, centre = _frame(f1, f2, c, lo, hi)
    for s in range(out.shape[0]):
        _draw(out, s, state, direct, rot, radii, centre, f1, f2, c, lo, hi)


@njit(cache=True, nogil=True)
def fill_tube(out, state, path, n_path, radius, lo, hi):
    """The union of cylinders of ``radius`` around the first ``n_path`` vertices of ``path``."""
    lengths = np.empty(n_path - 1)
    total = 0.0
    for k in range(n_path - 1):
        lengths[k] = _dist(path[k + 1], path[k])
        total += lengths[k]
    for s in range(out.shape[0]):
        _tube(out, s, state, path, lengths, total, radius, lo, hi)


@njit(cache=True, nogil=True)
def fill_beacons(out, state, start, goal, c, path, n_path, lo, hi):
    """GuILD local subsets (Scalise et al. 2023): two spheroids through a beacon.

    The beacon is a uniformly drawn interior vertex of the solution ``path[:n_path]``
    (of length ``c``); the subsets are the spheroids start-beacon and beacon-goal
    whose diameters are the solution's lengths to and from the beacon, chosen in
    proportion to their volumes. Lengths and volumes are computed once per call and
    each spheroid's frame when its beacon is first drawn.
    """
    whole = _frame(start, goal, c, lo, hi)
    if n_path < 3:
        for s in range(out.shape[0]):
            _draw(out, s, state, whole[0], whole[1], whole[2], whole[3], start, goal, c, lo, hi)
        return
    lengths = np.empty(n_path - 1)
    for s in range(n_path - 1):
        lengths[s] = _dist(path[s + 1], path[s])
    to_beacon, from_beacon = np.zeros(n_path), np.zeros(n_path)
    v1, v2 = np.zeros(n_path), np.zeros(n_path)
    for b in range(1, n_path - 1):
        for s in range(b):
            to_beacon[b] += lengths[s]
        for s in range(b, n_path - 1):
            from_beacon[b] += lengths[s]
        v1[b] = spheroid_volume(start, path[b], to_beacon[b])
        v2[b] = spheroid_volume(path[b], goal, from_beacon[b])
    framed = np.zeros((n_path, 2), np.bool_)
    direct = np.zeros((n_path, 2), np.bool_)
    rot, radii, centre = np.empty((n_path, 2, 3, 3)), np.empty((n_path, 2, 3)), np.empty((n_path, 2, 3))
    for s in range(out.shape[0]):
        b = 1 + int(uniform(state) * (n_path - 2))
        if v1[b] + v2[b] <= 0.0:
            _draw(out, s, state, whole[0], whole[1], whole[2], whole[3], start, goal, c, lo, hi)
            continue
        side = 0 if uniform(state) * (v1[b] + v2[b]) < v1[b] else 1
        f1, f2 = (start, path[b]) if side == 0 else (path[b], goal)
        length = to_beacon[b] if side == 0 else from_beacon[b]
        if not framed[b, side]:
            direct[b, side], frot, fradii, fcentre = _frame(f1, f2, length, lo, hi)
            for a in range(3):
                radii[b, side, a], centre[b, side, a] = fradii[a], fcentre[a]
                for e in range(3):
                    rot[b, side, a, e] = frot[a, e]
            framed[b, side] = True
        _draw(out, s, state, direct[b, side], rot[b, side], radii[b, side], centre[b, side], f1, f2, length, lo, hi)


@njit(cache=True, nogil=True)
def weighted_cells(volume, blocked):
    """The free voxels of positive weight in ``volume`` (nx, ny, nz), in C order.

    Returns
    -------
    cells : ndarray of int64, shape (m, 3)
    weights : ndarray of float64, shape (m,)
    bad : bool
        Whether some weight is negative or not finite (then ``m`` is 0).
    """
    nx, ny, nz = volume.shape
    per_row = np.zeros((nx, ny), np.int64)
    bad = False
    for a in range(nx):
        for b in range(ny):
            m = 0
            for c in range(nz):
                w = volume[a, b, c]
                bad |= not (w >= 0.0 and w < np.inf)
                m += (w > 0.0) & (not blocked[a, b, c])
            per_row[a, b] = m
    if bad:
        return np.empty((0, 3), np.int64), np.empty(0, np.float64), True
    cells = np.empty((per_row.sum(), 3), np.int64)
    weights = np.empty(cells.shape[0], np.float64)
    j = 0
    for a in range(nx):
        for b in range(ny):
            if per_row[a, b] == 0:
                continue
            for c in range(nz):
                w = volume[a, b, c]
                if w > 0.0 and not blocked[a, b, c]:
                    cells[j, 0], cells[j, 1], cells[j, 2] = a, b, c
                    weights[j] = w
                    j += 1
    return cells, weights, False


@njit(cache=True, nogil=True)
def fill_region(out, state, cdf, cells):
    """A voxel of ``cells`` (m, 3) drawn in proportion to its probability (``cdf``, cumulative), then uniform inside."""
    total = cdf[cdf.shape[0] - 1]
    for s in range(out.shape[0]):
        v = min(np.searchsorted(cdf, uniform(state) * total, side="right"), cdf.shape[0] - 1)
        out[s, 0] = cells[v, 0] + uniform(state)
        out[s, 1] = cells[v, 1] + uniform(state)
        out[s, 2] = cells[v, 2] + uniform(state)


@njit(cache=True, nogil=True)
def choose(state, share, pick):
    """Set each entry of ``pick`` True with probability ``share``; return how many are True."""
    k = 0
    for s in range(pick.shape[0]):
        pick[s] = uniform(state) < share
        k += pick[s]
    return k


@njit(cache=True, nogil=True)
def scatter(out, pick, first, second):
    """``out[s]`` from ``first`` where ``pick[s]`` else from ``second``, each read in order."""
    a = b = 0
    for s in range(out.shape[0]):
        if pick[s]:
            for c in range(out.shape[1]):
                out[s, c] = first[a, c]
            a += 1
        else:
            for c in range(out.shape[1]):
                out[s, c] = second[b, c]
            b += 1


@njit(cache=True, nogil=True)
def keep_informed(points, f1, f2, c, out, m):
    """Append to ``out`` (from row ``m``) the rows of ``points`` inside the spheroid; return the new row count."""
    for s in range(points.shape[0]):
        if m >= out.shape[0]:
            break
        p = points[s]
        if _dist(p, f1) + _dist(p, f2) <= c:
            for a in range(out.shape[1]):
                out[m, a] = p[a]
            m += 1
    return m


@njit(cache=True, nogil=True)
def cells_near_spheroid(cells, f1, f2, c):
    """Mask (m,) of the unit voxels ``cells`` (m, 3) that can meet the spheroid of diameter ``c``.

    A point of a voxel lies within half its diagonal of the centre, so a voxel
    whose centre has a focal-distance sum above ``c + sqrt(3)`` cannot meet it.
    """
    keep = np.empty(cells.shape[0], np.bool_)
    bound = c + np.sqrt(3.0)
    for v in range(cells.shape[0]):
        x, y, z = cells[v, 0] + 0.5, cells[v, 1] + 0.5, cells[v, 2] + 0.5
        d1 = np.sqrt((x - f1[0]) ** 2 + (y - f1[1]) ** 2 + (z - f1[2]) ** 2)
        d2 = np.sqrt((x - f2[0]) ** 2 + (y - f2[1]) ** 2 + (z - f2[2]) ** 2)
        keep[v] = d1 + d2 <= bound
    return keep


@njit(cache=True, nogil=True)
def cull_near_spheroid(cells, weights, f1, f2, c):
    """The rows of ``cells`` (m, 3) and ``weights`` (m,) that can meet the spheroid of diameter ``c``
    (:func:`cells_near_spheroid`), and the running sum of the kept weights.

    The same arrays as ``cells[keep]``, ``weights[keep]`` and ``np.cumsum(weights[keep])``,
    in one pass without numpy's boolean row indexing (the slow part on large regions).
    """
    keep = cells_near_spheroid(cells, f1, f2, c)
    m = 0
    for v in range(keep.shape[0]):
        m += keep[v]
    kept = np.empty((m, 3), cells.dtype)
    kept_weights = np.empty(m, weights.dtype)
    cdf = np.empty(m, weights.dtype)
    j = 0
    for v in range(keep.shape[0]):
        if keep[v]:
            kept[j, 0], kept[j, 1], kept[j, 2] = cells[v, 0], cells[v, 1], cells[v, 2]
            kept_weights[j] = weights[v]
            cdf[j] = weights[v] if j == 0 else cdf[j - 1] + weights[v]
            j += 1
    return kept, kept_weights, cdf
