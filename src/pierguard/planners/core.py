"""The compiled RRT* iteration shared by every planner (PierGuard paper, Alg. 1-4).

One shared kernel, :func:`extend`, steers a tree towards a sample, chooses the
parent and rewires; one loop per strategy (:func:`grow_rrt`, :func:`grow_birrt`)
consumes a buffer of samples that the caller's sampler filled, and returns when
the buffer is spent, the best solution improves (so the sampler can refill for
the new cost), the trees are full, or the spatial hash needs finer cells. All
state lives in named arrays owned by the caller (:class:`Work`, the records
:data:`PARAMS` and :data:`STATE`), so a run is resumable and the caller can time
events. The core never knows which sampler it runs. Positions are voxel
coordinates; costs are metres:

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
* choose-parent walks the near set in order of cost-to-come (selecting the next
  cheapest each step, not sorting it whole) and takes the first collision-free parent with ``c_near + CostToGo(x_new) < c_best`` (Alg. 3, l. 1-17),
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
* path reconstruction (when enabled, RBI-RRT*) shortcuts every new solution, keeps the
  shorter path as the best solution and rewires the trees along it (each kept vertex
  the parent of the next), so the trees hold the best solution and branch and bound
  never prunes the tree's own way to it;
* tightening (when enabled, ``pierguard``) pulls a copy of every solution after the first
  towards the shortest path of its homotopy class by two-point shortcuts between points
  inside its segments (Geraerts & Overmars 2007) and re-checks every segment; the run
  returns the cheapest such path (``STATE.shown``, ``Work.shown``), while the trees,
  the bound ``c_best`` and the samplers keep the solution the search found, so the search
  itself is the untightened recipe's. Making the trees hold the tightened path instead
  (a chain of nodes) held some runs in the class of their first tightened path, whose
  cost the trees then had to beat from other classes untightened. The first solution is
  returned as found, so the initial time is the strategy's own.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from pierguard.collision.traversal import point_free, segment_free
from pierguard.planners.tree import add_node, attach, detach, near, nearest, rebuild_hash
from pierguard.search.shortcut import point_shortcuts, polyline_length, sight_indices

PARAMS = np.dtype([
    ("step", np.float64),  # steering step, voxels
    ("res", np.float64),  # voxel size, metres
    ("beta1", np.float64),  # Eq. 2 length weight
    ("beta2", np.float64),  # Eq. 2 turning weight
    ("gamma", np.float64),  # RRT* ball constant, voxels
    ("k_rrt", np.float64),  # k-nearest constant (0: the RRT* ball)
    ("min_cell", np.float64),  # smallest spatial-hash cell, voxels
    ("prune", np.bool_),  # branch and bound
    ("reconstruct", np.bool_),  # shortcut every new solution
    ("tighten", np.int64),  # two-point shortcut trials on every solution after the first (0: none)
], align=True)
"""The fixed parameters of a run (one record)."""

STATE = np.dtype([
    ("iteration", np.int64),
    ("nodes", np.int64),  # nodes ever added by extension
    ("checks", np.int64),  # segment collision checks
    ("rewires", np.int64),
    ("n_path", np.int64),  # vertices of the best solution in Work.path
    ("goal_node", np.int64),  # RRT*: the goal's node, -1 before it is reached
    ("pair", np.int64, (2,)),  # B-RRT*: the connected nodes of trees 0 and 1, -1 before
    ("live", np.int64, (2,)),  # live nodes per tree
    ("cursor", np.int64),  # next unused row of the sample buffer
    ("best", np.float64),  # c_best, metres (inf before the first solution)
    ("shown", np.float64),  # cost of the solution returned (Work.shown), at most c_best
    ("n_shown", np.int64),  # vertices of the solution returned
    ("pruned_at", np.float64),  # c_best at the last pruning
    ("cell", np.float64),  # spatial-hash cell, voxels
    ("next_cell", np.float64),  # the finer cell asked for by REHASH
], align=True)
"""The mutable state of a run (one record)."""

CHUNK_DONE, IMPROVED, FULL, REHASH = 0, 1, 2, 3
"""Return codes of the strategy loops."""

START, GOAL = np.int64(0), np.int64(1)
"""The trees grown from the start and from the goal."""
ONE_TREE, TWO_TREES, NO_ROWS = np.int64(1), np.int64(2), np.int64(0)
"""Constant arguments of the kernels, as int64: numba compiles a callee once per literal it is passed."""


class Work(NamedTuple):
    """Buffers of the trees' capacity the kernels write into.

    Attributes
    ----------
    path : ndarray of float64, shape (2 * cap + 2, 3)
        The best solution, voxel coordinates (``STATE.n_path`` rows).
    near : ndarray of int64, shape (cap,)
        Near-set node indices.
    keys : ndarray of float64, shape (cap,)
        Sort keys of the near set.
    flags : ndarray of int8, shape (cap,)
        Collision result per near node: 0 unknown, 1 free, 2 blocked.
    lengths : ndarray of float64, shape (cap,)
        Edge length cost (``beta1`` times metres) between each near node and the new point.
    stack : ndarray of int64, shape (cap,)
        Depth-first stack of cost propagation.
    x_new : ndarray of float64, shape (3,)
        The steered point of the current extension.
    nodes : ndarray of int64, shape (2 * cap + 2,)
        The tree node of each row of ``path`` while a new solution is accepted.
    shown : ndarray of float64, shape (2 * cap + 2, 3)
        The solution returned (``STATE.n_shown`` rows): ``path``, or a tightened copy of it.
    spare : ndarray of float64, shape (2 * cap + 2, 3)
        Where a solution is tightened.
    """

    path: np.ndarray
    near: np.ndarray
    keys: np.ndarray
    flags: np.ndarray
    lengths: np.ndarray
    stack: np.ndarray
    x_new: np.ndarray
    nodes: np.ndarray
    shown: np.ndarray
    spare: np.ndarray

    @classmethod
    def empty(cls, capacity: int) -> Work:
        rows = 2 * capacity + 2
        return cls(np.zeros((rows, 3)), np.zeros(capacity, np.int64), np.zeros(capacity),
                   np.zeros(capacity, np.int8), np.zeros(capacity), np.zeros(capacity, np.int64), np.zeros(3),
                   np.zeros(rows, np.int64), np.zeros((rows, 3)), np.zeros((rows, 3)))


@njit(cache=True, inline="always")
def _angle(u0, u1, u2, v0, v1, v2):
    nu = np.sqrt(u0 * u0 + u1 * u1 + u2 * u2)
    nv = np.sqrt(v0 * v0 + v1 * v1 + v2 * v2)
    if nu == 0.0 or nv == 0.0:
        return 0.0
    c = (u0 * v0 + u1 * v1 + u2 * v2) / (nu * nv)
    return np.arccos(min(1.0, max(-1.0, c)))


@njit(cache=True)
def edge_cost(T, t, a, q, prm):
    """Cost of the edge from node ``a`` of tree ``t`` to point ``q``."""
    pos, par, first, sib, nxt, cst, alive, count, head, cells, _ = T
    d0, d1, d2 = q[0] - pos[t, a, 0], q[1] - pos[t, a, 1], q[2] - pos[t, a, 2]
    c = prm.beta1 * prm.res * np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
    if prm.beta2 > 0.0 and par[t, a] >= 0:
        g = par[t, a]
        c += prm.beta2 * _angle(pos[t, a, 0] - pos[t, g, 0], pos[t, a, 1] - pos[t, g, 1], pos[t, a, 2] - pos[t, g, 2],
                                d0, d1, d2)
    return c


@njit(cache=True)
def _propagate(T, t, root, prm, stack):
    """Recompute the costs of all descendants of ``root`` in tree ``t``."""
    pos, par, first, sib, nxt, cst, alive, count, head, cells, _ = T
    top = 0
    stack[top] = root
    top += 1
    while top > 0:
        top -= 1
        n = stack[top]
        c = first[t, n]
        while c >= 0:
            cst[t, c] = cst[t, n] + edge_cost(T, t, n, pos[t, c], prm)
            stack[top] = c
            top += 1
            c = sib[t, c]


@njit(cache=True, inline="always")
def _next_smallest(keys, items, a, m):
    """Swap the smallest of ``keys[a:m]`` (the first of equals) and its item into position ``a``; return the
    position it came from.

    Walking a near set in cost order this way costs O(m) per candidate tried, and
    usually one or two are tried; a dense near set (a focused sampler late in a run
    puts hundreds of nodes in the ball) made a full insertion sort, O(m^2), the
    dominant cost of an iteration.
    """
    best = a
    for b in range(a + 1, m):
        if keys[b] < keys[best]:
            best = b
    if best != a:
        keys[a], keys[best] = keys[best], keys[a]
        items[a], items[best] = items[best], items[a]
    return best


@njit(cache=True)
def _keep_nearest(dist2, items, m, k):
    """Reorder ``items[:m]`` so its first ``k`` are the nearest by ``dist2`` (ties by position).

    A bottom-up merge sort of the positions, stable like ``np.argsort(kind="mergesort")``,
    which compiles far more slowly on a first run.
    """
    order, spare = np.arange(m), np.empty(m, np.int64)
    width = 1
    while width < m:
        for lo in range(0, m, 2 * width):
            mid, hi = min(lo + width, m), min(lo + 2 * width, m)
            a, b = lo, mid
            for c in range(lo, hi):
                if b >= hi or (a < mid and dist2[order[a]] <= dist2[order[b]]):
                    spare[c] = order[a]
                    a += 1
                else:
                    spare[c] = order[b]
                    b += 1
        order, spare = spare, order
        width *= 2
    for c in range(k):
        spare[c] = items[order[c]]
    for c in range(k):
        items[c] = spare[c]


@njit(cache=True)
def near_radius(live, prm):
    """The RRT* ball radius for a tree of ``live`` nodes (voxels)."""
    n = max(live, 2)
    return min(prm.step, prm.gamma * (np.log(n) / n) ** (1.0 / 3.0))


@njit(cache=True)
def gamma_for(measure):
    """RRT* constant (voxels) 10 % above PierGuard Lemma 2's bound for a set of ``measure`` voxels^3."""
    return 1.1 * (2.0 * (1.0 + 1.0 / 3.0)) ** (1.0 / 3.0) * (max(measure, 1.0) / (4.0 / 3.0 * np.pi)) ** (1.0 / 3.0)


@njit(cache=True, inline="always")
def _near_set(T, t, p, nn, live, prm, cell, idx, scratch):
    """Near set of ``p`` in tree ``t`` (ball or k-nearest) with ``nn`` included; returns its size."""
    pos, par, first, sib, nxt, cst, alive, count, head, cells, _ = T
    n = max(live, 2)
    if prm.k_rrt > 0.0:
        k = int(np.ceil(prm.k_rrt * np.log(n)))
        radius = prm.step
        m = near(T, t, p, radius, cell, idx)
        while m < min(k, live) and radius < 1e6:
            radius *= 2.0
            m = near(T, t, p, radius, cell, idx)
        if m > k:
            for a in range(m):
                d0, d1, d2 = pos[t, idx[a], 0] - p[0], pos[t, idx[a], 1] - p[1], pos[t, idx[a], 2] - p[2]
                scratch[a] = d0 * d0 + d1 * d1 + d2 * d2
            _keep_nearest(scratch, idx, m, k)
            m = k
    else:
        m = near(T, t, p, near_radius(live, prm), cell, idx)
    for a in range(m):
        if idx[a] == nn:
            return m
    if m < idx.shape[0]:
        idx[m] = nn
        m += 1
    return m


@njit(cache=True, inline="always")
def _service(T, prm, s):
    """FULL when a tree has no free slot, REHASH when the near radius outgrew the hash cell, else CHUNK_DONE."""
    pos, par, first, sib, nxt, cst, alive, count, head, cells, _ = T
    cap = pos.shape[1]
    if count[0] >= cap - 2 or count[1] >= cap - 2:
        return FULL
    wanted = max(prm.min_cell, near_radius(max(s.live[0], s.live[1]), prm))
    if prm.k_rrt == 0.0 and wanted < 0.5 * s.cell:
        s.next_cell = wanted
        return REHASH
    return CHUNK_DONE


@njit(cache=True, inline="always")
def extend(blocked, T, t, x_rand, target, prm, s, w):
    """Steer tree ``t`` towards ``x_rand``, add the new node under its best parent and rewire around it.

    A steered point in a blocked voxel ends the extension at once (every segment to
    it would be blocked, so the trees are those of checking each candidate). The
    near set is walked in order of cost-to-come through each candidate; the
    first collision-free parent whose cost plus ``beta1`` times the distance to
    ``target`` beats ``c_best`` is taken (Alg. 3, l. 1-17), then near nodes are
    reparented through the new node where cheaper (l. 18-26). Returns the new
    node, or -1 when none was added.
    """
    pos, par, first, sib, nxt, cst, alive, count, head, cells, _ = T
    nn = nearest(T, t, x_rand, s.cell, s.live[t])
    d0, d1, d2 = x_rand[0] - pos[t, nn, 0], x_rand[1] - pos[t, nn, 1], x_rand[2] - pos[t, nn, 2]
    dist = np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
    if dist == 0.0:
        return -1
    f = min(1.0, prm.step / dist)
    x_new = w.x_new
    x_new[0], x_new[1], x_new[2] = pos[t, nn, 0] + d0 * f, pos[t, nn, 1] + d1 * f, pos[t, nn, 2] + d2 * f
    if not point_free(blocked, x_new):
        return -1
    idx, keys, flags, lengths = w.near, w.keys, w.flags, w.lengths
    m = _near_set(T, t, x_new, nn, s.live[t], prm, s.cell, idx, keys)
    for a in range(m):
        n = idx[a]
        e0, e1, e2 = x_new[0] - pos[t, n, 0], x_new[1] - pos[t, n, 1], x_new[2] - pos[t, n, 2]
        lengths[a] = prm.beta1 * prm.res * np.sqrt(e0 * e0 + e1 * e1 + e2 * e2)
        keys[a] = cst[t, n] + (lengths[a] if prm.beta2 == 0.0 else edge_cost(T, t, n, x_new, prm))
        flags[a] = 0
    h0, h1, h2 = target[0] - x_new[0], target[1] - x_new[1], target[2] - x_new[2]
    to_go = prm.beta1 * prm.res * np.sqrt(h0 * h0 + h1 * h1 + h2 * h2)
    chosen = -1
    for a in range(m):
        b = _next_smallest(keys, idx, a, m)
        lengths[a], lengths[b] = lengths[b], lengths[a]
        if keys[a] + to_go >= s.best:
            break
        s.checks += 1
        if segment_free(blocked, pos[t, idx[a]], x_new):
            flags[a] = 1
            chosen = a
            break
        flags[a] = 2
    if chosen < 0:
        return -1
    new = add_node(T, t, x_new, idx[chosen], keys[chosen], s.cell)
    s.nodes += 1
    s.live[t] += 1
    for a in range(m):
        n = idx[a]
        if a == chosen or n == 0:
            continue
        via = cst[t, new] + (lengths[a] if prm.beta2 == 0.0 else edge_cost(T, t, new, pos[t, n], prm))
        if via >= cst[t, n] * (1.0 - 1e-12):
            continue
        if flags[a] == 0:
            s.checks += 1
            flags[a] = 1 if segment_free(blocked, x_new, pos[t, n]) else 2
        if flags[a] == 1:
            detach(T, t, n)
            attach(T, t, n, new)
            cst[t, n] = via
            _propagate(T, t, n, prm, w.stack)
            s.rewires += 1
    return new


@njit(cache=True)
def _reverse(w, m):
    """Reverse the first ``m`` rows of ``w.path`` and ``w.nodes``."""
    path, nodes = w.path, w.nodes
    for a in range(m // 2):
        b = m - 1 - a
        for c in range(3):
            path[a, c], path[b, c] = path[b, c], path[a, c]
        nodes[a], nodes[b] = nodes[b], nodes[a]


@njit(cache=True)
def _root_path(T, t, n, w, m):
    """Append node ``n`` of tree ``t`` and its ancestors to ``w.path`` (and ``w.nodes``) from row ``m``;
    return the new row count."""
    pos, par, first, sib, nxt, cst, alive, count, head, cells, _ = T
    while n >= 0:
        w.path[m, 0], w.path[m, 1], w.path[m, 2] = pos[t, n, 0], pos[t, n, 1], pos[t, n, 2]
        w.nodes[m] = n
        m += 1
        n = par[t, n]
    return m


@njit(cache=True)
def _solution(T, s, prm, w, n_trees):
    """Write the trees' current solution into ``w.path`` (start first); return its rows and cost."""
    if n_trees == 1:
        m = _root_path(T, START, s.goal_node, w, NO_ROWS)
        _reverse(w, m)
        return m, T.cost[0, s.goal_node]
    m = _root_path(T, START, s.pair[0], w, NO_ROWS)
    _reverse(w, m)
    return _root_path(T, GOAL, s.pair[1], w, m), _pair_cost(T, s.pair[0], s.pair[1], prm)


@njit(cache=True)
def _adopt(T, prm, s, w, keep, split):
    """Rewire the trees along the shortcut ``keep`` of the solution in ``w.path``.

    Rows below ``split`` are tree 0's nodes from its root, the rest tree 1's towards
    its root. Each kept vertex becomes the parent of the next kept one away from its
    root (each segment was checked free by the shortcut), and a kept segment across
    ``split`` becomes the trees' connection, so the trees hold the shortened solution
    and branch and bound keeps it.
    """
    nodes = w.nodes
    for k in range(len(keep) - 1):
        a, b = keep[k], keep[k + 1]
        if b < split:
            _reparent(T, START, nodes[b], nodes[a], prm, s, w)
        elif a < split:
            s.pair[0], s.pair[1] = nodes[a], nodes[b]
    for k in range(len(keep) - 2, -1, -1):
        a, b = keep[k], keep[k + 1]
        if a >= split:
            _reparent(T, GOAL, nodes[a], nodes[b], prm, s, w)


@njit(cache=True)
def _reparent(T, t, n, parent, prm, s, w):
    """Make ``parent`` (an ancestor of node ``n`` in tree ``t``) its parent and re-cost its subtree."""
    pos, par, first, sib, nxt, cst, alive, count, head, cells, _ = T
    if par[t, n] == parent:
        return
    detach(T, t, n)
    attach(T, t, n, parent)
    cst[t, n] = cst[t, parent] + edge_cost(T, t, parent, pos[t, n], prm)
    _propagate(T, t, n, prm, w.stack)
    s.rewires += 1


@njit(cache=True)
def _accept(blocked, T, prm, s, w, m, split, best, start, goal, n_trees):
    """Record the solution in ``w.path[:m]`` (rows below ``split`` from tree 0) of cost ``best``: shortcut it
    (RBI-RRT*) and prune when enabled."""
    if prm.reconstruct:
        keep, checks = sight_indices(blocked, w.path, m)
        s.checks += checks
        shortened = 0.0
        for k in range(len(keep) - 1):
            q, r = w.path[keep[k]], w.path[keep[k + 1]]
            d0, d1, d2 = r[0] - q[0], r[1] - q[1], r[2] - q[2]
            shortened += prm.beta1 * prm.res * np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
            if prm.beta2 > 0.0 and k > 0:
                o = w.path[keep[k - 1]]
                shortened += prm.beta2 * _angle(q[0] - o[0], q[1] - o[1], q[2] - o[2], d0, d1, d2)
        if shortened <= best:
            _adopt(T, prm, s, w, keep, split)
            m, best = _solution(T, s, prm, w, n_trees)
    _show(blocked, prm, s, w, m, best, prm.tighten > 0 and prm.beta2 == 0.0 and s.best < np.inf)
    s.n_path = m
    s.best = best
    if prm.prune and s.best < s.pruned_at * (1.0 - 0.005):
        _prune(T, s, n_trees, start, goal, prm)


@njit(cache=True)
def _show(blocked, prm, s, w, m, best, tighten):
    """Return the solution in ``w.path[:m]`` (cost ``best``) from now on, pulled tight first when ``tighten``,
    if it is cheaper than the one returned so far.

    Tightening works on a copy (``w.spare``): the trees and ``w.path`` keep the
    solution the search found, and every segment of the tightened path is checked
    again; if one fails, the untightened solution is the candidate.
    """
    cand, k, cost = w.path, m, best
    if tighten:
        spare = w.spare
        spare[:m] = w.path[:m]
        n, checks = point_shortcuts(blocked, spare, m, prm.tighten, s.iteration)
        s.checks += checks
        free = True
        for r in range(n - 1):
            s.checks += 1
            if not segment_free(blocked, spare[r], spare[r + 1]):
                free = False
                break
        length = prm.beta1 * prm.res * polyline_length(spare, n)
        if free and length < best:
            cand, k, cost = spare, n, length
    if cost < s.shown:
        w.shown[:k] = cand[:k]
        s.n_shown, s.shown = k, cost


@njit(cache=True)
def _prune(T, s, n_trees, start, goal, prm):
    """Branch and bound: kill nodes that cannot lead to a solution cheaper than ``c_best``."""
    pos, par, first, sib, nxt, cst, alive, count, head, cells, _ = T
    bound = s.best * (1.0 + 1e-9)
    for t in range(n_trees):
        target = goal if t == 0 else start
        for n in range(1, count[t]):
            if not alive[t, n]:
                continue
            d0, d1, d2 = pos[t, n, 0] - target[0], pos[t, n, 1] - target[1], pos[t, n, 2] - target[2]
            if cst[t, n] + prm.beta1 * prm.res * np.sqrt(d0 * d0 + d1 * d1 + d2 * d2) > bound:
                alive[t, n] = False
                s.live[t] -= 1
        for n in range(1, count[t]):
            if not alive[t, n] and alive[t, par[t, n]]:
                detach(T, t, n)
        rebuild_hash(T, t, s.cell)
    s.pruned_at = s.best


@njit(cache=True, inline="always")
def _reach_goal(blocked, T, new, goal, prm, s, w):
    """RRT*: add the goal under ``new`` when it is within a step and in sight, or reparent it when cheaper."""
    pos, par, first, sib, nxt, cst, alive, count, head, cells, _ = T
    h0, h1, h2 = goal[0] - pos[0, new, 0], goal[1] - pos[0, new, 1], goal[2] - pos[0, new, 2]
    if np.sqrt(h0 * h0 + h1 * h1 + h2 * h2) > prm.step:
        return
    g = s.goal_node
    via = cst[0, new] + edge_cost(T, START, new, goal, prm)
    if g >= 0 and via >= cst[0, g] * (1.0 - 1e-12):
        return
    s.checks += 1
    if not segment_free(blocked, pos[0, new], goal):
        return
    if g < 0:
        s.goal_node = add_node(T, START, goal, new, via, s.cell)
        s.live[0] += 1
    else:
        detach(T, START, g)
        attach(T, START, g, new)
        cst[0, g] = via
        _propagate(T, START, g, prm, w.stack)


@njit(cache=True, nogil=True)
def grow_rrt(blocked, T, params, state, w, start, goal, samples, n):
    """RRT* (Karaman & Frazzoli 2011) over ``samples[cursor:n]``; returns a code of this module.

    Parameters
    ----------
    blocked : ndarray of bool, shape (nx, ny, nz)
        Inflated occupancy.
    T : Trees
        Tree 0 is grown from ``start``.
    params, state : ndarray of :data:`PARAMS` and :data:`STATE`, shape (1,)
    w : Work
    start, goal : ndarray, shape (3,)
        End points, voxel coordinates.
    samples : ndarray, shape (>= n, 3)
        The sampler's buffer, voxel coordinates; one row per iteration.
    n : int
        Rows of ``samples`` that are valid.
    """
    pos, par, first, sib, nxt, cst, alive, count, head, cells, _ = T
    prm, s = params[0], state[0]
    while s.cursor < n:
        code = _service(T, prm, s)
        if code != CHUNK_DONE:
            return code
        x_rand = samples[s.cursor]
        s.cursor += 1
        s.iteration += 1
        new = extend(blocked, T, START, x_rand, goal, prm, s, w)
        if new < 0:
            continue
        _reach_goal(blocked, T, new, goal, prm, s, w)
        g = s.goal_node
        best = cst[0, g] if g >= 0 and alive[0, g] else np.inf
        if best < s.best * (1.0 - 1e-12):
            m = _root_path(T, START, g, w, NO_ROWS)
            _reverse(w, m)
            _accept(blocked, T, prm, s, w, m, m, best, start, goal, ONE_TREE)
            return IMPROVED
    return CHUNK_DONE


@njit(cache=True)
def _pair_cost(T, a, b, prm):
    """Cost of the path through node ``a`` of tree 0 and node ``b`` of tree 1."""
    pos, par, first, sib, nxt, cst, alive, count, head, cells, _ = T
    c = cst[0, a] + cst[1, b] + edge_cost(T, START, a, pos[1, b], prm)
    if prm.beta2 > 0.0 and par[1, b] >= 0:
        g = par[1, b]
        c += prm.beta2 * _angle(pos[1, b, 0] - pos[0, a, 0], pos[1, b, 1] - pos[0, a, 1], pos[1, b, 2] - pos[0, a, 2],
                                pos[1, g, 0] - pos[1, b, 0], pos[1, g, 1] - pos[1, b, 1], pos[1, g, 2] - pos[1, b, 2])
    return c


@njit(cache=True)
def _pair_best(T, s, prm):
    """Current cost of the connection between the trees (``inf`` when none)."""
    pos, par, first, sib, nxt, cst, alive, count, head, cells, _ = T
    a, b = s.pair[0], s.pair[1]
    if a < 0 or not alive[0, a] or not alive[1, b]:
        return np.inf
    return _pair_cost(T, a, b, prm)


@njit(cache=True)
def _connect(blocked, T, ta, new, prm, s, w):
    """B-RRT*: try the other tree's nodes near ``new`` in order of total cost; keep the first cheaper connection.

    Nodes whose connection cannot beat the bound are dropped as the near set is
    read (their cost without the turning term is already too high), so only the
    candidates that would be tried are sorted.
    """
    pos, par, first, sib, nxt, cst, alive, count, head, cells, _ = T
    tb = 1 - ta
    idx, keys = w.near, w.keys
    m = near(T, tb, pos[ta, new], near_radius(s.live[tb], prm), s.cell, idx)
    bound = min(s.best, _pair_best(T, s, prm)) * (1.0 - 1e-12)
    kept = 0
    for a in range(m):
        pa, pb = (new, idx[a]) if ta == 0 else (idx[a], new)
        d0, d1, d2 = pos[1, pb, 0] - pos[0, pa, 0], pos[1, pb, 1] - pos[0, pa, 1], pos[1, pb, 2] - pos[0, pa, 2]
        length = prm.beta1 * prm.res * np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
        c = cst[0, pa] + cst[1, pb] + length
        if c >= bound:
            continue
        idx[kept] = idx[a]
        keys[kept] = _pair_cost(T, pa, pb, prm) if prm.beta2 > 0.0 else c
        kept += 1
    m = kept
    for a in range(m):
        _next_smallest(keys, idx, a, m)
        if keys[a] >= bound:
            break
        s.checks += 1
        if segment_free(blocked, pos[ta, new], pos[tb, idx[a]]):
            s.pair[ta], s.pair[tb] = new, idx[a]
            return


@njit(cache=True, nogil=True)
def grow_birrt(blocked, T, params, state, w, start, goal, samples, n):
    """B-RRT* (Jordan & Perez 2013; PierGuard Alg. 4): the trees from ``start`` and ``goal`` extend in turn.

    Arguments as :func:`grow_rrt`; tree 1 is grown from ``goal``.
    """
    prm, s = params[0], state[0]
    while s.cursor < n:
        code = _service(T, prm, s)
        if code != CHUNK_DONE:
            return code
        ta = s.iteration % 2
        x_rand = samples[s.cursor]
        s.cursor += 1
        s.iteration += 1
        new = extend(blocked, T, ta, x_rand, start if ta == 1 else goal, prm, s, w)
        if new < 0:
            continue
        _connect(blocked, T, ta, new, prm, s, w)
        best = _pair_best(T, s, prm)
        if best < s.best * (1.0 - 1e-12):
            split = _root_path(T, START, s.pair[0], w, NO_ROWS)
            _reverse(w, split)
            m = _root_path(T, GOAL, s.pair[1], w, split)
            _accept(blocked, T, prm, s, w, m, split, best, start, goal, TWO_TREES)
            return IMPROVED
    return CHUNK_DONE
