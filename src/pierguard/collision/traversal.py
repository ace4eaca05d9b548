"""Exact segment-versus-voxel traversal (Amanatides & Woo, 1987, 3-D DDA).

Coordinates here are continuous voxel coordinates: voxel ``(i, j, k)`` is the cube
``[i, i+1] x [j, j+1] x [k, k+1]``.

The contact rule
----------------
A segment *passes through* every voxel whose **closed** cube it meets. A segment
that crosses an edge or a corner shared by several voxels therefore touches all of
them, and one that runs along a face touches the voxels on both sides. A segment is
free iff every voxel it passes through lies inside the grid and is unblocked. This
rule is conservative (it never lets a path squeeze between two diagonal obstacles),
and it makes the straight move between two neighbouring voxel centres free exactly
when every voxel of the move's bounding box is free, which is grid A*'s
no-corner-cutting rule. Contacts within ``EPS`` voxels count as contacts, so that
ties lost to rounding are decided the safe way.
"""

from __future__ import annotations

import numpy as np
from numba import njit

EPS = 1e-9


@njit(cache=True)
def _axis_cells(u):
    """Cells ``lo..hi`` whose closed span holds coordinate ``u`` (two on a boundary)."""
    r = np.floor(u + 0.5)
    if abs(u - r) <= EPS:
        return np.int64(r) - 1, np.int64(r)
    f = np.int64(np.floor(u))
    return f, f


@njit(cache=True)
def _axis_setup(a, b):
    """One axis's DDA state: (moving, cell, step, t_max, t_delta, lo, hi)."""
    d = b - a
    l0, h0 = _axis_cells(a)
    if abs(d) <= EPS:
        l1, h1 = _axis_cells(b)
        return False, np.int64(0), np.int64(0), np.inf, np.inf, min(l0, l1), max(h0, h1)
    step = np.int64(1) if d > 0 else np.int64(-1)
    r = np.floor(a + 0.5)
    if abs(a - r) <= EPS:
        cell = np.int64(r) if step > 0 else np.int64(r) - 1
    else:
        cell = np.int64(np.floor(a))
    bound = cell + 1 if step > 0 else cell
    return True, cell, step, (bound - a) / d, 1.0 / abs(d), l0, h0


@njit(cache=True)
def _event_cells(moving, cell, step, t_max, t_event, tol, lo, hi):
    """Cells of one axis at the event time ``t_event``, and whether it crosses there (flat scalars: one axis of the
    walk's per-axis state, called three times per event)."""
    if not moving:
        return lo, hi, False
    if t_max <= t_event + tol:
        return min(cell, cell + step), max(cell, cell + step), True
    return cell, cell, False


@njit(cache=True)
def _box(occ, i0, i1, j0, j1, k0, k1, out, n):
    """Visit the voxel box ``[i0..i1] x [j0..j1] x [k0..k1]``.

    Records visited indices into ``out[n:]``; with ``out`` None it stops at the first
    blocked voxel instead. Returns the new record count and whether a blocked voxel
    (or one outside the grid) was met. The box's six bounds stay scalars: the walk computes them per event.
    """
    nx, ny, nz = occ.shape
    blocked = False
    for i in range(i0, i1 + 1):
        for j in range(j0, j1 + 1):
            for k in range(k0, k1 + 1):
                if out is not None:
                    out[n, 0] = i
                    out[n, 1] = j
                    out[n, 2] = k
                    n += 1
                if i < 0 or j < 0 or k < 0 or i >= nx or j >= ny or k >= nz or occ[i, j, k]:
                    blocked = True
                    if out is None:
                        return n, True
    return n, blocked


@njit(cache=True)
def walk(occ, a, b, out):
    """Traverse the segment ``a -> b`` (voxel coordinates) under the contact rule.

    Parameters
    ----------
    occ : ndarray of bool, shape (nx, ny, nz)
        Blocked voxels.
    a, b : ndarray of float64, shape (3,)
        Segment end points in voxel coordinates.
    out : ndarray of int64, shape (m, 3), or None
        Receives every visited voxel (with repeats); ``m`` must be at least
        :func:`record_capacity`. With None the walk stops at the first blocked voxel.

    Returns
    -------
    count : int
        Rows written to ``out``.
    blocked : bool
        Whether the segment meets a blocked voxel or leaves the grid.
    """
    mx, cx, sx, tx, dx, lx, hx = _axis_setup(a[0], b[0])
    my, cy, sy, ty, dy, ly, hy = _axis_setup(a[1], b[1])
    mz, cz, sz, tz, dz, lz, hz = _axis_setup(a[2], b[2])
    n, blocked = _box(occ, lx, hx, ly, hy, lz, hz, out, 0)
    if blocked and out is None:
        return n, True
    length = np.sqrt((b[0] - a[0]) ** 2 + (b[1] - a[1]) ** 2 + (b[2] - a[2]) ** 2)
    tol = EPS / max(length, EPS)
    while True:
        t_event = min(tx, min(ty, tz))
        if t_event >= 1.0 - tol:
            break
        i0, i1, kx = _event_cells(mx, cx, sx, tx, t_event, tol, lx, hx)
        j0, j1, ky = _event_cells(my, cy, sy, ty, t_event, tol, ly, hy)
        k0, k1, kz = _event_cells(mz, cz, sz, tz, t_event, tol, lz, hz)
        n, hit = _box(occ, i0, i1, j0, j1, k0, k1, out, n)
        if hit:
            blocked = True
            if out is None:
                return n, True
        if kx:
            cx += sx
            tx += dx
        if ky:
            cy += sy
            ty += dy
        if kz:
            cz += sz
            tz += dz
    if mx:
        lx, hx = _axis_cells(b[0])
    if my:
        ly, hy = _axis_cells(b[1])
    if mz:
        lz, hz = _axis_cells(b[2])
    n, hit = _box(occ, lx, hx, ly, hy, lz, hz, out, n)
    return n, blocked or hit


def record_capacity(a: np.ndarray, b: np.ndarray) -> int:
    """Rows ``out`` needs for :func:`walk` to record the segment ``a -> b``."""
    crossings = int(np.sum(np.ceil(np.abs(np.asarray(b) - np.asarray(a))))) + 3
    return 8 * (crossings + 2)


@njit(cache=True)
def segment_free(occ, a, b):
    """Whether the segment ``a -> b`` (voxel coordinates, shape (3,)) is free."""
    return not walk(occ, a, b, None)[1]


@njit(cache=True)
def segments_free(occ, a, b):
    """Validity of many segments: ``a``, ``b`` shape (n, 3) -> bool, shape (n,)."""
    n = a.shape[0]
    result = np.empty(n, dtype=np.bool_)
    for s in range(n):
        result[s] = not walk(occ, a[s], b[s], None)[1]
    return result


@njit(cache=True, inline="always")
def point_free(occ, p):
    """Whether every voxel whose closed cube holds ``p`` (voxel coordinates, shape (3,)) is inside and free.

    Every segment ending at ``p`` touches those voxels, so none is free when this is False.
    """
    lx, hx = _axis_cells(p[0])
    ly, hy = _axis_cells(p[1])
    lz, hz = _axis_cells(p[2])
    return not _box(occ, lx, hx, ly, hy, lz, hz, None, 0)[1]


@njit(cache=True)
def points_free(occ, p):
    """Validity of points, shape (n, 3) -> bool (n,): every voxel whose closed cube holds it is free."""
    n = p.shape[0]
    result = np.empty(n, dtype=np.bool_)
    for s in range(n):
        result[s] = point_free(occ, p[s])
    return result
