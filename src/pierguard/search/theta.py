"""Any-angle grid search: Lazy Theta* on voxels (Nash, Koenig & Tovey, AAAI 2010).

The graph is :mod:`pierguard.search.astar`'s (26-connected, no corner cutting), but a
voxel's parent may be any voxel it sees: the straight segment between their centres
is free under :func:`pierguard.collision.traversal.segment_free`. Costs are Euclidean
lengths between voxel centres and the heuristic the Euclidean distance to the goal,
so the path is not bound to the grid's 26 directions. That matters for the homotopy
class: 26-connected lengths overestimate a straight line by up to 13 % (and by
different amounts in different directions), so they can rank two ways around an
obstacle the other way round from their true lengths; a path of straight segments
between voxel centres is measured as what it is.

Lazy Theta* assumes a child sees its parent's parent and checks the line of sight
only when the child is expanded, repairing it from its closed neighbours when the
check fails. Ties in ``f`` go to the smaller flat voxel index.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from pierguard.collision.traversal import record_capacity, segment_free, walk
from pierguard.search.moves import MOVE_MASKS, flat_offsets, free_box, grid_ends

_SEEN = np.uint8(1)
_CLOSED = np.uint8(2)
_NO_PARENT = -1


@njit(cache=True, inline="always")
def _centre_distance(a, b, sx, sy, nz, ny):
    """Euclidean distance between the centres of flat voxels ``a`` and ``b``."""
    d0 = a // sx - b // sx
    d1 = (a // sy) % ny - (b // sy) % ny
    d2 = a % nz - b % nz
    return np.sqrt(np.float64(d0 * d0 + d1 * d1 + d2 * d2))


@njit(cache=True, inline="always")
def _sees(occ, a, b, sx, sy, nz, ny, p, q):
    """Whether flat voxels ``a`` and ``b`` see each other (``p``, ``q``: scratch (3,)); flat strides and sizes, as
    the search loop it is inlined into holds them."""
    p[0], p[1], p[2] = a // sx + 0.5, (a // sy) % ny + 0.5, a % nz + 0.5
    q[0], q[1], q[2] = b // sx + 0.5, (b // sy) % ny + 0.5, b % nz + 0.5
    return segment_free(occ, p, q)


@njit(cache=True, inline="always")
def _heap_push(keys, nodes, count, f, node):
    """Insert ``(f, node)`` into the binary heap of ``count`` entries (ordered by ``f``, then ``node``)."""
    i = count
    while i > 0:
        up = (i - 1) >> 1
        if keys[up] < f or (keys[up] == f and nodes[up] < node):
            break
        keys[i], nodes[i] = keys[up], nodes[up]
        i = up
    keys[i], nodes[i] = f, node


@njit(cache=True, inline="always")
def _heap_pop(keys, nodes, count):
    """Remove the root of a heap of ``count`` entries; returns its node."""
    top = nodes[0]
    count -= 1
    f, node = keys[count], nodes[count]
    i = 0
    while True:
        child = 2 * i + 1
        if child >= count:
            break
        if child + 1 < count and (keys[child + 1] < keys[child]
                                  or (keys[child + 1] == keys[child] and nodes[child + 1] < nodes[child])):
            child += 1
        if f < keys[child] or (f == keys[child] and node < nodes[child]):
            break
        keys[i], nodes[i] = keys[child], nodes[child]
        i = child
    keys[i], nodes[i] = f, node
    return top


@njit(cache=True)
def _lazy_theta(occ, start, goal):
    """Lazy Theta* from flat voxel ``start`` to ``goal`` of ``occ`` (nx, ny, nz) bool.

    Returns ``(parent, g, expansions, found)``: ``parent`` (nx * ny * nz,) int64 holds
    each reached voxel's parent (the start its own), ``g`` the costs in voxels.
    """
    nx, ny, nz = occ.shape
    sx, sy = ny * nz, nz
    size = nx * sx
    blocked = occ.reshape(-1).view(np.uint8)
    state = np.zeros(size, np.uint8)
    parent = np.full(size, _NO_PARENT, np.int64)
    g = np.empty(size)
    offsets, box = flat_offsets(sx, sy)
    p, q = np.empty(3), np.empty(3)
    keys, nodes = np.empty(1024), np.empty(1024, np.int64)
    g[start], parent[start], state[start] = 0.0, start, _SEEN
    keys[0], nodes[0] = _centre_distance(start, goal, sx, sy, nz, ny), start
    count, expansions = 1, 0
    while count > 0:
        node = _heap_pop(keys, nodes, count)
        count -= 1
        if state[node] & _CLOSED:
            continue
        i, j, k = node // sx, (node // sy) % ny, node % nz
        free = free_box(blocked, node, i, j, k, (nx, ny, nz), box)
        up = parent[node]
        if up != node and not _sees(occ, up, node, sx, sy, nz, ny, p, q):
            best, best_cost = _NO_PARENT, np.inf
            for m in range(26):
                if free & MOVE_MASKS[m] != MOVE_MASKS[m]:
                    continue
                nb = node + offsets[m]
                if state[nb] & _CLOSED:
                    cost = g[nb] + _centre_distance(nb, node, sx, sy, nz, ny)
                    if cost < best_cost:
                        best, best_cost = nb, cost
            parent[node], g[node] = best, best_cost
            up = best
        state[node] |= _CLOSED
        expansions += 1
        if node == goal:
            return parent, g, expansions, True
        for m in range(26):
            if free & MOVE_MASKS[m] != MOVE_MASKS[m]:
                continue
            nb = node + offsets[m]
            if state[nb] & _CLOSED:
                continue
            cand = g[up] + _centre_distance(up, nb, sx, sy, nz, ny)
            if state[nb] & _SEEN and cand >= g[nb]:
                continue
            state[nb] |= _SEEN
            g[nb], parent[nb] = cand, up
            if count == keys.shape[0]:
                keys, nodes = np.concatenate((keys, np.empty_like(keys))), np.concatenate((nodes, np.empty_like(nodes)))
            _heap_push(keys, nodes, count, cand + _centre_distance(nb, goal, sx, sy, nz, ny), nb)
            count += 1
    return parent, g, expansions, False


@dataclass(frozen=True)
class ThetaResult:
    """Outcome of an any-angle search.

    Attributes
    ----------
    found : bool
        Whether the goal was reached.
    cost : float
        Path length in voxels between voxel centres (``inf`` when not found).
    vertices : ndarray of int64, shape (k, 3)
        The path's corner voxels from start to goal; consecutive ones see each other.
    expansions : int
        Voxels expanded.
    """

    found: bool
    cost: float
    vertices: np.ndarray
    expansions: int

    def voxels(self, blocked: np.ndarray) -> np.ndarray:
        """The voxels (m, 3) the path's segments touch under the contact rule, each once: the start
        first, the goal last, the others in the order the path first reaches them."""
        if len(self.vertices) < 2:
            return self.vertices.copy()
        centres = self.vertices + 0.5
        rows = []
        for a, b in zip(centres[:-1], centres[1:]):
            out = np.empty((record_capacity(a, b), 3), np.int64)
            n, _ = walk(blocked, a, b, out)
            rows.append(out[:n])
        cells = np.concatenate(rows)
        flat = np.ravel_multi_index(tuple(cells.T), blocked.shape)
        ends = np.ravel_multi_index(tuple(self.vertices[[0, -1]].T), blocked.shape)
        _, first = np.unique(flat, return_index=True)
        order = np.sort(first)
        order = order[~np.isin(flat[order], ends)]
        return np.vstack([self.vertices[:1], cells[order], self.vertices[-1:]])


def lazy_theta(blocked: np.ndarray, start: np.ndarray, goal: np.ndarray) -> ThetaResult:
    """Any-angle voxel path between two free voxels (Lazy Theta*).

    Parameters
    ----------
    blocked : ndarray of bool, shape (nx, ny, nz)
        Blocked voxels (an inflated occupancy for a robot with clearance).
    start, goal : array_like of int, shape (3,)
        Free voxel indices.

    Returns
    -------
    ThetaResult

    Raises
    ------
    ValueError
        If ``start`` or ``goal`` is outside the grid or blocked.
    """
    blocked, ends = grid_ends(blocked, start, goal)
    shape = blocked.shape
    flat = [int(np.ravel_multi_index(p, shape)) for p in ends]
    parent, g, expansions, found = _lazy_theta(blocked, flat[0], flat[1])
    if not found:
        return ThetaResult(False, float("inf"), np.empty((0, 3), np.int64), int(expansions))
    chain = [flat[1]]
    while chain[-1] != flat[0]:
        chain.append(int(parent[chain[-1]]))
    vertices = np.array(np.unravel_index(np.array(chain[::-1]), shape), dtype=np.int64).T
    return ThetaResult(True, float(g[flat[1]]), vertices, int(expansions))
