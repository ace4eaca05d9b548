"""Compiled sampling kernels, all in continuous voxel coordinates.

Each ``fill_*`` kernel writes ``out[:n]`` (shape (m, 3)) from one distribution and
advances the generator ``state`` (shape (4,) uint64) in place; the samplers of
:mod:`pierguard.sampling.samplers` call them, one kernel per sampler, and the
combinators (mixture, informed intersection) are built from :func:`choose` and
:func:`keep_informed`.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from pierguard.sampling.rng import uniform, unit_ball

TRIES = 64
"""Rejection rounds before a kernel falls back to a direct draw."""


@njit(cache=True, nogil=True, inline="always")
def _box(lo, hi):
    """The box ``[lo, hi)`` as six scalars ``(lo0, lo1, lo2, hi0, hi1, hi2)``."""
    return lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]


@njit(cache=True, nogil=True, inline="always")
def _foci(f1, f2):
    """Two points, shape (3,), as six scalars."""
    return f1[0], f1[1], f1[2], f2[0], f2[1], f2[2]


@njit(cache=True, nogil=True, inline="always")
def _dist(p, q):
    """Euclidean distance of two points, shape (3,) (no temporaries)."""
    d0, d1, d2 = p[0] - q[0], p[1] - q[1], p[2] - q[2]
    return np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)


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


class Frame(NamedTuple):
    """A spheroid's frame (:func:`_frame`): ``x = C L x_ball + centre``, as scalars numba keeps in registers."""

    c00: float  # C, row by row
    c01: float
    c02: float
    c10: float
    c11: float
    c12: float
    c20: float
    c21: float
    c22: float
    l0: float  # the diagonal of L: the semi-axes, major first
    l1: float
    l2: float
    x0: float  # the centre
    y0: float
    z0: float


FRAME = len(Frame._fields)
"""Scalars of a :class:`Frame`."""


@njit(cache=True, nogil=True, inline="always")
def _frame_row(f):
    """The :class:`Frame` stored in ``f``, shape (:data:`FRAME`,)."""
    return Frame(f[0], f[1], f[2], f[3], f[4], f[5], f[6], f[7], f[8], f[9], f[10], f[11], f[12], f[13], f[14])


@njit(cache=True, nogil=True)
def _frame(f1, f2, c, lo, hi):
    """How :func:`_draw` samples the prolate hyperspheroid with foci ``f1``, ``f2`` and diameter ``c`` in the box.

    Returns ``(direct, frame)``: whichever of the spheroid and the box is smaller is
    sampled and the other is used to reject; the spheroid (``direct``) as
    ``x = C L x_ball + centre`` (Gammell, Barfoot & Srinivasa 2018, Informed sampling
    for asymptotically optimal path planning, Alg. 1-2), ``frame`` a :class:`Frame`
    (zeros when not ``direct``). Scalars, not arrays: the draw's loop then keeps them
    in registers instead of reloading them after every call that advances the generator.
    """
    d = _dist(f2, f1)
    box_volume = (hi[0] - lo[0]) * (hi[1] - lo[1]) * (hi[2] - lo[2])
    if c <= d or spheroid_volume(f1, f2, c) >= box_volume or d == 0.0:
        return False, Frame(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    r = _basis(f2[0] - f1[0], f2[1] - f1[1], f2[2] - f1[2])
    minor = np.sqrt(c * c - d * d) / 2.0
    return True, Frame(r[0, 0], r[0, 1], r[0, 2], r[1, 0], r[1, 1], r[1, 2], r[2, 0], r[2, 1], r[2, 2],
                       c / 2.0, minor, minor, (f1[0] + f2[0]) / 2.0, (f1[1] + f2[1]) / 2.0, (f1[2] + f2[2]) / 2.0)


@njit(cache=True, nogil=True, inline="always")
def _in_box_point(x, y, z, box):
    return box[0] <= x < box[3] and box[1] <= y < box[4] and box[2] <= z < box[5]


@njit(cache=True, nogil=True, inline="always")
def _box_point(state, box):
    """A uniform point of ``box`` (:func:`_box`), its coordinates drawn in axis order."""
    x = box[0] + (box[3] - box[0]) * uniform(state)
    y = box[1] + (box[4] - box[1]) * uniform(state)
    z = box[2] + (box[5] - box[2]) * uniform(state)
    return x, y, z


@njit(cache=True, nogil=True, inline="always")
def _draw(out, s, state, direct, frame, foci, c, box):
    """Write one sample of the spheroid of :func:`_frame`'s ``(direct, frame)`` into ``out[s]`` (uniform in the
    box if rejection fails); ``foci`` and ``box`` as :func:`_foci` and :func:`_box` give them.

    Inlined and on scalars: called once per sample, a compiled call with a dozen array
    arguments and a row view would cost more than the draw itself (so the arguments stay flat).
    """
    x, y, z = 0.0, 0.0, 0.0
    found = False
    if not direct:
        for _ in range(TRIES):
            x, y, z = _box_point(state, box)
            d0, d1, d2 = x - foci[0], y - foci[1], z - foci[2]
            e0, e1, e2 = x - foci[3], y - foci[4], z - foci[5]
            if np.sqrt(d0 * d0 + d1 * d1 + d2 * d2) + np.sqrt(e0 * e0 + e1 * e1 + e2 * e2) <= c:
                found = True
                break
    else:
        for _ in range(TRIES):
            u, v, w = unit_ball(state)
            u, v, w = frame.l0 * u, frame.l1 * v, frame.l2 * w
            x = frame.c00 * u + frame.c01 * v + frame.c02 * w + frame.x0
            y = frame.c10 * u + frame.c11 * v + frame.c12 * w + frame.y0
            z = frame.c20 * u + frame.c21 * v + frame.c22 * w + frame.z0
            if _in_box_point(x, y, z, box):
                found = True
                break
    if not found:
        x, y, z = _box_point(state, box)
    out[s, 0], out[s, 1], out[s, 2] = x, y, z


@njit(cache=True, nogil=True, inline="always")
def _tube(out, s, state, path, lengths, total, bases, radius, box):
    """Write a point uniform over the union of cylinders of ``radius`` around the path's segments into ``out[s]``.

    The segment is drawn in proportion to its length (``lengths``, summing to
    ``total``), the point uniformly along it and the offset uniformly in the
    perpendicular disc (``bases[k]``, segment ``k``'s :func:`_basis`). Flat arguments, inlined: as :func:`_draw`.
    """
    n = lengths.shape[0]
    for _ in range(TRIES):
        u = uniform(state) * total
        k = 0
        while k < n - 1 and u > lengths[k]:
            u -= lengths[k]
            k += 1
        if lengths[k] == 0.0:
            continue
        r = radius * np.sqrt(uniform(state))
        phi = 2.0 * np.pi * uniform(state)
        t = uniform(state)
        cos, sin = r * np.cos(phi), r * np.sin(phi)
        x = path[k, 0] + (path[k + 1, 0] - path[k, 0]) * t + (cos * bases[k, 0, 1] + sin * bases[k, 0, 2])
        y = path[k, 1] + (path[k + 1, 1] - path[k, 1]) * t + (cos * bases[k, 1, 1] + sin * bases[k, 1, 2])
        z = path[k, 2] + (path[k + 1, 2] - path[k, 2]) * t + (cos * bases[k, 2, 1] + sin * bases[k, 2, 2])
        if _in_box_point(x, y, z, box):
            out[s, 0], out[s, 1], out[s, 2] = x, y, z
            return
    out[s, 0], out[s, 1], out[s, 2] = _box_point(state, box)


@njit(cache=True, nogil=True)
def fill_uniform(out, state, lo, hi):
    """Rows of ``out`` (m, 3) uniform over the box ``[lo, hi)``."""
    box = _box(lo, hi)
    for s in range(out.shape[0]):
        out[s, 0], out[s, 1], out[s, 2] = _box_point(state, box)


@njit(cache=True, nogil=True)
def fill_spheroid(out, state, f1, f2, c, lo, hi):
    """The prolate spheroid with foci ``f1``, ``f2`` and diameter ``c`` in the box (uniform when ``c`` is inf)."""
    if not np.isfinite(c):
        fill_uniform(out, state, lo, hi)
        return
    direct, frame = _frame(f1, f2, c, lo, hi)
    foci, box = _foci(f1, f2), _box(lo, hi)
    for s in range(out.shape[0]):
        _draw(out, s, state, direct, frame, foci, c, box)


@njit(cache=True, nogil=True)
def fill_tube(out, state, path, n_path, radius, lo, hi):
    """The union of cylinders of ``radius`` around the first ``n_path`` vertices of ``path``."""
    lengths = np.empty(n_path - 1)
    bases = np.zeros((n_path - 1, 3, 3))
    total = 0.0
    for k in range(n_path - 1):
        lengths[k] = _dist(path[k + 1], path[k])
        total += lengths[k]
        if lengths[k] > 0.0:
            bases[k] = _basis(path[k + 1, 0] - path[k, 0], path[k + 1, 1] - path[k, 1], path[k + 1, 2] - path[k, 2])
    box = _box(lo, hi)
    for s in range(out.shape[0]):
        _tube(out, s, state, path, lengths, total, bases, radius, box)


@njit(cache=True, nogil=True)
def fill_beacons(out, state, start, goal, c, path, n_path, lo, hi):
    """GuILD local subsets (Scalise et al. 2023): two spheroids through a beacon.

    The beacon is a uniformly drawn interior vertex of the solution ``path[:n_path]``
    (of length ``c``); the subsets are the spheroids start-beacon and beacon-goal
    whose diameters are the solution's lengths to and from the beacon, chosen in
    proportion to their volumes. Lengths and volumes are computed once per call and
    each spheroid's frame when its beacon is first drawn. Flat arguments: the samplers' one contract for kernels
    (arrays and scalars, no records to build per call).
    """
    whole_direct, whole = _frame(start, goal, c, lo, hi)
    ends, box = _foci(start, goal), _box(lo, hi)
    if n_path < 3:
        for s in range(out.shape[0]):
            _draw(out, s, state, whole_direct, whole, ends, c, box)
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
    frames = np.empty((n_path, 2, FRAME))
    for s in range(out.shape[0]):
        b = 1 + int(uniform(state) * (n_path - 2))
        if v1[b] + v2[b] <= 0.0:
            _draw(out, s, state, whole_direct, whole, ends, c, box)
            continue
        side = 0 if uniform(state) * (v1[b] + v2[b]) < v1[b] else 1
        f1, f2 = (start, path[b]) if side == 0 else (path[b], goal)
        length = to_beacon[b] if side == 0 else from_beacon[b]
        if not framed[b, side]:
            direct[b, side], frame = _frame(f1, f2, length, lo, hi)
            for e in range(FRAME):
                frames[b, side, e] = frame[e]
            framed[b, side] = True
        _draw(out, s, state, direct[b, side], _frame_row(frames[b, side]), _foci(f1, f2), length, box)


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
def guide_table(cdf):
    """Guide table of a running sum ``cdf`` (m,) of positive weights (Chen & Asau 1974), shape (m + 1,).

    Entry ``b`` is the first index whose running sum exceeds ``b`` m-ths of the total,
    so :func:`fill_region` finds a drawn value's voxel in a step or two from its bucket
    instead of by bisection.
    """
    m = cdf.shape[0]
    step = cdf[m - 1] / m
    guide = np.empty(m + 1, np.int64)
    v = 0
    for b in range(m + 1):
        while v < m and cdf[v] <= b * step:
            v += 1
        guide[b] = v
    return guide


@njit(cache=True, nogil=True, inline="always")
def _first_above(cdf, guide, x):
    """The first index ``v`` with ``cdf[v] > x`` (``len(cdf)`` when none): ``np.searchsorted(cdf, x, "right")``,
    started from ``x``'s bucket of :func:`guide_table` and stepped to the exact answer."""
    m = cdf.shape[0]
    v = guide[min(max(int(x * (m / cdf[m - 1])), 0), m)]
    while v > 0 and cdf[v - 1] > x:
        v -= 1
    while v < m and cdf[v] <= x:
        v += 1
    return v


@njit(cache=True, nogil=True)
def fill_region(out, state, cdf, guide, cells):
    """A voxel of ``cells`` (m, 3) drawn in proportion to its probability (``cdf``, cumulative, and its
    :func:`guide_table`), then uniform inside."""
    total = cdf[cdf.shape[0] - 1]
    for s in range(out.shape[0]):
        v = min(_first_above(cdf, guide, uniform(state) * total), cdf.shape[0] - 1)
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
