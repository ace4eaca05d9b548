"""Struct-of-arrays search trees with a spatial hash, compiled.

Two trees share one set of arrays indexed ``[tree, node]`` (a unidirectional planner
uses tree 0 only). Positions are voxel coordinates, costs metres. A uniform spatial
hash with cells of ``cell`` voxels answers nearest and radius queries; pruned nodes
are marked dead and skipped, and :func:`rebuild_hash` drops them from the lists.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit


class Trees(NamedTuple):
    """The arrays of two trees, as the compiled kernels take them; see the module notes.

    Attributes
    ----------
    pos : ndarray of float64, shape (2, cap, 3)
    parent, first_child, next_sibling, next_in_cell : ndarray of int64, shape (2, cap)
    cost : ndarray of float64, shape (2, cap)
    alive : ndarray of bool, shape (2, cap)
    count : ndarray of int64, shape (2,)
        Nodes ever added to each tree (dead ones included).
    head : ndarray of int64, shape (2, n_cells)
        First node of each hash cell, -1 when empty.
    cells : ndarray of int64, shape (3,)
        Hash grid dimensions.
    cell : float
        Hash cell edge, voxels.

    Kernels unpack the whole tuple on entry (``pos, par, first, sib, nxt, cst, alive,
    count, head, cells, _ = T``): numba compiles their loops faster that way than
    with attribute access inside them.
    """

    pos: np.ndarray
    parent: np.ndarray
    first_child: np.ndarray
    next_sibling: np.ndarray
    next_in_cell: np.ndarray
    cost: np.ndarray
    alive: np.ndarray
    count: np.ndarray
    head: np.ndarray
    cells: np.ndarray
    cell: float

    def edges(self, t: int) -> np.ndarray:
        """Edges (m, 2, 3) from parent to child of the live nodes of tree ``t``, in voxel units."""
        n = int(self.count[t])
        child = np.flatnonzero(self.alive[t, :n] & (self.parent[t, :n] >= 0))
        return np.stack([self.pos[t, self.parent[t, child]], self.pos[t, child]], axis=1)

    @classmethod
    def empty(cls, capacity: int, shape: tuple[int, int, int], cell: float) -> Trees:
        """Two empty trees for ``capacity`` nodes each over a grid of ``shape`` voxels."""
        cells = np.maximum(1, np.ceil(np.array(shape) / cell).astype(np.int64) + 1)
        minus = lambda: np.full((2, capacity), -1, np.int64)
        return cls(
            pos=np.zeros((2, capacity, 3)),
            parent=minus(),
            first_child=minus(),
            next_sibling=minus(),
            next_in_cell=minus(),
            cost=np.full((2, capacity), np.inf),
            alive=np.zeros((2, capacity), np.bool_),
            count=np.zeros(2, np.int64),
            head=np.full((2, int(np.prod(cells))), -1, np.int64),
            cells=cells,
            cell=float(cell),
        )

    @property
    def capacity(self) -> int:
        return self.pos.shape[1]

    def grown(self) -> Trees:
        """A copy with twice the capacity (hash lists carried over unchanged)."""
        cap = self.capacity
        def pad(a, fill):
            out = np.full((2, 2 * cap) + a.shape[2:], fill, a.dtype)
            out[:, :cap] = a
            return out
        return Trees(
            pad(self.pos, 0.0), pad(self.parent, -1), pad(self.first_child, -1), pad(self.next_sibling, -1),
            pad(self.next_in_cell, -1), pad(self.cost, np.inf), pad(self.alive, False), self.count.copy(),
            self.head.copy(), self.cells, self.cell,
        )

    def rehashed(self, cell: float, shape: tuple[int, int, int]) -> Trees:
        """The same trees indexed by a hash with cells of ``cell`` voxels."""
        cells = np.maximum(1, np.ceil(np.array(shape) / cell).astype(np.int64) + 1)
        trees = Trees(self.pos, self.parent, self.first_child, self.next_sibling, self.next_in_cell, self.cost,
                      self.alive, self.count, np.full((2, int(np.prod(cells))), -1, np.int64), cells, float(cell))
        for t in range(2):
            rebuild_hash(trees, t, trees.cell)
        return trees


@njit(cache=True, inline="always")
def cell_of(p, cell, cells):
    """Flat hash cell of point ``p`` (clamped to the hash grid)."""
    i = min(max(int(p[0] / cell), 0), cells[0] - 1)
    j = min(max(int(p[1] / cell), 0), cells[1] - 1)
    k = min(max(int(p[2] / cell), 0), cells[2] - 1)
    return (i * cells[1] + j) * cells[2] + k


@njit(cache=True)
def add_node(T, t, p, parent, cost, cell):
    """Append a node to tree ``t`` under ``parent`` (-1 for a root); return its index."""
    pos, par, first, sib, nxt, cst, alive, count, head, cells, _ = T
    n = count[t]
    count[t] += 1
    pos[t, n, 0], pos[t, n, 1], pos[t, n, 2] = p[0], p[1], p[2]
    par[t, n] = parent
    cst[t, n] = cost
    alive[t, n] = True
    first[t, n] = -1
    if parent >= 0:
        sib[t, n] = first[t, parent]
        first[t, parent] = n
    c = cell_of(p, cell, cells)
    nxt[t, n] = head[t, c]
    head[t, c] = n
    return n


@njit(cache=True)
def rebuild_hash(T, t, cell):
    """Relink tree ``t``'s hash lists over its live nodes only."""
    pos, par, first, sib, nxt, cst, alive, count, head, cells, _ = T
    head[t, :] = -1
    for n in range(count[t]):
        if alive[t, n]:
            c = cell_of(pos[t, n], cell, cells)
            nxt[t, n] = head[t, c]
            head[t, c] = n


@njit(cache=True)
def _dist2(pos, t, n, p):
    dx = pos[t, n, 0] - p[0]
    dy = pos[t, n, 1] - p[1]
    dz = pos[t, n, 2] - p[2]
    return dx * dx + dy * dy + dz * dz


@njit(cache=True)
def _scan_cell(T, t, p, c, best, best_d2):
    """The nearer of ``best`` (at squared distance ``best_d2``) and tree ``t``'s live nodes in hash cell ``c``
    (ties to the smaller index)."""
    pos, par, first, sib, nxt, cst, alive, count, head, cells, _ = T
    n = head[t, c]
    while n >= 0:
        if alive[t, n]:
            d2 = _dist2(pos, t, n, p)
            if d2 < best_d2 or (d2 == best_d2 and n < best):
                best_d2 = d2
                best = n
        n = nxt[t, n]
    return best, best_d2


@njit(cache=True, inline="always")
def _cell_gap2(u, i, cell, n):
    """Squared distance from coordinate ``u`` to the span of hash cell ``i`` of ``n`` on one axis (the end cells
    unbounded outwards, since positions beyond the grid are clamped into them)."""
    lo = -np.inf if i == 0 else i * cell
    hi = np.inf if i == n - 1 else (i + 1) * cell
    g = max(lo - u, max(u - hi, 0.0))
    return g * g


@njit(cache=True, inline="always")
def _beyond(gap2, best_d2):
    """Whether a cell at squared distance ``gap2`` holds no node as near as ``best_d2``: a margin of 1e-9, relative and
    absolute (voxels^2), covers a node that rounding put in the cell beside its own."""
    return gap2 > best_d2 * (1.0 + 1e-9) + 1e-9


@njit(cache=True)
def _gap(u, lo, hi, cell, cells):
    """Distance from coordinate ``u`` to the unscanned cells beyond ``lo..hi`` on one axis (inf when none)."""
    g = np.inf
    if lo > 0:
        g = u - lo * cell
    if hi < cells - 1:
        g = min(g, (hi + 1) * cell - u)
    return g


@njit(cache=True)
def nearest(T, t, p, cell, live):
    """Index of tree ``t``'s live node nearest to ``p`` (ties to the smaller index).

    Shell search: the hash cells at Chebyshev distance ``r`` from ``p``'s cell, ring
    after ring (only the ring's faces are enumerated), until the best node is no
    farther than the cells not yet scanned; a linear scan once the rings have
    visited more cells than four per live node. A cell farther from ``p`` than the
    best node so far is not walked (:func:`_beyond`): none of its nodes can be
    nearer or tie.
    """
    pos, par, first, sib, nxt, cst, alive, count, head, cells, _ = T
    n0, n1, n2 = cells[0], cells[1], cells[2]
    ci = min(max(int(p[0] / cell), 0), n0 - 1)
    cj = min(max(int(p[1] / cell), 0), n1 - 1)
    ck = min(max(int(p[2] / cell), 0), n2 - 1)
    best = -1
    best_d2 = np.inf
    visited = 0
    limit = max(n0, max(n1, n2))
    for r in range(limit + 1):
        for i in range(max(ci - r, 0), min(ci + r, n0 - 1) + 1):
            face_i = i == ci - r or i == ci + r
            gi = _cell_gap2(p[0], i, cell, n0)
            for j in range(max(cj - r, 0), min(cj + r, n1 - 1) + 1):
                gj = gi + _cell_gap2(p[1], j, cell, n1)
                row = (i * n1 + j) * n2
                if face_i or j == cj - r or j == cj + r:
                    for k in range(max(ck - r, 0), min(ck + r, n2 - 1) + 1):
                        visited += 1
                        if head[t, row + k] >= 0 and not _beyond(gj + _cell_gap2(p[2], k, cell, n2), best_d2):
                            best, best_d2 = _scan_cell(T, t, p, row + k, best, best_d2)
                else:
                    if ck - r >= 0:
                        visited += 1
                        if head[t, row + ck - r] >= 0 and not _beyond(gj + _cell_gap2(p[2], ck - r, cell, n2), best_d2):
                            best, best_d2 = _scan_cell(T, t, p, row + ck - r, best, best_d2)
                    if r > 0 and ck + r < n2:
                        visited += 1
                        if head[t, row + ck + r] >= 0 and not _beyond(gj + _cell_gap2(p[2], ck + r, cell, n2), best_d2):
                            best, best_d2 = _scan_cell(T, t, p, row + ck + r, best, best_d2)
        if best >= 0:
            gap = min(_gap(p[0], ci - r, ci + r, cell, n0),
                      min(_gap(p[1], cj - r, cj + r, cell, n1), _gap(p[2], ck - r, ck + r, cell, n2)))
            if best_d2 < gap * gap:  # strictly: a node as near beyond the ring may have a smaller index
                return best
        if visited > 4 * live:
            break
    for n in range(count[t]):
        if alive[t, n]:
            d2 = _dist2(pos, t, n, p)
            if d2 < best_d2 or (d2 == best_d2 and n < best):
                best_d2 = d2
                best = n
    return best


@njit(cache=True)
def near(T, t, p, radius, cell, out):
    """Write the live nodes of tree ``t`` within ``radius`` of ``p`` into ``out``; return their count."""
    pos, par, first, sib, nxt, cst, alive, count, head, cells, _ = T
    lo_i = min(max(int((p[0] - radius) / cell), 0), cells[0] - 1)
    hi_i = min(max(int((p[0] + radius) / cell), 0), cells[0] - 1)
    lo_j = min(max(int((p[1] - radius) / cell), 0), cells[1] - 1)
    hi_j = min(max(int((p[1] + radius) / cell), 0), cells[1] - 1)
    lo_k = min(max(int((p[2] - radius) / cell), 0), cells[2] - 1)
    hi_k = min(max(int((p[2] + radius) / cell), 0), cells[2] - 1)
    r2 = radius * radius
    m = 0
    for i in range(lo_i, hi_i + 1):
        for j in range(lo_j, hi_j + 1):
            for k in range(lo_k, hi_k + 1):
                n = head[t, (i * cells[1] + j) * cells[2] + k]
                while n >= 0:
                    if alive[t, n] and _dist2(pos, t, n, p) <= r2 and m < out.shape[0]:
                        out[m] = n
                        m += 1
                    n = nxt[t, n]
    return m


@njit(cache=True)
def detach(T, t, n):
    """Unlink node ``n`` from its parent's child list."""
    pos, par, first, sib, nxt, cst, alive, count, head, cells, _ = T
    p = par[t, n]
    if p < 0:
        return
    c = first[t, p]
    if c == n:
        first[t, p] = sib[t, n]
        return
    while c >= 0:
        if sib[t, c] == n:
            sib[t, c] = sib[t, n]
            return
        c = sib[t, c]


@njit(cache=True)
def attach(T, t, n, parent):
    """Make ``parent`` the parent of node ``n`` (which must be detached)."""
    pos, par, first, sib, nxt, cst, alive, count, head, cells, _ = T
    par[t, n] = parent
    sib[t, n] = first[t, parent]
    first[t, parent] = n
