"""The compiled RRT* iteration shared by every planner (PierGuard paper, Alg. 1-4).

One call of :func:`grow` runs iterations until a budget of iterations is spent, the
best solution improves, the trees are full, or the spatial hash needs finer cells,
and returns which. All state lives
in arrays owned by the caller, so a run is resumable and the caller can time
events. Positions are voxel coordinates; costs are metres:

``c(x1, x2) = beta1 * |x2 - x1| + beta2 * angle(v1, x2 - x1)`` (paper Eq. 2),

with ``v1`` the direction of the edge into ``x1`` (no turning term at a root).
With ``beta2 = 0`` this is path length.

Choices where the papers leave details open (used by every planner alike):

* the near set is the RRT* ball of radius ``min(step, gamma (log n / n)^(1/3))``
  (Karaman & Frazzoli 2011, Thm. 38; PierGuard Lemma 2), or ``k = k_rrt log n``
  nearest neighbours, always including the nearest node. ``gamma`` comes from the
  free space's measure for every planner; shrinking it to the informed set's or a
  heuristic region's measure (as Informed RRT* allows) slowed convergence to 1 % of
  the optimum on the benchmark maps (see ``benchmarks/RESULTS.md``), so it is not done;
* the spatial hash's cells shrink with the near radius (down to ``MIN_CELL``), so a
  query meets a bounded number of nodes however dense the tree;
* choose-parent walks the near set sorted by cost-to-come and takes the first
  collision-free parent with ``c_near + CostToGo(x_new) < c_best`` (Alg. 3, l. 1-17),
  ``CostToGo`` being ``beta1`` times the distance to the other tree's root (or goal);
* rewiring reparents near nodes through ``x_new`` when cheaper (Alg. 3, l. 18-26) and
  recomputes every descendant's cost exactly;
* unidirectional trees add the goal as a node once a node within one step sees it,
  after which rewiring improves it like any other node;
* bidirectional trees (B-RRT*, Jordan & Perez 2013; Alg. 4) alternate which tree
  extends; after each extension the other tree's nodes within its near radius of
  ``x_new`` are tried in order of total cost, and the best connection found so far
  is re-costed every iteration;
* branch-and-bound pruning (when enabled) kills nodes whose cost-to-come plus
  ``beta1`` times the distance to the other root exceeds ``c_best``, after every
  0.5 % improvement;
* path reconstruction (when enabled, RBI-RRT*) shortcuts every new solution and keeps
  the shorter path as the best solution.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from pierguard.collision.traversal import segment_free
from pierguard.planners.tree import add_node, attach, detach, near, nearest, rebuild_hash
from pierguard.sampling.kernels import draw
from pierguard.search.shortcut import sight_indices

# Float parameters P[...]
STEP, RES, BETA1, BETA2, GAMMA, CELL, K_RRT, PRUNE, RECONSTRUCT, TUBE, MIN_CELL, NEXT_CELL = range(12)
# Integer counters C[...]
ITER, NODES, CHECKS, NPATH, GOAL_NODE, PAIR0, PAIR1, LIVE0, LIVE1, REWIRES = range(10)
# Float state S[...]
BEST, PRUNED_AT = range(2)
# Return codes of grow()
CHUNK_DONE, IMPROVED, FULL, REHASH = 0, 1, 2, 3


@njit(cache=True, inline="always")
def _angle(u0, u1, u2, v0, v1, v2):
    nu = np.sqrt(u0 * u0 + u1 * u1 + u2 * u2)
    nv = np.sqrt(v0 * v0 + v1 * v1 + v2 * v2)
    if nu == 0.0 or nv == 0.0:
        return 0.0
    c = (u0 * v0 + u1 * v1 + u2 * v2) / (nu * nv)
    return np.arccos(min(1.0, max(-1.0, c)))


@njit(cache=True)
def edge_cost(T, t, a, q, P):
    """Cost of the edge from node ``a`` of tree ``t`` to point ``q``."""
    pos, par = T[0], T[1]
    d0, d1, d2 = q[0] - pos[t, a, 0], q[1] - pos[t, a, 1], q[2] - pos[t, a, 2]
    c = P[BETA1] * P[RES] * np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
    if P[BETA2] > 0.0 and par[t, a] >= 0:
        g = par[t, a]
        c += P[BETA2] * _angle(pos[t, a, 0] - pos[t, g, 0], pos[t, a, 1] - pos[t, g, 1], pos[t, a, 2] - pos[t, g, 2], d0, d1, d2)
    return c


@njit(cache=True)
def polyline_cost(path, n, P):
    """Cost (metres, Eq. 2) of the first ``n`` vertices of ``path`` (voxel coordinates)."""
    c = 0.0
    for s in range(n - 1):
        d = path[s + 1] - path[s]
        c += P[BETA1] * P[RES] * np.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])
        if P[BETA2] > 0.0 and s > 0:
            e = path[s] - path[s - 1]
            c += P[BETA2] * _angle(e[0], e[1], e[2], d[0], d[1], d[2])
    return c


@njit(cache=True)
def _propagate(T, t, root, P, stack):
    """Recompute the costs of all descendants of ``root`` in tree ``t``."""
    first, sib, cst, pos = T[2], T[3], T[5], T[0]
    top = 0
    stack[top] = root
    top += 1
    while top > 0:
        top -= 1
        n = stack[top]
        c = first[t, n]
        while c >= 0:
            cst[t, c] = cst[t, n] + edge_cost(T, t, n, pos[t, c], P)
            stack[top] = c
            top += 1
            c = sib[t, c]


@njit(cache=True)
def _sort_by(keys, items, m):
    """Insertion sort of ``items[:m]`` by ``keys[:m]`` (stable, in place)."""
    for a in range(1, m):
        key, item = keys[a], items[a]
        b = a - 1
        while b >= 0 and keys[b] > key:
            keys[b + 1], items[b + 1] = keys[b], items[b]
            b -= 1
        keys[b + 1], items[b + 1] = key, item


@njit(cache=True)
def near_radius(live, P):
    """The RRT* ball radius for a tree of ``live`` nodes (voxels)."""
    n = max(live, 2)
    return min(P[STEP], P[GAMMA] * (np.log(n) / n) ** (1.0 / 3.0))


@njit(cache=True)
def gamma_for(measure):
    """RRT* constant (voxels) 10 % above PierGuard Lemma 2's bound for a set of ``measure`` voxels^3."""
    return 1.1 * (2.0 * (1.0 + 1.0 / 3.0)) ** (1.0 / 3.0) * (max(measure, 1.0) / (4.0 / 3.0 * np.pi)) ** (1.0 / 3.0)


@njit(cache=True)
def _near_set(T, t, p, nn, live, P, idx, out_n):
    """Near set of ``p`` in tree ``t`` (ball or k-nearest) with ``nn`` included; returns its size."""
    n = max(live, 2)
    if P[K_RRT] > 0.0:
        k = int(np.ceil(P[K_RRT] * np.log(n)))
        radius = P[STEP]
        m = near(T, t, p, radius, P[CELL], idx)
        while m < min(k, live) and radius < 1e6:
            radius *= 2.0
            m = near(T, t, p, radius, P[CELL], idx)
        if m > k:
            pos = T[0]
            for a in range(m):
                d = pos[t, idx[a]] - p
                out_n[a] = d[0] * d[0] + d[1] * d[1] + d[2] * d[2]
            _sort_by(out_n, idx, m)
            m = k
    else:
        m = near(T, t, p, near_radius(live, P), P[CELL], idx)
    for a in range(m):
        if idx[a] == nn:
            return m
    if m < idx.shape[0]:
        idx[m] = nn
        m += 1
    return m


@njit(cache=True)
def _extract(T, C, bidirectional, path):
    """Write the current best tree solution (start to goal) into ``path``; return its length."""
    pos, par = T[0], T[1]
    m = 0
    n = C[PAIR0] if bidirectional else C[GOAL_NODE]
    while n >= 0:
        path[m] = pos[0, n]
        m += 1
        n = par[0, n]
    for a in range(m // 2):
        tmp = path[a].copy()
        path[a] = path[m - 1 - a]
        path[m - 1 - a] = tmp
    if bidirectional:
        n = C[PAIR1]
        while n >= 0:
            path[m] = pos[1, n]
            m += 1
            n = par[1, n]
    return m


@njit(cache=True)
def _reconstruct(blocked, path, m, C):
    """Greedy shortcut of ``path[:m]`` in place (RBI-RRT* path reconstruction); new length."""
    keep, checks = sight_indices(blocked, path, m)
    C[CHECKS] += checks
    for k in range(len(keep)):
        path[k] = path[keep[k]]
    return len(keep)


@njit(cache=True)
def _tree_best(T, C, bidirectional, P):
    """Current cost of the tree's best solution (``inf`` when none)."""
    cst, alive = T[5], T[6]
    if not bidirectional:
        g = C[GOAL_NODE]
        return cst[0, g] if g >= 0 and alive[0, g] else np.inf
    a, b = C[PAIR0], C[PAIR1]
    if a < 0 or not alive[0, a] or not alive[1, b]:
        return np.inf
    return _pair_cost(T, a, b, P)


@njit(cache=True)
def _pair_cost(T, a, b, P):
    """Cost of the path through node ``a`` of tree 0 and node ``b`` of tree 1."""
    pos, par, cst = T[0], T[1], T[5]
    c = cst[0, a] + cst[1, b] + edge_cost(T, 0, a, pos[1, b], P)
    if P[BETA2] > 0.0 and par[1, b] >= 0:
        g = par[1, b]
        d = pos[1, b] - pos[0, a]
        e = pos[1, g] - pos[1, b]
        c += P[BETA2] * _angle(d[0], d[1], d[2], e[0], e[1], e[2])
    return c


@njit(cache=True)
def _prune(T, C, S, bidirectional, start, goal, P):
    """Branch and bound: kill nodes that cannot lead to a solution cheaper than ``c_best``."""
    pos, par, cst, alive, count = T[0], T[1], T[5], T[6], T[7]
    bound = S[BEST] * (1.0 + 1e-9)
    for t in range(2 if bidirectional else 1):
        target = goal if t == 0 else start
        for n in range(1, count[t]):
            if not alive[t, n]:
                continue
            d = pos[t, n] - target
            if cst[t, n] + P[BETA1] * P[RES] * np.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) > bound:
                alive[t, n] = False
                C[LIVE0 + t] -= 1
        for n in range(1, count[t]):
            if not alive[t, n] and alive[t, par[t, n]]:
                detach(T, t, n)
        rebuild_hash(T, t, P[CELL])
    S[PRUNED_AT] = S[BEST]


@njit(cache=True)
def grow(blocked, T, bidirectional, kind, mu, cdf, cells, rng, P, C, S, start, goal, lo, hi, path, idx, keys, flags, stack, n_iters):
    """Run up to ``n_iters`` iterations; return CHUNK_DONE, IMPROVED, FULL or REHASH.

    FULL: the trees need more slots (the caller grows them and calls again); REHASH:
    the near radius shrank past the hash cell (the caller rebuilds the hash at
    ``P[NEXT_CELL]`` and calls again).

    Parameters
    ----------
    blocked : ndarray of bool, shape (nx, ny, nz)
        Inflated occupancy.
    T : tuple of arrays
        :meth:`pierguard.planners.tree.Trees.arrays`.
    bidirectional : bool
        B-RRT* (two trees) or RRT* (tree 0 only).
    kind, mu, cdf, cells
        The sampler (see :func:`pierguard.sampling.kernels.draw`).
    rng : ndarray of uint64, shape (4,)
        Generator state.
    P, C, S : ndarray
        Parameters, counters and state (indices at the top of this module).
    start, goal, lo, hi : ndarray, shape (3,)
        End points and sampling box, voxel coordinates.
    path : ndarray, shape (m, 3)
        Receives the best solution; ``C[NPATH]`` its vertex count.
    idx, keys, flags, stack : ndarray
        Scratch buffers of the trees' capacity (int64, float64, int8, int64).
    n_iters : int
        Iteration budget of this call.
    """
    pos, cst, count = T[0], T[5], T[7]
    cap = pos.shape[1]
    step = P[STEP]
    for _ in range(n_iters):
        if count[0] >= cap - 2 or count[1] >= cap - 2:
            return FULL
        wanted = max(P[MIN_CELL], near_radius(max(C[LIVE0], C[LIVE1]), P))
        if P[K_RRT] == 0.0 and wanted < 0.5 * P[CELL]:
            P[NEXT_CELL] = wanted
            return REHASH
        ta = C[ITER] % 2 if bidirectional else 0
        tb = 1 - ta
        C[ITER] += 1
        target = (start if ta == 1 else goal)
        c_len = S[BEST] / (P[BETA1] * P[RES])
        x_rand = draw(kind, mu, rng, lo, hi, start, goal, c_len, path, C[NPATH], cdf, cells, P[TUBE])
        nn = nearest(T, ta, x_rand, P[CELL], C[LIVE0 + ta])
        d = x_rand - pos[ta, nn]
        dist = np.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])
        if dist == 0.0:
            continue
        x_new = pos[ta, nn] + d * min(1.0, step / dist)
        m = _near_set(T, ta, x_new, nn, C[LIVE0 + ta], P, idx, keys)
        for a in range(m):
            keys[a] = cst[ta, idx[a]] + edge_cost(T, ta, idx[a], x_new, P)
            flags[a] = 0
        _sort_by(keys, idx, m)
        h = target - x_new
        to_go = P[BETA1] * P[RES] * np.sqrt(h[0] * h[0] + h[1] * h[1] + h[2] * h[2])
        chosen = -1
        for a in range(m):
            if keys[a] + to_go >= S[BEST]:
                break
            C[CHECKS] += 1
            if segment_free(blocked, pos[ta, idx[a]], x_new):
                flags[a] = 1
                chosen = a
                break
            flags[a] = 2
        if chosen < 0:
            continue
        new = add_node(T, ta, x_new, idx[chosen], keys[chosen], P[CELL])
        C[NODES] += 1
        C[LIVE0 + ta] += 1
        for a in range(m):
            n = idx[a]
            if a == chosen or n == 0:
                continue
            via = cst[ta, new] + edge_cost(T, ta, new, pos[ta, n], P)
            if via >= cst[ta, n] * (1.0 - 1e-12):
                continue
            if flags[a] == 0:
                C[CHECKS] += 1
                flags[a] = 1 if segment_free(blocked, x_new, pos[ta, n]) else 2
            if flags[a] == 1:
                detach(T, ta, n)
                attach(T, ta, n, new)
                cst[ta, n] = via
                _propagate(T, ta, n, P, stack)
                C[REWIRES] += 1
        if not bidirectional:
            h = goal - x_new
            if np.sqrt(h[0] * h[0] + h[1] * h[1] + h[2] * h[2]) <= step:
                g = C[GOAL_NODE]
                via = cst[0, new] + edge_cost(T, 0, new, goal, P)
                if g < 0 or via < cst[0, g] * (1.0 - 1e-12):
                    C[CHECKS] += 1
                    if segment_free(blocked, x_new, goal):
                        if g < 0:
                            C[GOAL_NODE] = add_node(T, 0, goal, new, via, P[CELL])
                            C[LIVE0] += 1
                        else:
                            detach(T, 0, g)
                            attach(T, 0, g, new)
                            cst[0, g] = via
                            _propagate(T, 0, g, P, stack)
        else:
            m = near(T, tb, x_new, near_radius(C[LIVE0 + tb], P), P[CELL], idx)
            for a in range(m):
                pa, pb = (new, idx[a]) if ta == 0 else (idx[a], new)
                keys[a] = _pair_cost(T, pa, pb, P)
            _sort_by(keys, idx, m)
            current = _tree_best(T, C, bidirectional, P)
            for a in range(m):
                if keys[a] >= min(S[BEST], current) * (1.0 - 1e-12):
                    break
                C[CHECKS] += 1
                if segment_free(blocked, x_new, pos[tb, idx[a]]):
                    C[PAIR0], C[PAIR1] = (new, idx[a]) if ta == 0 else (idx[a], new)
                    break
        best = _tree_best(T, C, bidirectional, P)
        if best < S[BEST] * (1.0 - 1e-12):
            m = _extract(T, C, bidirectional, path)
            if P[RECONSTRUCT] > 0.0:
                short = _reconstruct(blocked, path, m, C)
                shortened = polyline_cost(path, short, P)
                if shortened <= best:
                    m, best = short, shortened
                else:
                    m = _extract(T, C, bidirectional, path)
            C[NPATH] = m
            S[BEST] = best
            if P[PRUNE] > 0.0 and S[BEST] < S[PRUNED_AT] * (1.0 - 0.005):
                _prune(T, C, S, bidirectional, start, goal, P)
            return IMPROVED
    return CHUNK_DONE
