"""Grid A* on voxels (Hart, Nilsson & Raphael, 1968).

The graph is 26-connected with move costs 1, sqrt(2) and sqrt(3) voxels. A move is
allowed only if every voxel of its bounding box is free (no corner cutting), the rule
of the Moving AI voxel benchmarks; under the contact rule of
:mod:`pierguard.collision.traversal` this is exactly "the straight segment between
the two voxel centres is free". The heuristic is the 3-D octile distance, which is
consistent, so the first expansion of the goal is optimal. Ties in ``f`` go to the
smaller ``h`` (the deeper node), then to the smaller flat voxel index.
"""

from __future__ import annotations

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


_BLOCKED = np.uint8(1)
_CLOSED = np.uint8(2)
_SEEN = np.uint8(4)
_FOUND, _EXHAUSTED, _HEAP_FULL = 0, 1, 2


@njit(cache=True, inline="always")
def _shift(heap, where, dst, src):
    """Copy heap slot ``src`` into slot ``dst`` and record the entry's new slot."""
    heap[dst, 0], heap[dst, 1], heap[dst, 2] = heap[src, 0], heap[src, 1], heap[src, 2]
    where[np.int64(heap[dst, 2])] = dst


@njit(cache=True, inline="always")
def _place(heap, where, i, f, h, node):
    """Write entry ``(f, h, node)`` into heap slot ``i``."""
    heap[i, 0], heap[i, 1], heap[i, 2] = f, h, node
    where[node] = i


@njit(cache=True, inline="always")
def _sift_up(heap, where, i, f, h, node):
    """Move entry ``(f, h, node)`` up from slot ``i`` of the binary heap."""
    while i > 0:
        up = (i - 1) >> 1
        if not _before(f, h, node, heap[up, 0], heap[up, 1], heap[up, 2]):
            break
        _shift(heap, where, i, up)
        i = up
    _place(heap, where, i, f, h, node)


@njit(cache=True, inline="always")
def _sift_down(heap, where, count, f, h, node):
    """Place entry ``(f, h, node)`` from the root down a heap of ``count`` entries."""
    i = 0
    while True:
        child = 2 * i + 1
        if child >= count:
            break
        if child + 1 < count and _before(
            heap[child + 1, 0], heap[child + 1, 1], heap[child + 1, 2], heap[child, 0], heap[child, 1], heap[child, 2]
        ):
            child += 1
        if not _before(heap[child, 0], heap[child, 1], heap[child, 2], f, h, node):
            break
        _shift(heap, where, i, child)
        i = child
    _place(heap, where, i, f, h, node)


@njit(cache=True, nogil=True)
def _search(state, shape, goal, moves, costs, masks, g, parent, where, heap, counters):
    """Resumable A* over a padded grid flattened in C order.

    ``state`` holds ``_BLOCKED``, ``_CLOSED`` and ``_SEEN`` bits per voxel; ``g``,
    ``parent`` (move index) and ``where`` (heap slot) are per voxel and meaningful only
    where ``_SEEN`` is set, so they need no initialisation. A seen voxel that is not
    closed is in the indexed binary heap ``heap``, whose rows are ``(f, h, node)``;
    ``counters = [heap_count, expansions]``. Returns ``_FOUND``, ``_EXHAUSTED`` or
    ``_HEAP_FULL``; after the last, grow ``heap`` and call again.
    """
    nx, ny, nz = shape
    sx = ny * nz
    sy = nz
    offsets = np.empty(26, np.int64)
    for m in range(26):
        offsets[m] = moves[m, 0] * sx + moves[m, 1] * sy + moves[m, 2]
    box = np.empty(27, np.int64)
    for a in range(3):
        for b in range(3):
            for c in range(3):
                box[a * 9 + b * 3 + c] = (a - 1) * sx + (b - 1) * sy + (c - 1)
    cap = heap.shape[0]
    gi, gj, gk = goal[0], goal[1], goal[2]
    t = gi * sx + gj * sy + gk
    count = counters[0]
    expansions = counters[1]
    status = _EXHAUSTED
    while count > 0:
        if count + 26 > cap:
            status = _HEAP_FULL
            break
        node = np.int64(heap[0, 2])
        count -= 1
        if count > 0:
            _sift_down(heap, where, count, heap[count, 0], heap[count, 1], np.int64(heap[count, 2]))
        state[node] |= _CLOSED
        expansions += 1
        if node == t:
            status = _FOUND
            break
        free = 0
        for b in range(27):
            if not state[node + box[b]] & _BLOCKED:
                free |= 1 << b
        ni = node // sx
        nj = (node // sy) % ny
        nk = node % nz
        gn = g[node]
        for m in range(26):
            if free & masks[m] != masks[m]:
                continue
            nb = node + offsets[m]
            seen = state[nb]
            if seen & _CLOSED:
                continue
            cand = gn + costs[m]
            if seen & _SEEN:
                if cand >= g[nb]:
                    continue
                slot = np.int64(where[nb])
            else:
                state[nb] = seen | _SEEN
                slot = count
                count += 1
            g[nb] = cand
            parent[nb] = m
            h = _octile(ni + moves[m, 0], nj + moves[m, 1], nk + moves[m, 2], gi, gj, gk)
            _sift_up(heap, where, slot, cand + h, h, nb)
    counters[0] = count
    counters[1] = expansions
    return status


@njit(cache=True)
def _trace(parent, goal, moves, shape):
    """Voxel path (padded indices) from the start to ``goal`` following parent moves."""
    nx, ny, nz = shape
    sx = ny * nz
    node = goal[0] * sx + goal[1] * nz + goal[2]
    steps = []
    while True:
        i = node // sx
        j = (node // nz) % ny
        k = node % nz
        steps.append((i, j, k))
        m = parent[node]
        if m < 0:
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


def astar(blocked: np.ndarray, start: np.ndarray, goal: np.ndarray, *, heap_capacity: int = 1 << 16) -> AStarResult:
    """Shortest 26-connected voxel path without corner cutting.

    Memory is about 14 bytes per voxel (cost, parent move, heap slot and state), so
    Moving AI's largest maps (~9e7 voxels) need about 1.3 GB.

    Parameters
    ----------
    blocked : ndarray of bool, shape (nx, ny, nz)
        Blocked voxels (an inflated occupancy for a robot with clearance).
    start, goal : array_like of int, shape (3,)
        Free voxel indices.
    heap_capacity : int
        Initial open-list capacity; it doubles as needed.

    Returns
    -------
    AStarResult

    Raises
    ------
    ValueError
        If ``start`` or ``goal`` is outside the grid or blocked.
    """
    blocked = np.asarray(blocked, dtype=bool)
    ends = []
    for label, point in (("start", start), ("goal", goal)):
        p = np.asarray(point, dtype=np.int64).reshape(3)
        if np.any(p < 0) or np.any(p >= np.array(blocked.shape)) or blocked[tuple(p)]:
            raise ValueError(f"{label} voxel {tuple(int(v) for v in p)} is outside the grid or blocked")
        ends.append(p + 1)
    state = np.pad(blocked, 1, constant_values=True).view(np.uint8).ravel()
    shape = tuple(n + 2 for n in blocked.shape)
    sx, sy = shape[1] * shape[2], shape[2]
    s_flat = int(ends[0] @ (sx, sy, 1))
    g = np.empty(state.size)
    parent = np.empty(state.size, np.int8)
    where = np.empty(state.size, np.int64 if state.size >= 2**31 else np.int32)
    heap = np.empty((max(32, int(heap_capacity)), 3))
    h0 = float(_octile(*ends[0], *ends[1]))
    heap[0] = (h0, h0, s_flat)
    g[s_flat], parent[s_flat], where[s_flat] = 0.0, -1, 0
    state[s_flat] |= _SEEN
    counters = np.array([1, 0], np.int64)
    while True:
        status = _search(state, shape, ends[1], MOVES, MOVE_COSTS, MOVE_MASKS, g, parent, where, heap, counters)
        if status != _HEAP_FULL:
            break
        heap = np.concatenate([heap, np.empty_like(heap)])
    expansions = int(counters[1])
    if status == _EXHAUSTED:
        return AStarResult(False, float("inf"), np.empty((0, 3), np.int64), expansions)
    goal_flat = int(ends[1] @ (sx, sy, 1))
    path = _trace(parent, ends[1], MOVES, shape) - 1
    return AStarResult(True, float(g[goal_flat]), path, expansions)
