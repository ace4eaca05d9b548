"""The tour: the order in which passes and viewpoints are visited, over the costs of safe paths between them, with a
lower bound on what is flown.

Costs (:func:`transfer_costs`) are straight distances where the straight segment
keeps the clearance (exact check), and otherwise the length of a shortcut grid-A*
path through the inflated map for each point's :data:`NEIGHBOURS` nearest blocked
pairs; farther blocked pairs cost twice their distance plus :data:`DETOUR_PENALTY`
(an ordering penalty a good tour never pays). Memory is O(points^2 + map): no
points x voxels matrix. The order is solved with LKH (Helsgaun 2000) through ``elkai``;
a pass's two ends are kept adjacent by costing every other edge :data:`APART` more
(:func:`order_passes`). The lower bound (:func:`pass_bound`) is the passes' own
lengths plus a Held-Karp 1-tree bound (Held & Karp 1970, subgradient ascent) over
straight distances between passes, which no flown tour can beat.
"""

from __future__ import annotations

import numpy as np
from numba import njit
from scipy.spatial.distance import cdist

from pierguard.collision.safemap import SafeMap
from pierguard.errors import NoPathError, PierGuardError
from pierguard.limits import check_memory
from pierguard.problems.problem import Problem

NEIGHBOURS = 8
"""Blocked pairs per point whose cost is found by grid A*."""
DETOUR_PENALTY = 12.0
"""m added to twice the distance of a blocked pair whose cost is not searched."""
APART = 1.0e4
"""m added to every edge that would split a pass's two ends (:func:`order_passes`)."""
GAP_ROWS = 256
"""Passes whose gaps to all others :func:`pass_bound` measures at a time."""


def transfer_costs(safe: SafeMap, points: np.ndarray, neighbours: int = NEIGHBOURS) -> np.ndarray:
    """Costs (n, n), metres, of safe paths between ``points`` (n, 3) (see the module notes), symmetric.

    Raises
    ------
    PierGuardError
        When a point lies within the clearance of an obstacle.
    """
    points = np.asarray(points, dtype=np.float64)
    n = len(points)
    check_memory(40.0 * n * n, f"the costs between {n:,} tour points")
    if not np.all(safe.points_free(points)):
        raise PierGuardError("a tour point lies within the clearance of an obstacle")
    euclid = cdist(points, points)
    costs = np.full((n, n), np.inf)
    for i in range(n - 1):  # row by row: no (n^2, 3) arrays of segment ends
        j = np.arange(i + 1, n)
        free = j[safe.segments_free(np.broadcast_to(points[i], (len(j), 3)), points[j])]
        costs[i, free] = costs[free, i] = euclid[i, free]
    np.fill_diagonal(costs, 0.0)
    for i in range(n):
        blocked = np.flatnonzero(~np.isfinite(costs[i]))
        for j in blocked[np.argsort(euclid[i, blocked], kind="stable")[:neighbours]]:
            if np.isfinite(costs[i, j]):
                continue
            try:
                costs[i, j] = costs[j, i] = Problem.on(safe, points[i], points[j]).grid_path().cost
            except NoPathError:
                raise PierGuardError(f"no safe path joins the tour points {points[i].round(2)} and {points[j].round(2)}; "
                                     "they lie in water cut off from each other") from None
    return np.where(np.isfinite(costs), costs, 2.0 * euclid + DETOUR_PENALTY)


def order_passes(costs: np.ndarray, pairs: list[tuple[int, int]], start: int = 0) -> list[int]:
    """A closed tour over every point of ``costs`` (n, n) from ``start`` that visits the two ends of each pass in
    ``pairs`` one after the other (in either direction); LKH on the costs with :data:`APART` added to every edge
    but a pass's own."""
    n = len(costs)
    if n <= 3:
        return list(range(start, n)) + list(range(start))
    apart = costs + APART
    for i, j in pairs:
        apart[i, j] = apart[j, i] = 0.0
    np.fill_diagonal(apart, 0.0)
    order = lkh(apart, start)
    position = np.empty(n, dtype=np.int64)
    position[order] = np.arange(n)
    for i, j in pairs:
        if abs(int(position[i]) - int(position[j])) not in (1, n - 1):
            raise PierGuardError("the tour split a pass; this is a bug, please report it")
    return order


def pass_bound(ends: list[np.ndarray], lengths: np.ndarray) -> float:
    """A lower bound (m) on any closed tour that flies every pass whole: the passes' lengths plus a 1-tree bound on
    the tour between them, each pair of passes (or points: ``ends[i]`` (1 or 2, 3)) costed at the straight distance
    between their nearest ends."""
    m = len(ends)
    both = np.array([e[[0, -1]] for e in ends]).reshape(2 * m, 3)  # a point's two "ends" are itself twice
    gaps = np.empty((m, m))
    for k in range(0, m, GAP_ROWS):  # (rows, 2, m, 2) distances at a time
        block = cdist(both[2 * k:2 * min(k + GAP_ROWS, m)], both).reshape(-1, 2, m, 2)
        gaps[k:k + GAP_ROWS] = block.min(axis=(1, 3))
    np.fill_diagonal(gaps, 0.0)
    return float(np.sum(lengths)) + one_tree_bound(gaps)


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


LARGE_TOUR = 1000
"""Points above which LKH's candidate ascent and trials are capped (:data:`LKH_CAPS`)."""
LKH_CAPS = {"RUNS": 1, "INITIAL_PERIOD": 100, "MAX_TRIALS": 200}
"""LKH parameters for a large tour: one run, the ascent's first period (LKH's default n/2 makes the ascent O(n^3))
and the trials (default n); the order stays deterministic."""


def lkh(costs: np.ndarray, start: int = 0, runs: int = 2) -> list[int]:
    """LKH's order (``elkai``), rotated to begin at ``start``; deterministic for given costs. Tours of more than
    :data:`LARGE_TOUR` points run with :data:`LKH_CAPS`."""
    from elkai import _elkai

    n = len(costs)
    if n <= 3:
        return list(range(start, n)) + list(range(start))
    scaled = np.round(costs * 100.0).astype(np.int64)  # centimetres: LKH works on integers
    settings = {"RUNS": runs, **(LKH_CAPS if n > LARGE_TOUR else {})}
    params = "".join(f"{k} = {v}\n" for k, v in settings.items()) + "PROBLEM_FILE = :stdin:\n"
    kind = "TSP" if np.array_equal(scaled, scaled.T) else "ATSP"
    rows = "\n".join(" ".join(map(str, row)) for row in scaled.tolist())
    problem = (f"TYPE : {kind}\nDIMENSION : {n}\nEDGE_WEIGHT_TYPE : EXPLICIT\nEDGE_WEIGHT_FORMAT : FULL_MATRIX\n"
               f"EDGE_WEIGHT_SECTION\n{rows}\n")
    order = [i - 1 for i in _elkai.solve_problem(params, problem)]  # one-based, without the return to the first
    k = order.index(start)
    return order[k:] + order[:k]


@njit(cache=True)
def _prim(weights):
    """Minimum spanning tree of a dense symmetric matrix (m, m): its weight and each node's degree (m,)."""
    m = weights.shape[0]
    inside = np.zeros(m, dtype=np.bool_)
    best = weights[0].copy()
    parent = np.zeros(m, dtype=np.int64)
    degree = np.zeros(m, dtype=np.int64)
    inside[0] = True
    total = 0.0
    for _ in range(m - 1):
        v, low = -1, np.inf
        for u in range(m):
            if not inside[u] and best[u] < low:
                v, low = u, best[u]
        if v < 0:
            raise ValueError("the weights leave part of the graph unreachable (inf or NaN)")
        total += low
        degree[v] += 1
        degree[parent[v]] += 1
        inside[v] = True
        for u in range(m):
            if not inside[u] and weights[v, u] < best[u]:
                best[u] = weights[v, u]
                parent[u] = v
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
