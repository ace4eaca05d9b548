"""The tour: visiting order of viewpoints over the costs of safe paths between them, with a lower bound.

Costs are shortest-path lengths through the map inflated by the robot's clearance on
the 26-connected voxel graph, a move allowed only when its bounding box is free (grid
A*'s rule), so each is the cost of a path the vehicle can fly. The order is solved with
LKH (Helsgaun 2000) through ``elkai``; nearest-neighbour and 2-opt orders are kept for
comparison, and the Held-Karp 1-tree bound (Held & Karp 1970, subgradient ascent) says
how far from optimal any tour can be.
"""

from __future__ import annotations

import itertools

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components, dijkstra

from pierguard.errors import PierGuardError
from pierguard.world.grid import OccupancyGrid


def _offsets() -> list[np.ndarray]:
    return [np.array(d) for d in itertools.product((-1, 0, 1), repeat=3) if d > (0, 0, 0)]


def voxel_graph(free: np.ndarray, resolution: float):
    """Sparse symmetric graph (metres) over ``free`` voxels, 26-connected, moves with a free bounding box only."""
    index = np.full(free.shape, -1, dtype=np.int64)
    index[free] = np.arange(int(np.count_nonzero(free)))
    rows, cols, weights = [], [], []
    n = np.array(free.shape)
    for d in _offsets():
        lo = np.maximum(-d, 0)
        hi = n - np.maximum(d, 0)
        ok = np.ones(tuple(hi - lo), dtype=bool)
        for corner in itertools.product(*[(0, int(c)) if c else (0,) for c in d]):
            c = np.array(corner)
            ok &= free[tuple(slice(lo[i] + c[i], hi[i] + c[i]) for i in range(3))]
        a = index[tuple(slice(lo[i], hi[i]) for i in range(3))][ok]
        b = index[tuple(slice(lo[i] + d[i], hi[i] + d[i]) for i in range(3))][ok]
        rows.append(a)
        cols.append(b)
        weights.append(np.full(len(a), resolution * float(np.linalg.norm(d))))
    rows, cols, weights = np.concatenate(rows), np.concatenate(cols), np.concatenate(weights)
    size = int(np.count_nonzero(free))
    graph = coo_matrix((np.r_[weights, weights], (np.r_[rows, cols], np.r_[cols, rows])), shape=(size, size)).tocsr()
    return graph, index


SEARCH_RADIUS = 12.0
"""m: how far the graph search from each point reaches (farther pairs: see :func:`path_costs`)."""


def path_costs(inflated: OccupancyGrid, points: np.ndarray, straight: np.ndarray | None = None,
               radius: float = SEARCH_RADIUS) -> tuple[np.ndarray, np.ndarray]:
    """Costs (n, n) of safe paths between ``points`` (n, 3), and lower bounds (n, n) on them, metres.

    Pairs whose straight segment is free (``straight`` (n, n) bool, from the exact check)
    cost their distance; the others the shortest path through free voxels (each point's
    own voxel standing for it, the offsets to the voxel centres added) when it is shorter
    than ``radius``. Pairs farther apart through the water cost twice their distance
    plus ``radius`` in the first matrix (an ordering penalty a good tour never pays) and
    ``max(radius, distance)`` in the second, which stays a lower bound on any path.

    Raises
    ------
    PierGuardError
        When a point lies in a blocked voxel or cannot reach the others.
    """
    free = ~inflated.occupancy
    voxels = inflated.voxel_of(points)
    if not np.all(free[tuple(voxels.T)]):
        raise PierGuardError("a tour point lies within the clearance of an obstacle")
    graph, index = voxel_graph(free, inflated.resolution)
    nodes = index[tuple(voxels.T)]
    unique, inverse = np.unique(nodes, return_inverse=True)
    distances = dijkstra(graph, directed=False, indices=unique, limit=radius)[:, unique][inverse][:, inverse]
    _, labels = connected_components(graph, directed=False)
    if len(np.unique(labels[nodes])) > 1:
        raise PierGuardError("some viewpoints cannot be reached from the others through free water")
    offset = np.linalg.norm(points - inflated.index_to_world(voxels), axis=1)
    euclid = np.linalg.norm(points[:, None] - points[None], axis=2)
    known = np.isfinite(distances)
    through = np.where(known, distances + offset[:, None] + offset[None, :], 2 * euclid + radius)
    lower = np.where(known, through, np.maximum(radius, euclid))
    if straight is not None:
        through = np.where(straight, euclid, through)
        lower = np.where(straight, euclid, lower)
    for matrix in (through, lower):
        np.fill_diagonal(matrix, 0.0)
    return np.minimum(through, through.T), np.minimum(lower, lower.T)


def tour_length(costs: np.ndarray, order: list[int]) -> float:
    """Length of the closed tour ``order`` (starting and ending at ``order[0]``)."""
    return float(sum(costs[a, b] for a, b in zip(order, order[1:] + order[:1])))


def nearest_neighbour(costs: np.ndarray, start: int = 0) -> list[int]:
    """Greedy order: always the nearest unvisited point (ties to the lower index)."""
    n = len(costs)
    order, seen = [start], np.zeros(n, dtype=bool)
    seen[start] = True
    for _ in range(n - 1):
        row = np.where(seen, np.inf, costs[order[-1]])
        nxt = int(np.argmin(row))
        order.append(nxt)
        seen[nxt] = True
    return order


def two_opt(costs: np.ndarray, order: list[int]) -> list[int]:
    """2-opt local search (best move for each first edge, to a local optimum) of a closed tour, ``order[0]`` kept first."""
    tour = np.array(order)
    n = len(tour)
    improved = True
    while improved:
        improved = False
        for i in range(n - 2):
            a, b = tour[i], tour[i + 1]
            j = np.arange(i + 2, n if i else n - 1)
            c, d = tour[j], tour[(j + 1) % n]
            delta = costs[a, c] + costs[b, d] - costs[a, b] - costs[c, d]
            best = int(np.argmin(delta))
            if delta[best] < -1e-12:
                k = j[best]
                tour[i + 1:k + 1] = tour[i + 1:k + 1][::-1]
                improved = True
    return tour.tolist()


def lkh(costs: np.ndarray, start: int = 0, runs: int = 2) -> list[int]:
    """LKH's order (``elkai``), rotated to begin at ``start``; LKH is deterministic for given costs."""
    import elkai

    n = len(costs)
    if n <= 3:
        return list(range(start, n)) + list(range(start))
    scaled = np.round(costs * 1000.0).astype(np.int64)  # millimetres: LKH works on integers
    order = elkai.DistanceMatrix(scaled.tolist()).solve_tsp(runs=runs)[:-1]
    k = order.index(start)
    return order[k:] + order[:k]


def _prim(weights: np.ndarray) -> tuple[float, np.ndarray]:
    """Minimum spanning tree of a dense symmetric matrix (m, m): its weight and each node's degree (m,)."""
    m = len(weights)
    inside = np.zeros(m, dtype=bool)
    inside[0] = True
    best = weights[0].copy()
    parent = np.zeros(m, dtype=np.int64)
    degree = np.zeros(m, dtype=np.int64)
    total = 0.0
    for _ in range(m - 1):
        candidate = np.where(inside, np.inf, best)
        v = int(np.argmin(candidate))
        total += candidate[v]
        degree[v] += 1
        degree[parent[v]] += 1
        inside[v] = True
        closer = weights[v] < best
        best = np.where(closer, weights[v], best)
        parent = np.where(closer, v, parent)
    return total, degree


def one_tree_bound(costs: np.ndarray, iterations: int = 200) -> float:
    """Held-Karp lower bound (m) on any closed tour: the best 1-tree over node penalties found by subgradient ascent."""
    n = len(costs)
    if n < 3:
        return tour_length(costs, list(range(n)))
    penalties = np.zeros(n)
    best = 0.0
    step = 0.01 * float(np.mean(costs))
    for _ in range(iterations):
        modified = costs + penalties[:, None] + penalties[None, :]
        tree, degree = _prim(modified[1:, 1:])
        two = np.argsort(modified[0, 1:], kind="stable")[:2] + 1
        degrees = np.r_[2, degree].astype(np.float64)
        degrees[two] += 1
        value = float(tree + modified[0, two].sum() - 2 * penalties.sum())
        best = max(best, value)
        gradient = degrees - 2
        if not np.any(gradient):
            break
        penalties += step * gradient
        step *= 0.97
    return best
