"""An independent, deliberately simple camera visibility test, used by the test suite as a reference.

It is written from the specification alone (not from the product's code) and uses a different line-of-sight method:
instead of a voxel traversal it samples each sight line densely (step at most resolution/16, both ends included) and
requires every sample to lie in a free voxel inside the grid. The two can therefore disagree only on grazing sight
lines (lines that touch the boundary of a blocked cube without entering it); `grazing` flags those.

World: a boolean occupancy grid of shape (nx, ny, nz), True = blocked; voxel (i, j, k) is the closed cube
origin + resolution * [i, i+1] x [j, j+1] x [k, k+1]; everything outside the grid is blocked for lines of sight.

A face is one face of a blocked voxel, given by the voxel index and an axis normal d; its centre is
origin + resolution * (index + 0.5) + 0.5 * resolution * d. A face is seen from a pose iff it is in range, in front,
inside the frustum, within the incidence limit (for d and, when given, for the fitted normal) and the segment from the
camera to c + 0.25 * resolution * d stays in free voxels inside the grid.

Plain numpy only.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

# Axis normals in the order used by `exposed_faces`: +x, -x, +y, -y, +z, -z.
NORMALS = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], dtype=np.int64)

# Samples per line-of-sight chunk (survivors x samples), to bound memory.
_CHUNK_SAMPLES = 1 << 19
# The coarse pass samples every _COARSE-th fine sample (an exact subset of the fine samples).
_COARSE = 8


@dataclass(frozen=True)
class Cam:
    """Camera model: full field-of-view angles and incidence limit in degrees, ranges in metres."""

    horizontal_fov: float = 80.0
    vertical_fov: float = 64.0
    min_range: float = 0.5
    max_range: float = 3.0
    max_incidence: float = 60.0
    face_incidence: float | None = None  # limit for the face's axis normal d; None: max_incidence (both normals)


def _as_occupancy(occupancy) -> np.ndarray:
    occ = np.asarray(occupancy, dtype=bool)
    if occ.ndim != 3:
        raise ValueError(f"occupancy must be 3-D, got shape {occ.shape}")
    return occ


def _as_faces(voxels, normals) -> tuple[np.ndarray, np.ndarray]:
    v = np.asarray(voxels, dtype=np.int64).reshape(-1, 3)
    d = np.asarray(normals, dtype=np.int64).reshape(-1, 3)
    if v.shape != d.shape:
        raise ValueError(f"voxels {v.shape} and normals {d.shape} differ in shape")
    if d.size and not np.all(np.abs(d).sum(axis=1) == 1):
        raise ValueError("normals must be axis unit vectors")
    return v, d


def face_centres(voxels: np.ndarray, normals: np.ndarray, resolution: float, origin) -> np.ndarray:
    """Centres (n, 3) of the faces: origin + resolution * (voxel + 0.5) + 0.5 * resolution * normal."""
    v, d = _as_faces(voxels, normals)
    o = np.asarray(origin, dtype=np.float64).reshape(3)
    return o + float(resolution) * (v + 0.5) + 0.5 * float(resolution) * d


def exposed_faces(occupancy: np.ndarray, mask: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """All faces of blocked voxels (within `mask` if given) whose neighbour across the face is inside and free.

    Returns (voxels (n, 3) int64, normals (n, 3) int64), sorted by (i, j, k, normal index) with the normal order
    +x, -x, +y, -y, +z, -z.
    """
    occ = _as_occupancy(occupancy)
    shape = np.array(occ.shape, dtype=np.int64)
    solid = occ if mask is None else occ & np.asarray(mask, dtype=bool)
    cells = np.argwhere(solid).astype(np.int64)
    vox, nrm, order = [], [], []
    for n_index, d in enumerate(NORMALS):
        nb = cells + d
        inside = np.all((nb >= 0) & (nb < shape), axis=1)
        keep = np.zeros(len(cells), dtype=bool)
        nbi = nb[inside]
        keep[inside] = ~occ[nbi[:, 0], nbi[:, 1], nbi[:, 2]]
        vox.append(cells[keep])
        nrm.append(np.broadcast_to(d, (int(keep.sum()), 3)))
        order.append(np.full(int(keep.sum()), n_index, dtype=np.int64))
    v = np.concatenate(vox) if vox else np.zeros((0, 3), np.int64)
    d = np.concatenate(nrm) if nrm else np.zeros((0, 3), np.int64)
    k = np.concatenate(order) if order else np.zeros(0, np.int64)
    idx = np.lexsort((k, v[:, 2], v[:, 1], v[:, 0]))
    return np.ascontiguousarray(v[idx]), np.ascontiguousarray(d[idx])


def _axes(yaw: float, tilt: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    cy, sy, ct, st = np.cos(yaw), np.sin(yaw), np.cos(tilt), np.sin(tilt)
    f = np.array([cy * ct, sy * ct, st])
    r = np.array([sy, -cy, 0.0])
    u = np.cross(r, f)
    return f, r, u


def _cheap_tests(cam: Cam, p: np.ndarray, yaw: float, tilt: float, c: np.ndarray, d: np.ndarray,
                 fitted: np.ndarray | None) -> np.ndarray:
    """Tests 1-4 (range, in front, frustum, incidence) for all faces; (n,) bool."""
    f, r, u = _axes(yaw, tilt)
    w = c - p  # camera -> face centre
    dist = np.sqrt(np.einsum("ij,ij->i", w, w))
    ok = (dist >= cam.min_range) & (dist <= cam.max_range)
    a = w @ f
    ok &= a > 0
    ok &= np.abs(np.arctan2(w @ r, a)) <= np.radians(cam.horizontal_fov) / 2
    ok &= np.abs(np.arctan2(w @ u, a)) <= np.radians(cam.vertical_fov) / 2
    cos_limit = np.cos(np.radians(cam.max_incidence))
    with np.errstate(divide="ignore", invalid="ignore"):
        back = -w / dist[:, None]  # unit direction from face centre to camera
    ok &= dist > 0
    face_limit = cos_limit if cam.face_incidence is None else np.cos(np.radians(cam.face_incidence))
    ok &= np.einsum("ij,ij->i", back, d) >= face_limit
    if fitted is not None:
        given = ~np.any(np.isnan(fitted), axis=1)
        ok &= ~given | (np.einsum("ij,ij->i", back, np.nan_to_num(fitted)) >= cos_limit)
    return ok


def _free(occ: np.ndarray, resolution: float, origin: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Whether points q (..., 3) lie inside the grid box and in a free voxel floor((q - origin) / resolution)."""
    idx = np.floor((q - origin) / resolution).astype(np.int64)
    shape = np.array(occ.shape, dtype=np.int64)
    inside = np.all((idx >= 0) & (idx < shape), axis=-1)
    clipped = np.clip(idx, 0, shape - 1)
    blocked = occ[clipped[..., 0], clipped[..., 1], clipped[..., 2]]
    return inside & ~blocked


def clear_lines(occupancy, resolution: float, origin, starts: np.ndarray, ends: np.ndarray) -> np.ndarray:
    """Whether each segment starts[i] -> ends[i] stays in free voxels inside the grid; (m,) bool.

    Each segment is sampled at t = i / (N - 1), i = 0..N-1, as start * (1 - t) + end * t (so both ends are exact),
    with N chosen per chunk so that the step is at most resolution / 16. A coarse pass over every 8th sample (an
    exact subset of the fine samples) rejects most blocked lines first; it never changes the result.
    """
    occ = _as_occupancy(occupancy)
    res = float(resolution)
    o = np.asarray(origin, dtype=np.float64).reshape(3)
    s = np.asarray(starts, dtype=np.float64).reshape(-1, 3)
    e = np.asarray(ends, dtype=np.float64).reshape(-1, 3)
    s, e = np.broadcast_arrays(s, e)
    m = len(e)
    out = np.zeros(m, dtype=bool)
    if m == 0:
        return out
    length = np.linalg.norm(e - s, axis=1)
    coarse_step = res * _COARSE / 16.0
    # Coarse intervals per segment; the fine sampling has _COARSE times as many intervals.
    intervals = np.maximum(1, np.ceil(length / coarse_step).astype(np.int64))
    order = np.argsort(intervals, kind="stable")
    start = 0
    while start < m:
        top = int(intervals[order[start]])
        # Grow the chunk while the largest interval count in it keeps the sample budget.
        n_fine = _COARSE * top + 1
        count = max(1, _CHUNK_SAMPLES // n_fine)
        stop = min(m, start + count)
        top = int(intervals[order[stop - 1]])
        n_fine = _COARSE * top + 1
        stop = min(stop, start + max(1, _CHUNK_SAMPLES // n_fine))
        sel = order[start:stop]
        t = np.arange(n_fine, dtype=np.float64) / (n_fine - 1)
        ss, ee = s[sel], e[sel]
        tc = t[::_COARSE]
        qc = ss[:, None, :] * (1.0 - tc)[None, :, None] + ee[:, None, :] * tc[None, :, None]
        alive = np.all(_free(occ, res, o, qc), axis=1)
        if np.any(alive):
            sa, ea = ss[alive], ee[alive]
            q = sa[:, None, :] * (1.0 - t)[None, :, None] + ea[:, None, :] * t[None, :, None]
            fine = np.all(_free(occ, res, o, q), axis=1)
            ok = np.zeros(len(sel), dtype=bool)
            ok[np.flatnonzero(alive)] = fine
            out[sel] = ok
        start = stop
    return out


def clear_line(occupancy, resolution: float, origin, p, e) -> bool:
    """Whether the single segment p -> e stays in free voxels inside the grid (see `clear_lines`)."""
    return bool(clear_lines(occupancy, resolution, origin, np.reshape(p, (1, 3)), np.reshape(e, (1, 3)))[0])


def _prepare(occupancy, voxels, normals, fitted):
    occ = _as_occupancy(occupancy)
    v, d = _as_faces(voxels, normals)
    fit = None
    if fitted is not None:
        fit = np.asarray(fitted, dtype=np.float64).reshape(-1, 3)
        if fit.shape != d.shape:
            raise ValueError(f"fitted {fit.shape} must match normals {d.shape}")
    return occ, v, d, fit


def _seen(occ, res, o, cam, p, yaw, tilt, c, d, ends, fit) -> np.ndarray:
    ok = _cheap_tests(cam, p, float(yaw), float(tilt), c, d, fit)
    survivors = np.flatnonzero(ok)
    if len(survivors):
        ok[survivors] = clear_lines(occ, res, o, p[None, :], ends[survivors])
    return ok


def seen_from(occupancy, resolution: float, origin, cam: Cam, position, yaw: float, tilt: float, voxels, normals,
              fitted=None) -> np.ndarray:
    """Which faces are seen from one pose; (n,) bool.

    `fitted` is an optional (n, 3) array of unit surface normals; the incidence rule must hold for it too. A row of
    NaNs means "no fitted normal for this face".
    """
    occ, v, d, fit = _prepare(occupancy, voxels, normals, fitted)
    res = float(resolution)
    o = np.asarray(origin, dtype=np.float64).reshape(3)
    c = face_centres(v, d, res, o)
    ends = c + 0.25 * res * d
    p = np.asarray(position, dtype=np.float64).reshape(3)
    return _seen(occ, res, o, cam, p, yaw, tilt, c, d.astype(np.float64), ends, fit)


def seen_by_any(occupancy, resolution: float, origin, cam: Cam, positions, yaws, tilts, voxels, normals,
                fitted=None) -> np.ndarray:
    """Which faces are seen from at least one of the poses (positions (m, 3), yaws (m,), tilts (m,)); (n,) bool."""
    occ, v, d, fit = _prepare(occupancy, voxels, normals, fitted)
    res = float(resolution)
    o = np.asarray(origin, dtype=np.float64).reshape(3)
    ps = np.asarray(positions, dtype=np.float64).reshape(-1, 3)
    ys = np.broadcast_to(np.asarray(yaws, dtype=np.float64), (len(ps),))
    ts = np.broadcast_to(np.asarray(tilts, dtype=np.float64), (len(ps),))
    c = face_centres(v, d, res, o)
    df = d.astype(np.float64)
    ends = c + 0.25 * res * d
    seen = np.zeros(len(v), dtype=bool)
    for p, yaw, tilt in zip(ps, ys, ts):
        todo = np.flatnonzero(~seen)
        if len(todo) == 0:
            break
        sub_fit = None if fit is None else fit[todo]
        seen[todo] = _seen(occ, res, o, cam, p, yaw, tilt, c[todo], df[todo], ends[todo], sub_fit)
    return seen


def grazing(occupancy, resolution: float, origin, p, e, tol: float) -> bool:
    """Whether the segment p -> e comes within `tol` of a blocked cube (or the grid boundary) without entering more.

    Approximated by dense sampling (step at most min(resolution / 16, max(tol, resolution / 256))). For each sample the
    distances to the closed cubes of the 3x3x3 voxels around it are computed exactly (cells outside the grid count as
    blocked); the segment touches when some sample is within `tol` of a blocked cube, and enters when some sample is
    farther than `tol` from every free cube. Returns touches and not enters. Needs 0 <= tol < resolution (the
    neighbourhood is exact for distances below one voxel).
    """
    occ = _as_occupancy(occupancy)
    res = float(resolution)
    tol = float(tol)
    if not 0 <= tol < res:
        raise ValueError(f"tol must be in [0, resolution), got {tol}")
    o = np.asarray(origin, dtype=np.float64).reshape(3)
    a = np.asarray(p, dtype=np.float64).reshape(3)
    b = np.asarray(e, dtype=np.float64).reshape(3)
    step = min(res / 16.0, max(tol, res / 256.0))
    n = int(np.ceil(np.linalg.norm(b - a) / step)) + 1
    t = np.arange(n, dtype=np.float64) / max(n - 1, 1)
    q = a[None, :] * (1.0 - t)[:, None] + b[None, :] * t[:, None]  # (S, 3)
    base = np.floor((q - o) / res).astype(np.int64)
    offsets = np.stack(np.meshgrid([-1, 0, 1], [-1, 0, 1], [-1, 0, 1], indexing="ij"), axis=-1).reshape(-1, 3)
    cells = base[:, None, :] + offsets[None, :, :]  # (S, 27, 3)
    shape = np.array(occ.shape, dtype=np.int64)
    inside = np.all((cells >= 0) & (cells < shape), axis=-1)
    clipped = np.clip(cells, 0, shape - 1)
    blocked = ~inside | occ[clipped[..., 0], clipped[..., 1], clipped[..., 2]]
    lo = o + res * cells
    hi = lo + res
    gap = np.maximum(np.maximum(lo - q[:, None, :], q[:, None, :] - hi), 0.0)
    dist = np.sqrt(np.einsum("ijk,ijk->ij", gap, gap))  # (S, 27)
    d_blocked = np.where(blocked, dist, np.inf).min(axis=1)
    d_free = np.where(blocked, np.inf, dist).min(axis=1)
    touches = bool(np.min(d_blocked) <= tol)
    enters = bool(np.max(d_free) > tol)
    return touches and not enters
