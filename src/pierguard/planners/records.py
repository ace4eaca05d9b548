"""The named records and buffers of a tree run, as the compiled kernels take them.

:data:`PARAMS` holds a run's fixed parameters and :data:`STATE` its mutable state (one
record each, in an array of shape (1,)); :class:`Work` holds the scratch buffers of the
trees' capacity. See :mod:`pierguard.planners.core` for how the kernels use them.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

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
    ends : ndarray of float64, shape (2, 3)
        The roots of trees 0 and 1: start and goal, voxel coordinates (tree ``t`` extends towards ``ends[1 - t]``).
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
    ends: np.ndarray

    @classmethod
    def empty(cls, capacity: int, ends: np.ndarray | None = None) -> Work:
        """Buffers for trees of ``capacity`` nodes between ``ends`` (2, 3), start then goal (zeros by default)."""
        rows = 2 * capacity + 2
        return cls(np.zeros((rows, 3)), np.zeros(capacity, np.int64), np.zeros(capacity),
                   np.zeros(capacity, np.int8), np.zeros(capacity), np.zeros(capacity, np.int64), np.zeros(3),
                   np.zeros(rows, np.int64), np.zeros((rows, 3)), np.zeros((rows, 3)),
                   np.zeros((2, 3)) if ends is None else np.array(ends, np.float64).reshape(2, 3))
