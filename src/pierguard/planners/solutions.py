"""Solution bookkeeping of a tree run: read a solution off the trees, shortcut and adopt it, tighten the
path returned, and prune by branch and bound (see :mod:`pierguard.planners.core`)."""

from __future__ import annotations

import numpy as np
from numba import njit

from pierguard.collision.traversal import segment_free
from pierguard.planners.extend import angle, edge_cost, propagate
from pierguard.planners.records import GOAL, NO_ROWS, ONE_TREE, START, TWO_TREES
from pierguard.planners.tree import attach, detach, rebuild_hash
from pierguard.search.shortcut import point_shortcuts, polyline_length, sight_indices


@njit(cache=True)
def reverse_rows(w, m):
    """Reverse the first ``m`` rows of ``w.path`` and ``w.nodes``."""
    path, nodes = w.path, w.nodes
    for a in range(m // 2):
        b = m - 1 - a
        for c in range(3):
            path[a, c], path[b, c] = path[b, c], path[a, c]
        nodes[a], nodes[b] = nodes[b], nodes[a]


@njit(cache=True)
def root_path(T, t, n, w, m):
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
def pair_cost(T, a, b, prm):
    """Cost of the path through node ``a`` of tree 0 and node ``b`` of tree 1."""
    pos, par, first, sib, nxt, cst, alive, count, head, cells, _ = T
    c = cst[0, a] + cst[1, b] + edge_cost(T, START, a, pos[1, b], prm)
    if prm.beta2 > 0.0 and par[1, b] >= 0:
        g = par[1, b]
        c += prm.beta2 * angle(pos[1, b, 0] - pos[0, a, 0], pos[1, b, 1] - pos[0, a, 1], pos[1, b, 2] - pos[0, a, 2],
                                pos[1, g, 0] - pos[1, b, 0], pos[1, g, 1] - pos[1, b, 1], pos[1, g, 2] - pos[1, b, 2])
    return c


@njit(cache=True)
def pair_best(T, s, prm):
    """Current cost of the connection between the trees (``inf`` when none)."""
    pos, par, first, sib, nxt, cst, alive, count, head, cells, _ = T
    a, b = s.pair[0], s.pair[1]
    if a < 0 or not alive[0, a] or not alive[1, b]:
        return np.inf
    return pair_cost(T, a, b, prm)


@njit(cache=True)
def _solution(T, s, prm, w, n_trees):
    """Write the trees' current solution into ``w.path`` (start first); return its rows and cost."""
    if n_trees == 1:
        m = root_path(T, START, s.goal_node, w, NO_ROWS)
        reverse_rows(w, m)
        return m, T.cost[0, s.goal_node]
    m = root_path(T, START, s.pair[0], w, NO_ROWS)
    reverse_rows(w, m)
    return root_path(T, GOAL, s.pair[1], w, m), pair_cost(T, s.pair[0], s.pair[1], prm)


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
    propagate(T, t, n, prm, w.stack)
    s.rewires += 1


@njit(cache=True)
def accept(blocked, T, prm, s, w, m, split, best):
    """Record the solution in ``w.path[:m]`` (rows below ``split`` from tree 0, all of them from a single tree) of cost
    ``best``: shortcut it (RBI-RRT*) and prune when enabled. The solution's three figures stay flat arguments: they
    are not the run's state until accepted."""
    n_trees = ONE_TREE if split == m else TWO_TREES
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
                shortened += prm.beta2 * angle(q[0] - o[0], q[1] - o[1], q[2] - o[2], d0, d1, d2)
        if shortened <= best:
            _adopt(T, prm, s, w, keep, split)
            m, best = _solution(T, s, prm, w, n_trees)
    _show(blocked, prm, s, w, m, best, prm.tighten > 0 and prm.beta2 == 0.0 and s.best < np.inf)
    s.n_path = m
    s.best = best
    if prm.prune and s.best < s.pruned_at * (1.0 - 0.005):
        _prune(T, s, n_trees, w.ends, prm)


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
def _prune(T, s, n_trees, ends, prm):
    """Branch and bound: kill nodes that cannot lead to a solution cheaper than ``c_best``."""
    pos, par, first, sib, nxt, cst, alive, count, head, cells, _ = T
    bound = s.best * (1.0 + 1e-9)
    for t in range(n_trees):
        target = ends[1 - t]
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
