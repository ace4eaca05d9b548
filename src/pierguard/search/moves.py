"""The 26-connected voxel graph shared by the grid searches: moves, their costs, and which moves a voxel's
neighbourhood allows (no corner cutting; see :mod:`pierguard.search.astar`)."""

from __future__ import annotations

import numpy as np
from numba import njit

from pierguard.search.open_list import uindex as _u

SQRT2 = np.sqrt(2.0)
SQRT3 = np.sqrt(3.0)


def _moves() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The 26 moves, their costs and the bit masks of their bounding boxes.

    Bit ``(di + 1) * 9 + (dj + 1) * 3 + (dk + 1)`` stands for neighbour ``(di, dj, dk)``.
    """
    deltas, costs, masks = [], [], []
    for di in (-1, 0, 1):
        for dj in (-1, 0, 1):
            for dk in (-1, 0, 1):
                if di == dj == dk == 0:
                    continue
                mask = 0
                for a in sorted({0, di}):
                    for b in sorted({0, dj}):
                        for c in sorted({0, dk}):
                            mask |= 1 << ((a + 1) * 9 + (b + 1) * 3 + (c + 1))
                deltas.append((di, dj, dk))
                costs.append(np.sqrt(abs(di) + abs(dj) + abs(dk)))
                masks.append(mask)
    return np.array(deltas, np.int64), np.array(costs, np.float64), np.array(masks, np.int64)


MOVES, MOVE_COSTS, MOVE_MASKS = _moves()


@njit(cache=True)
def flat_offsets(sx, sy):
    """Flat index steps of a C-ordered grid with strides ``sx``, ``sy``, 1: ``(offsets, box)``, the 26 moves
    (int64 (26,), in :data:`MOVES` order) and the 27 voxels of the 3x3x3 box (int64 (27,), bit order of
    :data:`MOVE_MASKS`)."""
    offsets = np.empty(26, np.int64)
    for m in range(26):
        offsets[m] = MOVES[m, 0] * sx + MOVES[m, 1] * sy + MOVES[m, 2]
    box = np.empty(27, np.int64)
    for a in range(3):
        for b in range(3):
            for c in range(3):
                box[a * 9 + b * 3 + c] = (a - 1) * sx + (b - 1) * sy + (c - 1)
    return offsets, box


@njit(cache=True, inline="always")
def free_box(blocked, node, i, j, k, shape, box):
    """Bit ``(a + 1) * 9 + (b + 1) * 3 + (c + 1)`` set where voxel ``(i + a, j + b, k + c)``
    is inside the grid and free."""
    nx, ny, nz = shape
    free = 0
    if 0 < i < nx - 1 and 0 < j < ny - 1 and 0 < k < nz - 1:
        for b in range(27):
            free |= np.int64(blocked[_u(node + box[b])] ^ 1) << b
        return free
    for a in range(3):
        if 0 <= i + a - 1 < nx:
            for b in range(3):
                if 0 <= j + b - 1 < ny:
                    for c in range(3):
                        if 0 <= k + c - 1 < nz:
                            bit = a * 9 + b * 3 + c
                            free |= np.int64(blocked[_u(node + box[bit])] ^ 1) << bit
    return free


def grid_ends(blocked: np.ndarray, start: np.ndarray, goal: np.ndarray) -> tuple[np.ndarray, list[tuple[int, int, int]]]:
    """``blocked`` as a C-ordered bool array and ``[start, goal]`` as voxel index tuples.

    Raises
    ------
    ValueError
        If ``start`` or ``goal`` is outside the grid or blocked.
    """
    blocked = np.ascontiguousarray(blocked, dtype=bool)
    ends = []
    for label, point in (("start", start), ("goal", goal)):
        p = tuple(int(v) for v in np.asarray(point, dtype=np.int64).reshape(3))
        if not all(0 <= v < n for v, n in zip(p, blocked.shape)) or blocked[p]:
            raise ValueError(f"{label} voxel {p} is outside the grid or blocked")
        ends.append(p)
    return blocked, ends
