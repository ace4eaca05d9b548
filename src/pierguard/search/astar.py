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
from typing import NamedTuple

import numpy as np
from numba import njit

from pierguard.search.moves import MOVE_COSTS, MOVE_MASKS, MOVES, SQRT2, SQRT3, flat_offsets, free_box, grid_ends
from pierguard.search.open_list import pop, push, uindex

__all__ = ["COUNTERS", "MOVES", "MOVE_COSTS", "MOVE_MASKS", "AStarResult", "SearchArrays", "astar", "flat_offsets",
           "free_box", "grid_ends"]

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


_u = uindex

_CLOSED = np.uint8(1)
_SEEN = np.uint8(2)
_MOVE_SHIFT = 2
_NO_MOVE = 31
_WIDTH = 0.0625
_PER_WIDTH = 1.0 / _WIDTH
_RING = 1 << int(np.ceil(np.log2(2 * SQRT3 * _PER_WIDTH + 2)))
_FOUND, _EXHAUSTED, _FULL, _RUNNING = 0, 1, 2, 3

COUNTERS = np.dtype([
    ("open", np.int64),  # entries on the heap (the current bucket)
    ("expansions", np.int64),  # voxels closed
    ("pool_used", np.int64),  # rows of the pool handed out
    ("bucket", np.int64),  # the current bucket, counted from ``base``
    ("touched", np.int64),  # voxels listed in ``touched``
], align=True)
"""The running counts of a resumable search (one record, kept between calls)."""


class SearchArrays(NamedTuple):
    """The arrays one search reads and writes (see :func:`_search`).

    Attributes
    ----------
    state : ndarray of uint8, shape (nx * ny * nz,)
        ``_CLOSED`` and ``_SEEN`` bits and the move that reached each voxel.
    g : ndarray of float64, shape (nx * ny * nz,)
        Cost from the start (meaningful where ``_SEEN`` is set).
    heap, pool : ndarray of float64, shape (rows, 3)
        The current bucket's binary heap and the later buckets' rows, ``(f, h, node)``.
    links : ndarray of int64, shape (rows,)
        Next pool row of the same bucket, -1 at the end.
    heads, sizes : ndarray of int64, shape (_RING,)
        First pool row (-1 when empty) and row count of each ring slot.
    touched : ndarray of int64, shape (rows,)
        Flat voxels the search marked.
    """

    state: np.ndarray
    g: np.ndarray
    heap: np.ndarray
    pool: np.ndarray
    links: np.ndarray
    heads: np.ndarray
    sizes: np.ndarray
    touched: np.ndarray


@njit(cache=True, inline="always")
def _next_bucket(arrays, bucket):
    """Move the live entries of the next non-empty ring bucket onto the empty heap.

    Returns ``(status, count, bucket)``: ``_RUNNING`` with the heap's new count and
    bucket, or ``_EXHAUSTED`` (no bucket left) or ``_FULL`` (the heap too small).
    """
    state, g, heap, pool, links, heads, sizes, touched = arrays
    ring = _RING - 1
    step = 1
    while step < _RING and heads[_u((bucket + step) & ring)] < 0:
        step += 1
    if step == _RING:
        return _EXHAUSTED, 0, bucket
    su = _u((bucket + step) & ring)
    if sizes[su] + 26 > heap.shape[0]:
        return _FULL, 0, bucket
    bucket += step
    count = 0
    e = heads[su]
    while e >= 0:
        row = _u(e)
        f, h, nb = pool[row, 0], pool[row, 1], np.int64(pool[row, 2])
        v = _u(nb)
        if not state[v] & _CLOSED and g[v] + h == f:
            push(heap, count, f, h, nb)
            count += 1
        e = links[row]
    heads[su] = -1
    sizes[su] = 0
    return _RUNNING, count, bucket


@njit(cache=True, inline="always")
def _expand(blocked, arrays, shape, steps, node, goal, base, bucket, count, used, marked):
    """Relax the 26 moves out of ``node``; return the new ``(count, used, marked)``.

    Flat arguments: inlined into the search loop, whose running counts stay scalars.
    """
    state, g, heap, pool, links, heads, sizes, touched = arrays
    offsets, box = steps
    nx, ny, nz = shape
    sx, sy = ny * nz, nz
    ni, nj, nk = node // sx, (node // sy) % ny, node % nz
    free = free_box(blocked, node, ni, nj, nk, shape, box)
    gn = g[_u(node)]
    for m in range(26):
        mu = _u(m)
        if free & MOVE_MASKS[mu] != MOVE_MASKS[mu]:
            continue
        nb = node + offsets[mu]
        v = _u(nb)
        seen = state[v]
        if seen & _CLOSED:
            continue
        cand = gn + MOVE_COSTS[mu]
        if seen & _SEEN:
            if cand >= g[v]:
                continue
        else:
            touched[_u(marked)] = nb
            marked += 1
        state[v] = _SEEN | (m << _MOVE_SHIFT)
        g[v] = cand
        h = _octile(ni + MOVES[mu, 0], nj + MOVES[mu, 1], nk + MOVES[mu, 2], goal[0], goal[1], goal[2])
        f = cand + h
        later = np.int64((f - base) * _PER_WIDTH) - bucket
        if later <= 0:
            push(heap, count, f, h, nb)
            count += 1
        else:
            row, su = _u(used), _u((bucket + later) & (_RING - 1))
            pool[row, 0], pool[row, 1], pool[row, 2] = f, h, nb
            links[row] = heads[su]
            heads[su] = used
            sizes[su] += 1
            used += 1
    return count, used, marked


@njit(cache=True, nogil=True)
def _search(blocked, shape, t, base, arrays, counters):
    """Resumable A* from the voxel on the heap to voxel ``t``, over a grid flattened in C order.

    ``blocked`` (uint8, 0 or 1) is the map; ``arrays`` a :class:`SearchArrays`.
    ``state`` holds per voxel the ``_CLOSED`` and ``_SEEN`` bits and, above
    ``_MOVE_SHIFT``, the index of the move that reached it (``_NO_MOVE`` for the
    start); it is zero where the search has not been, and every voxel the search
    marks is listed in ``touched``, so the caller can clear exactly those. ``g`` is
    meaningful only where ``_SEEN`` is set, so it needs no initialisation.

    The open list is a ring of ``_RING`` buckets of ``f`` (bucket ``b`` holds
    ``base + b * _WIDTH <= f < base + (b + 1) * _WIDTH``). The current bucket is the
    binary heap ``heap`` of rows ``(f, h, node)``; later ones are linked lists of rows
    of ``pool`` (``links`` the next row, ``heads`` / ``sizes`` per ring slot). The
    heuristic is consistent, so a child's ``f`` lies within ``2 sqrt(3)`` of its
    parent's and the ring never wraps onto a live bucket. Superseded entries stay
    (lazy deletion): a voxel's live entry (``f == g + h``) orders before its stale
    ones, so a stale one surfaces after the voxel is closed and is dropped, or is
    dropped as its bucket becomes current; the expansion order is that of one
    heap over all live entries. ``counters`` is an array of one :data:`COUNTERS`
    record. Returns ``_FOUND``, ``_EXHAUSTED`` or ``_FULL``; after the last, grow
    ``heap``, ``pool`` and ``touched`` and call again.
    """
    state, g, heap, pool, links, heads, sizes, touched = arrays
    nx, ny, nz = shape
    steps = flat_offsets(ny * nz, nz)
    goal = (t // (ny * nz), (t // nz) % ny, t % nz)
    c = counters[0]
    count, expansions, used, bucket, marked = c.open, c.expansions, c.pool_used, c.bucket, c.touched
    status = _RUNNING
    while status == _RUNNING:
        if count == 0:
            status, count, bucket = _next_bucket(arrays, bucket)
            continue
        if count + 26 > heap.shape[0] or used + 26 > pool.shape[0] or marked + 26 > touched.shape[0]:
            status = _FULL
            break
        node, count = pop(heap, count)
        here = _u(node)
        if state[here] & _CLOSED:
            continue
        state[here] |= _CLOSED
        expansions += 1
        if node == t:
            status = _FOUND
            break
        count, used, marked = _expand(blocked, arrays, shape, steps, node, goal, base, bucket, count, used, marked)
    c.open, c.expansions, c.pool_used, c.bucket, c.touched = count, expansions, used, bucket, marked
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
    counters = np.zeros(1, COUNTERS)
    counters[0]["open"], counters[0]["touched"] = 1, 1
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
            arrays = SearchArrays(state, g, heap, pool, links, heads, sizes, touched)
            status = _search(cells, shape, t_flat, h0, arrays, counters)
            if status != _FULL:
                break
            heap, pool, links, touched = (np.concatenate([a, np.empty_like(a)]) for a in (heap, pool, links, touched))
            if keep:
                _WORKSPACE.open_list = (heap, pool, links, touched)
        expansions = int(counters[0]["expansions"])
        if status == _EXHAUSTED:
            return AStarResult(False, float("inf"), np.empty((0, 3), np.int64), expansions)
        return AStarResult(True, float(g[t_flat]), _trace(state, shape, t_flat), expansions)
    finally:
        if kept:
            _clear(state, touched, counters[0]["touched"])
            _WORKSPACE.shape, _WORKSPACE.grid = shape, (state, g)
