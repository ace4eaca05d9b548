"""Grid A* on voxels (Hart, Nilsson & Raphael, 1968).

The graph is 26-connected with move costs 1, sqrt(2) and sqrt(3) voxels. A move is
allowed only if every voxel of its bounding box is free (no corner cutting), the rule
of the Moving AI voxel benchmarks; under the contact rule of
:mod:`pierguard.collision.traversal` this is exactly "the straight segment between
the two voxel centres is free". The heuristic is the 3-D octile distance, which is
consistent, so the first expansion of the goal is optimal. Ties in ``f`` go to the
smaller ``h`` (the deeper node), then to the smaller flat voxel index.

The map is read in place. Each thread keeps its search arrays between calls on
grids of up to ``KEEP_VOXELS`` voxels (the label generator and the references search
one map many times) and, after a search, clears only the voxels it touched, so a
call costs what its search costs and not what the map's size costs.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass

import numpy as np
from numba import njit

SQRT2 = np.sqrt(2.0)
SQRT3 = np.sqrt(3.0)


def _moves() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The 26 moves, their costs and the bit masks of their bounding boxes.

    Bit ``(di + 1) * 9 + (dj + 1) * 3 + (dk + 1)`` stands for neighbour ``(di, dj, dk)``.
    """
    deltas, costs, masks = [], [], []
    for di in (-1, 0, 1):
        for dj in (-1, 0, 1):
            for dk in (-1, 0, 1):
                if di == dj == dk == 0:
                    continue
                mask = 0
                for a in sorted({0, di}):
                    for b in sorted({0, dj}):
                        for c in sorted({0, dk}):
                            mask |= 1 << ((a + 1) * 9 + (b + 1) * 3 + (c + 1))
                deltas.append((di, dj, dk))
                costs.append(np.sqrt(abs(di) + abs(dj) + abs(dk)))
                masks.append(mask)
    return np.array(deltas, np.int64), np.array(costs, np.float64), np.array(masks, np.int64)


MOVES, MOVE_COSTS, MOVE_MASKS = _moves()
KEEP_VOXELS = 1 << 23
OPEN_ROWS = 1 << 16
"""Rows of a thread's open list when it is first made."""


@njit(cache=True, inline="always")
def _octile(i, j, k, gi, gj, gk):
    a = abs(i - gi)
    b = abs(j - gj)
    c = abs(k - gk)
    lo = min(a, min(b, c))
    hi = max(a, max(b, c))
    mid = a + b + c - lo - hi
    return SQRT3 * lo + SQRT2 * (mid - lo) + (hi - mid)


@njit(cache=True, inline="always")
def _before(f1, h1, n1, f2, h2, n2):
    if f1 != f2:
        return f1 < f2
    if h1 != h2:
        return h1 < h2
    return n1 < n2


_u = np.uint64
"""Index cast: numba drops its negative-index wraparound on unsigned indices. Used only
where the index is known to be non-negative."""

_CLOSED = np.uint8(1)
_SEEN = np.uint8(2)
_MOVE_SHIFT = 2
_NO_MOVE = 31
_WIDTH = 0.0625
_PER_WIDTH = 1.0 / _WIDTH
_RING = 1 << int(np.ceil(np.log2(2 * SQRT3 * _PER_WIDTH + 2)))
_FOUND, _EXHAUSTED, _FULL = 0, 1, 2


@njit(cache=True, inline="always")
def _shift(heap, dst, src):
    """Copy heap slot ``src`` into slot ``dst``."""
    d, s = _u(dst), _u(src)
    heap[d, 0], heap[d, 1], heap[d, 2] = heap[s, 0], heap[s, 1], heap[s, 2]


@njit(cache=True, inline="always")
def _push(heap, count, f, h, node):
    """Insert entry ``(f, h, node)`` into the binary heap of ``count`` entries."""
    i = count
    while i > 0:
        up = (i - 1) >> 1
        row = _u(up)
        if not _before(f, h, node, heap[row, 0], heap[row, 1], heap[row, 2]):
            break
        _shift(heap, i, up)
        i = up
    row = _u(i)
    heap[row, 0], heap[row, 1], heap[row, 2] = f, h, node


@njit(cache=True, inline="always")
def _sift_down(heap, count, f, h, node):
    """Place entry ``(f, h, node)`` from the root down a binary heap of ``count`` entries."""
    i = 0
    while True:
        child = 2 * i + 1
        if child >= count:
            break
        left, right = _u(child), _u(child + 1)
        if child + 1 < count and _before(
            heap[right, 0], heap[right, 1], heap[right, 2], heap[left, 0], heap[left, 1], heap[left, 2]
        ):
            child += 1
        row = _u(child)
        if not _before(heap[row, 0], heap[row, 1], heap[row, 2], f, h, node):
            break
        _shift(heap, i, child)
        i = child
    row = _u(i)
    heap[row, 0], heap[row, 1], heap[row, 2] = f, h, node


@njit(cache=True)
def flat_offsets(sx, sy):
    """Flat index steps of a C-ordered grid with strides ``sx``, ``sy``, 1: ``(offsets, box)``, the 26 moves
    (int64 (26,), in :data:`MOVES` order) and the 27 voxels of the 3x3x3 box (int64 (27,), bit order of
    :data:`MOVE_MASKS`)."""
    offsets = np.empty(26, np.int64)
    for m in range(26):
        offsets[m] = MOVES[m, 0] * sx + MOVES[m, 1] * sy + MOVES[m, 2]
    box = np.empty(27, np.int64)
    for a in range(3):
        for b in range(3):
            for c in range(3):
                box[a * 9 + b * 3 + c] = (a - 1) * sx + (b - 1) * sy + (c - 1)
    return offsets, box


@njit(cache=True, inline="always")
def free_box(blocked, node, i, j, k, shape, box):
    """Bit ``(a + 1) * 9 + (b + 1) * 3 + (c + 1)`` set where voxel ``(i + a, j + b, k + c)``
    is inside the grid and free."""
    nx, ny, nz = shape
    free = 0
    if 0 < i < nx - 1 and 0 < j < ny - 1 and 0 < k < nz - 1:
        for b in range(27):
            free |= np.int64(blocked[_u(node + box[b])] ^ 1) << b
        return free
    for a in range(3):
        if 0 <= i + a - 1 < nx:
            for b in range(3):
                if 0 <= j + b - 1 < ny:
                    for c in range(3):
                        if 0 <= k + c - 1 < nz:
                            bit = a * 9 + b * 3 + c
                            free |= np.int64(blocked[_u(node + box[bit])] ^ 1) << bit
    return free


@njit(cache=True, nogil=True)
def _search(blocked, state, shape, t, g, base, heap, pool, links, heads, sizes, touched, counters):
    """Resumable A* from the voxel on the heap to voxel ``t``, over a grid flattened in C order.

    ``blocked`` (uint8, 0 or 1) is the map. ``state`` holds per voxel the ``_CLOSED``
    and ``_SEEN`` bits and, above ``_MOVE_SHIFT``, the index of the move that reached
    it (``_NO_MOVE`` for the start); it is zero where the search has not been, and
    every voxel the search marks is listed in ``touched``, so the caller can clear
    exactly those. ``g`` is meaningful only where ``_SEEN`` is set, so it needs no
    initialisation.

    The open list is a ring of ``_RING`` buckets of ``f`` (bucket ``b`` holds
    ``base + b * _WIDTH <= f < base + (b + 1) * _WIDTH``). The current bucket is the
    binary heap ``heap`` of rows ``(f, h, node)``; later ones are linked lists of rows
    of ``pool`` (``links`` the next row, ``heads`` / ``sizes`` per ring slot). The
    heuristic is consistent, so a child's ``f`` lies within ``2 sqrt(3)`` of its
    parent's and the ring never wraps onto a live bucket. Superseded entries stay
    (lazy deletion): a voxel's live entry (``f == g + h``) orders before its stale
    ones, so a stale one surfaces after the voxel is closed and is dropped, or is
    dropped as its bucket becomes current; the expansion order is that of one
    heap over all live entries. ``counters = [heap_count, expansions,
    pool_used, bucket, touched_count]``. Returns ``_FOUND``, ``_EXHAUSTED`` or
    ``_FULL``; after the last, grow ``heap``, ``pool`` and ``touched`` and call again.
    """
    moves, costs, masks = MOVES, MOVE_COSTS, MOVE_MASKS
    nx, ny, nz = shape
    sx = ny * nz
    sy = nz
    offsets, box = flat_offsets(sx, sy)
    cap = heap.shape[0]
    pool_cap = pool.shape[0]
    touched_cap = touched.shape[0]
    ring = _RING - 1
    gi, gj, gk = t // sx, (t // sy) % ny, t % nz
    count, expansions, used, bucket, marked = counters[0], counters[1], counters[2], counters[3], counters[4]
    status = _EXHAUSTED
    while True:
        if count == 0:
            step = 1
            while step < _RING and heads[_u((bucket + step) & ring)] < 0:
                step += 1
            if step == _RING:
                status = _EXHAUSTED
                break
            su = _u((bucket + step) & ring)
            if sizes[su] + 26 > cap:
                status = _FULL
                break
            bucket += step
            e = heads[su]
            while e >= 0:
                row = _u(e)
                f, h, nb = pool[row, 0], pool[row, 1], np.int64(pool[row, 2])
                v = _u(nb)
                if not state[v] & _CLOSED and g[v] + h == f:
                    _push(heap, count, f, h, nb)
                    count += 1
                e = links[row]
            heads[su] = -1
            sizes[su] = 0
            continue
        if count + 26 > cap or used + 26 > pool_cap or marked + 26 > touched_cap:
            status = _FULL
            break
        node = np.int64(heap[0, 2])
        count -= 1
        if count > 0:
            last = _u(count)
            _sift_down(heap, count, heap[last, 0], heap[last, 1], heap[last, 2])
        here = _u(node)
        if state[here] & _CLOSED:
            continue
        state[here] |= _CLOSED
        expansions += 1
        if node == t:
            status = _FOUND
            break
        ni = node // sx
        nj = (node // sy) % ny
        nk = node % nz
        free = free_box(blocked, node, ni, nj, nk, shape, box)
        gn = g[here]
        for m in range(26):
            mu = _u(m)
            if free & masks[mu] != masks[mu]:
                continue
            nb = node + offsets[mu]
            v = _u(nb)
            seen = state[v]
            if seen & _CLOSED:
                continue
            cand = gn + costs[mu]
            if seen & _SEEN:
                if cand >= g[v]:
                    continue
            else:
                touched[_u(marked)] = nb
                marked += 1
            state[v] = _SEEN | (m << _MOVE_SHIFT)
            g[v] = cand
            h = _octile(ni + moves[mu, 0], nj + moves[mu, 1], nk + moves[mu, 2], gi, gj, gk)
            f = cand + h
            later = np.int64((f - base) * _PER_WIDTH) - bucket
            if later <= 0:
                _push(heap, count, f, h, nb)
                count += 1
            else:
                row, su = _u(used), _u((bucket + later) & ring)
                pool[row, 0], pool[row, 1], pool[row, 2] = f, h, nb
                links[row] = heads[su]
                heads[su] = used
                sizes[su] += 1
                used += 1
    counters[0], counters[1], counters[2], counters[3], counters[4] = count, expansions, used, bucket, marked
    return status


@njit(cache=True, nogil=True)
def _clear(state, touched, marked):
    """Zero ``state`` at the first ``marked`` voxels of ``touched``."""
    for r in range(marked):
        state[touched[r]] = 0


@njit(cache=True)
def _trace(state, shape, t):
    """Voxel path from the start to flat voxel ``t`` following parent moves."""
    moves = MOVES
    nx, ny, nz = shape
    sx = ny * nz
    node = t
    steps = []
    while True:
        i = node // sx
        j = (node // nz) % ny
        k = node % nz
        steps.append((i, j, k))
        m = state[node] >> _MOVE_SHIFT
        if m == _NO_MOVE:
            break
        node -= moves[m, 0] * sx + moves[m, 1] * nz + moves[m, 2]
    path = np.empty((len(steps), 3), np.int64)
    for r in range(len(steps)):
        path[len(steps) - 1 - r, 0] = steps[r][0]
        path[len(steps) - 1 - r, 1] = steps[r][1]
        path[len(steps) - 1 - r, 2] = steps[r][2]
    return path


@dataclass(frozen=True)
class AStarResult:
    """Outcome of a grid A* search.

    Attributes
    ----------
    found : bool
        Whether the goal was reached.
    cost : float
        Path cost in voxel units (``inf`` when not found).
    path : ndarray of int64, shape (k, 3)
        Voxel indices from start to goal (empty when not found).
    expansions : int
        Nodes taken off the open list.
    """

    found: bool
    cost: float
    path: np.ndarray
    expansions: int

    @property
    def move_counts(self) -> tuple[int, int, int]:
        """Numbers of straight, face-diagonal and cube-diagonal moves on the path."""
        if len(self.path) < 2:
            return (0, 0, 0)
        kinds = np.abs(np.diff(self.path, axis=0)).sum(axis=1)
        return tuple(int(np.count_nonzero(kinds == n)) for n in (1, 2, 3))


class _Workspace(threading.local):
    """One thread's search arrays: ``state`` and ``g`` for the last grid shape
    searched (``state`` all zero between searches), and the open list's arrays."""

    shape: tuple[int, int, int] | None = None
    grid: tuple[np.ndarray, np.ndarray] | None = None
    open_list: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None = None


_WORKSPACE = _Workspace()


def _grid_arrays(shape: tuple[int, int, int]) -> tuple[np.ndarray, np.ndarray, bool]:
    """``(state, g, kept)`` for a grid of ``shape``.

    ``state`` (uint8, one entry per voxel) is all zero; ``g`` (float64) is not
    initialised. Both are kept for the thread when the grid has at most
    ``KEEP_VOXELS`` voxels (``kept``), and the caller then owes the thread a zero
    ``state`` again.
    """
    if _WORKSPACE.shape == shape:
        _WORKSPACE.shape = None
        return (*_WORKSPACE.grid, True)
    size = int(np.prod(shape))
    arrays = (np.zeros(size, np.uint8), np.empty(size))
    if size <= KEEP_VOXELS:
        _WORKSPACE.shape, _WORKSPACE.grid = None, arrays
        return (*arrays, True)
    return (*arrays, False)


def _open_list(capacity: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``(heap, pool, links, touched)`` of ``capacity`` rows (see :func:`_search`)."""
    return np.empty((capacity, 3)), np.empty((capacity, 3)), np.empty(capacity, np.int64), np.empty(capacity, np.int64)


def grid_ends(blocked: np.ndarray, start: np.ndarray, goal: np.ndarray) -> tuple[np.ndarray, list[tuple[int, int, int]]]:
    """``blocked`` as a C-ordered bool array and ``[start, goal]`` as voxel index tuples.

    Raises
    ------
    ValueError
        If ``start`` or ``goal`` is outside the grid or blocked.
    """
    blocked = np.ascontiguousarray(blocked, dtype=bool)
    ends = []
    for label, point in (("start", start), ("goal", goal)):
        p = tuple(int(v) for v in np.asarray(point, dtype=np.int64).reshape(3))
        if not all(0 <= v < n for v, n in zip(p, blocked.shape)) or blocked[p]:
            raise ValueError(f"{label} voxel {p} is outside the grid or blocked")
        ends.append(p)
    return blocked, ends


def astar(blocked: np.ndarray, start: np.ndarray, goal: np.ndarray, *, heap_capacity: int | None = None) -> AStarResult:
    """Shortest 26-connected voxel path without corner cutting.

    Memory is about 9 bytes per voxel (cost, and a byte of state and parent move), so
    Moving AI's largest maps (~9e7 voxels) need about 0.8 GB, plus about 60 bytes per
    voxel the search reaches; grids of up to ``KEEP_VOXELS`` voxels keep theirs for
    the thread's next search. ``blocked`` is read in place when it is a C-ordered
    bool array and copied otherwise.

    Parameters
    ----------
    blocked : ndarray of bool, shape (nx, ny, nz)
        Blocked voxels (an inflated occupancy for a robot with clearance).
    start, goal : array_like of int, shape (3,)
        Free voxel indices.
    heap_capacity : int, optional
        Initial open-list capacity, fresh arrays; it doubles as needed. By default
        the thread's kept open list (``OPEN_ROWS`` rows at first, kept as it grows).

    Returns
    -------
    AStarResult

    Raises
    ------
    ValueError
        If ``start`` or ``goal`` is outside the grid or blocked.
    """
    blocked, ends = grid_ends(blocked, start, goal)
    shape = blocked.shape
    keep = heap_capacity is None
    if keep and _WORKSPACE.open_list is None:
        _WORKSPACE.open_list = _open_list(OPEN_ROWS)
    heap, pool, links, touched = _WORKSPACE.open_list if keep else _open_list(max(32, int(heap_capacity)))
    state, g, kept = _grid_arrays(shape)
    counters = np.array([1, 0, 0, 0, 1], np.int64)
    try:
        sx, sy = shape[1] * shape[2], shape[2]
        s_flat, t_flat = (i * sx + j * sy + k for i, j, k in ends)
        heads, sizes = np.full(_RING, -1, np.int64), np.zeros(_RING, np.int64)
        h0 = float(_octile.py_func(*ends[0], *ends[1]))
        heap[0] = (h0, h0, s_flat)
        g[s_flat] = 0.0
        state[s_flat] = _SEEN | (_NO_MOVE << _MOVE_SHIFT)
        touched[0] = s_flat
        cells = blocked.reshape(-1).view(np.uint8)
        while True:
            status = _search(cells, state, shape, t_flat, g, h0, heap, pool, links, heads, sizes, touched, counters)
            if status != _FULL:
                break
            heap = np.concatenate([heap, np.empty_like(heap)])
            pool, links = np.concatenate([pool, np.empty_like(pool)]), np.concatenate([links, np.empty_like(links)])
            touched = np.concatenate([touched, np.empty_like(touched)])
            if keep:
                _WORKSPACE.open_list = (heap, pool, links, touched)
        expansions = int(counters[1])
        if status == _EXHAUSTED:
            return AStarResult(False, float("inf"), np.empty((0, 3), np.int64), expansions)
        return AStarResult(True, float(g[t_flat]), _trace(state, shape, t_flat), expansions)
    finally:
        if kept:
            _clear(state, touched, counters[4])
            _WORKSPACE.shape, _WORKSPACE.grid = shape, (state, g)
