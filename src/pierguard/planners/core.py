"""The compiled RRT* iteration shared by every planner (PierGuard paper, Alg. 1-4).

One shared kernel, :func:`extend`, steers a tree towards a sample, chooses the
parent and rewires; one loop per strategy (:func:`grow_rrt`, :func:`grow_birrt`)
consumes a buffer of samples that the caller's sampler filled, and returns when
the buffer is spent, the best solution improves (so the sampler can refill for
the new cost), the trees are full, or the spatial hash needs finer cells. All
state lives in named arrays owned by the caller (:class:`Work`, the records
:data:`PARAMS` and :data:`STATE`), so a run is resumable and the caller can time
events. The core never knows which sampler it runs. This module holds the two loops
and B-RRT*'s connection; the records live in :mod:`~pierguard.planners.records`, the
extension in :mod:`~pierguard.planners.extend`, and the solution bookkeeping (adopting,
tightening, pruning) in :mod:`~pierguard.planners.solutions`. Positions are voxel
coordinates; costs are metres:

``c(x1, x2) = beta1 * |x2 - x1| + beta2 * angle(v1, x2 - x1)`` (paper Eq. 2),

with ``v1`` the direction of the edge into ``x1`` (no turning term at a root).
With ``beta2 = 0`` this is path length.

Choices where the papers leave details open (used by every planner alike):

* the near set is the RRT* ball of radius ``min(step, gamma (log n / n)^(1/3))``
  (Karaman & Frazzoli 2011, Thm. 38; PierGuard Lemma 2), or ``k = k_rrt log n``
  nearest neighbours, always including the nearest node. ``gamma`` comes from the
  free space's measure for every planner, not from the informed set's or a heuristic
  region's (as Informed RRT* allows), because the smaller ball slows convergence;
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
  itself is the untightened recipe's. The trees do not hold the tightened path (as a
  chain of nodes): that would keep a run in the class of its first tightened path, whose
  cost the trees would then have to beat from other classes untightened. The first solution is
  returned as found, so the initial time is the strategy's own.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from pierguard.collision.traversal import segment_free
from pierguard.planners.extend import edge_cost, extend, gamma_for, near_radius, next_smallest, propagate
from pierguard.planners.records import (
    CHUNK_DONE,
    FULL,
    GOAL,
    IMPROVED,
    NO_ROWS,
    PARAMS,
    REHASH,
    START,
    STATE,
    Work,
)
from pierguard.planners.solutions import accept, pair_best, pair_cost, reverse_rows, root_path
from pierguard.planners.tree import add_node, attach, detach, near

__all__ = ["CHUNK_DONE", "FULL", "GOAL", "IMPROVED", "PARAMS", "REHASH", "START", "STATE", "Work", "edge_cost",
           "extend", "gamma_for", "grow_birrt", "grow_rrt", "near_radius"]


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
def _reach_goal(blocked, T, new, prm, s, w):
    """RRT*: add the goal under ``new`` when it is within a step and in sight, or reparent it when cheaper."""
    pos, par, first, sib, nxt, cst, alive, count, head, cells, _ = T
    goal = w.ends[1]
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
        propagate(T, START, g, prm, w.stack)


@njit(cache=True, nogil=True)
def grow_rrt(blocked, T, params, state, w, samples, n):
    """RRT* (Karaman & Frazzoli 2011) over ``samples[cursor:n]``; returns a code of this module.

    Parameters
    ----------
    blocked : ndarray of bool, shape (nx, ny, nz)
        Inflated occupancy.
    T : Trees
        Tree 0 is grown from the start, ``w.ends[0]``.
    params, state : ndarray of :data:`PARAMS` and :data:`STATE`, shape (1,)
    w : Work
        Its ``ends`` hold the start and the goal.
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
        new = extend(blocked, T, START, x_rand, prm, s, w)
        if new < 0:
            continue
        _reach_goal(blocked, T, new, prm, s, w)
        g = s.goal_node
        best = cst[0, g] if g >= 0 and alive[0, g] else np.inf
        if best < s.best * (1.0 - 1e-12):
            m = root_path(T, START, g, w, NO_ROWS)
            reverse_rows(w, m)
            accept(blocked, T, prm, s, w, m, m, best)
            return IMPROVED
    return CHUNK_DONE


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
    bound = min(s.best, pair_best(T, s, prm)) * (1.0 - 1e-12)
    kept = 0
    for a in range(m):
        pa, pb = (new, idx[a]) if ta == 0 else (idx[a], new)
        d0, d1, d2 = pos[1, pb, 0] - pos[0, pa, 0], pos[1, pb, 1] - pos[0, pa, 1], pos[1, pb, 2] - pos[0, pa, 2]
        length = prm.beta1 * prm.res * np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
        c = cst[0, pa] + cst[1, pb] + length
        if c >= bound:
            continue
        idx[kept] = idx[a]
        keys[kept] = pair_cost(T, pa, pb, prm) if prm.beta2 > 0.0 else c
        kept += 1
    m = kept
    for a in range(m):
        next_smallest(keys, idx, a, m)
        if keys[a] >= bound:
            break
        s.checks += 1
        if segment_free(blocked, pos[ta, new], pos[tb, idx[a]]):
            s.pair[ta], s.pair[tb] = new, idx[a]
            return


@njit(cache=True, nogil=True)
def grow_birrt(blocked, T, params, state, w, samples, n):
    """B-RRT* (Jordan & Perez 2013; PierGuard Alg. 4): the trees from the start and the goal extend in turn.

    Arguments as :func:`grow_rrt`; tree 1 is grown from the goal, ``w.ends[1]``.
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
        new = extend(blocked, T, ta, x_rand, prm, s, w)
        if new < 0:
            continue
        _connect(blocked, T, ta, new, prm, s, w)
        best = pair_best(T, s, prm)
        if best < s.best * (1.0 - 1e-12):
            split = root_path(T, START, s.pair[0], w, NO_ROWS)
            reverse_rows(w, split)
            m = root_path(T, GOAL, s.pair[1], w, split)
            accept(blocked, T, prm, s, w, m, split, best)
            return IMPROVED
    return CHUNK_DONE
