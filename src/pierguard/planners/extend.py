"""The extension kernel shared by both strategies: steer, choose the parent, rewire (PierGuard Alg. 3).

Also the edge cost of Eq. 2, the near set (the RRT* ball or the k nearest) and the
RRT* constants; see :mod:`pierguard.planners.core` for the choices made.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from pierguard.collision.traversal import point_free, segment_free
from pierguard.planners.tree import add_node, attach, detach, near, nearest


@njit(cache=True, inline="always")
def angle(u0, u1, u2, v0, v1, v2):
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
        c += prm.beta2 * angle(pos[t, a, 0] - pos[t, g, 0], pos[t, a, 1] - pos[t, g, 1], pos[t, a, 2] - pos[t, g, 2],
                                d0, d1, d2)
    return c


@njit(cache=True)
def propagate(T, t, root, prm, stack):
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
def next_smallest(keys, items, a, m):
    """Swap the smallest of ``keys[a:m]`` (the first of equals) and its item into position ``a``; return the
    position it came from.

    Walking a near set in cost order this way costs O(m) per candidate tried, and
    usually one or two are tried; a full sort, O(m^2) as an insertion sort, would
    dominate an iteration in a dense near set (a focused sampler late in a run puts
    hundreds of nodes in the ball).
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
def _near_set(T, t, p, nn, prm, s, w):
    """Near set of ``p`` in tree ``t`` (ball or k-nearest) with ``nn`` included, in ``w.near``; returns its size."""
    pos, par, first, sib, nxt, cst, alive, count, head, cells, _ = T
    live, cell, idx, scratch = s.live[t], s.cell, w.near, w.keys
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
def extend(blocked, T, t, x_rand, prm, s, w):
    """Steer tree ``t`` towards ``x_rand``, add the new node under its best parent and rewire around it.

    A steered point in a blocked voxel ends the extension at once (every segment to
    it would be blocked, so the trees are those of checking each candidate). The
    near set is walked in order of cost-to-come through each candidate; the
    first collision-free parent whose cost plus ``beta1`` times the distance to
    the other tree's root ``w.ends[1 - t]`` beats ``c_best`` is taken (Alg. 3, l. 1-17), then near nodes are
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
    m = _near_set(T, t, x_new, nn, prm, s, w)
    for a in range(m):
        n = idx[a]
        e0, e1, e2 = x_new[0] - pos[t, n, 0], x_new[1] - pos[t, n, 1], x_new[2] - pos[t, n, 2]
        lengths[a] = prm.beta1 * prm.res * np.sqrt(e0 * e0 + e1 * e1 + e2 * e2)
        keys[a] = cst[t, n] + (lengths[a] if prm.beta2 == 0.0 else edge_cost(T, t, n, x_new, prm))
        flags[a] = 0
    target = w.ends[1 - t]
    h0, h1, h2 = target[0] - x_new[0], target[1] - x_new[1], target[2] - x_new[2]
    to_go = prm.beta1 * prm.res * np.sqrt(h0 * h0 + h1 * h1 + h2 * h2)
    chosen = -1
    for a in range(m):
        b = next_smallest(keys, idx, a, m)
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
            propagate(T, t, n, prm, w.stack)
            s.rewires += 1
    return new
