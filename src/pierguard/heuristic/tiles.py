"""The heuristic at the map's own resolution: a coarse route picks the tiles, the network refines each tile.

The paper's network sees the whole map pooled to its ``g^3`` cube (Sec. IV.A), so on a
map of 10^7-10^8 voxels one network voxel spans many map voxels, wider than the gaps
between piles. Here the network reads tiles of :data:`TILE` map voxels a side, pooled
by ``TILE / g`` (2 for the shipped 32^3 network: the scale of the 64^3 maps it was
trained on):

1. **Coarse route.** The inflated map is reduced to cells of :data:`COARSE` voxels a
   side, a cell free when any of its voxels is (optimistic: a cell never closes a gap
   that the map leaves open), and grid A* joins the start's cell to the goal's.
2. **Tiles along it.** Each tile starts at a route point (the first at the start),
   placed ahead of it along the route's heading; the next starts at the last route
   point the tile holds :data:`MARGIN` voxels inside its faces, so consecutive tiles
   overlap and every route point lies in one.
3. **Refinement.** Each tile is encoded with its own end points (where the route enters
   and leaves it; the map's outside counts as blocked), all tiles in one batch.
4. **Region.** The free voxels of each tile at or above the model's threshold keep
   their probability; a voxel in two tiles keeps the larger. The start and goal voxels
   are always in. The result is sparse (:class:`SparseVolume`): memory and time follow
   the route's length, not the map's size.

Bound: a coarse route of ``k`` points gets at most ``k`` tiles (one per point; about
``L / (TILE - 2 MARGIN)`` for a straight route of ``L`` voxels), each costing one
``g^3`` inference, run :data:`BATCH` at a time, and ``TILE^3`` voxel reads; the coarse
map is one pass over the inflated map, once per map, and its search expands at most
``N / COARSE^3`` cells.
"""

from __future__ import annotations

import weakref

import numpy as np
from numba import njit

from pierguard.search.astar import astar
from pierguard.world.sparse import SparseVolume

TILE = 64
"""Map voxels along each edge of a tile."""
COARSE = 8
"""Map voxels along each edge of a coarse-route cell."""
MARGIN = 6
"""Voxels inside a tile's faces within which a route point counts as held by the tile."""
BATCH = 8
"""Tiles per inference call: bounds the network's working memory whatever the route's length."""


@njit(cache=True, nogil=True)
def _coarse_blocked(blocked, cell):
    """Cells (ceil(n / cell) per axis) blocked when every voxel of theirs inside the map is blocked.

    Each cell's scan stops at its first free voxel, so open water costs one read a cell.
    """
    nx, ny, nz = blocked.shape
    cx, cy, cz = (nx + cell - 1) // cell, (ny + cell - 1) // cell, (nz + cell - 1) // cell
    coarse = np.ones((cx, cy, cz), np.bool_)
    for a in range(cx):
        for b in range(cy):
            for c in range(cz):
                found = False
                for i in range(a * cell, min(a * cell + cell, nx)):
                    for j in range(b * cell, min(b * cell + cell, ny)):
                        for k in range(c * cell, min(c * cell + cell, nz)):
                            if not blocked[i, j, k]:
                                found = True
                                break
                        if found:
                            break
                    if found:
                        break
                coarse[a, b, c] = not found
    return coarse


_COARSE_MAPS: dict[int, tuple[weakref.ref, int, np.ndarray]] = {}


def coarse_map(blocked: np.ndarray, cell: int = COARSE) -> np.ndarray:
    """The coarse cells of ``blocked`` (see :func:`_coarse_blocked`), computed once per map array while it lives."""
    held = _COARSE_MAPS.get(id(blocked))
    if held is not None and held[0]() is blocked and held[1] == cell:
        return held[2]
    coarse = _coarse_blocked(blocked, cell)
    for key in [k for k, v in _COARSE_MAPS.items() if v[0]() is None]:
        del _COARSE_MAPS[key]
    _COARSE_MAPS[id(blocked)] = (weakref.ref(blocked), cell, coarse)
    return coarse


def coarse_route(blocked: np.ndarray, start: np.ndarray, goal: np.ndarray, cell: int = COARSE) -> np.ndarray | None:
    """The coarse A* route from voxel ``start`` to voxel ``goal`` (3,) of ``blocked`` (nx, ny, nz).

    Returns
    -------
    ndarray of float, shape (k, 3), or None
        Map voxel coordinates: ``start``, the centres of the route's cells (clipped to the map), ``goal``; None when
        even the optimistic coarse map joins them by no route.
    """
    coarse = coarse_map(blocked, cell)
    found = astar(coarse, np.asarray(start, np.int64) // cell, np.asarray(goal, np.int64) // cell)
    if not found.found:
        return None
    centres = np.minimum(found.path * cell + cell / 2.0, np.array(blocked.shape) - 0.5)
    return np.vstack([np.asarray(start, float) + 0.5, centres[1:-1], np.asarray(goal, float) + 0.5])


def tile_windows(route: np.ndarray, tile: int = TILE, margin: int = MARGIN) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """Tiles along a route (k, 3) of map voxel coordinates: ``(lo, local_start, local_goal)`` each, int64 (3,).

    Each tile is placed with its entry point :data:`MARGIN` voxels inside the face it enters by, on each axis the
    route runs along (centred on the others), so a tile spans up to ``tile - 2 * margin`` voxels of route.
    ``lo`` is the tile's first voxel (it may lie outside the map); the end points are voxel indices in the tile.
    """
    windows = []
    i = 0
    while True:
        entry = np.floor(route[i]).astype(np.int64)
        ahead = route[min(i + 1 + tile // COARSE, len(route) - 1)] - route[i]  # the heading over about a tile
        lo = entry - tile // 2
        runs = np.abs(ahead) > 0.25 * max(float(np.max(np.abs(ahead))), 1e-9)
        lo = np.where(runs & (ahead > 0), entry - margin, np.where(runs & (ahead < 0), entry - tile + margin + 1, lo))
        j = i
        while j + 1 < len(route) and np.all(route[j + 1] >= lo + margin) and np.all(route[j + 1] < lo + tile - margin):
            j += 1
        if j == i and j + 1 < len(route):  # a step longer than the tile: its end point clipped into the tile
            j = i + 1
            end = np.clip(np.floor(route[j]).astype(np.int64), lo, lo + tile - 1)
        else:
            end = np.floor(route[j]).astype(np.int64)
        windows.append((lo, entry - lo, end - lo))
        if j == len(route) - 1:
            return windows
        i = j


def tile_blocked(blocked: np.ndarray, lo: np.ndarray, tile: int = TILE) -> np.ndarray:
    """The tile (tile, tile, tile) of ``blocked`` from voxel ``lo``; what lies outside the map is blocked."""
    out = np.ones((tile, tile, tile), dtype=bool)
    a = np.maximum(lo, 0)
    b = np.minimum(lo + tile, np.array(blocked.shape))
    if np.all(b > a):
        out[tuple(slice(int(x - y), int(z - y)) for x, y, z in zip(a, lo, b))] = blocked[tuple(slice(int(x), int(z)) for x, z in zip(a, b))]
    return out


def tiled_volume(run, grid: int, blocked: np.ndarray, start: np.ndarray, goal: np.ndarray, threshold: float,
                 tile: int = TILE) -> SparseVolume | None:
    """The region of a network on the tiles along the coarse route (see the module notes).

    Parameters
    ----------
    run : callable
        ``run(e1, e2)`` -> probabilities (N, 1, g, g, g) for inputs (N, 1, g, g, g) float32.
    grid : int
        The network's cube edge ``g``; ``tile`` must be a multiple of it.
    blocked : ndarray of bool, shape (nx, ny, nz)
        The inflated map.
    start, goal : ndarray of int, shape (3,)
        Voxel indices of the end points.
    threshold : float
        Probability from which a voxel is in the region.

    Returns
    -------
    SparseVolume or None
        None when the coarse map joins the end points by no route.
    """
    from pierguard.heuristic.encoding import encode

    if tile % grid:
        raise ValueError(f"a tile of {tile} voxels is not a multiple of the network's {grid}")
    start, goal = np.asarray(start, np.int64), np.asarray(goal, np.int64)
    route = coarse_route(blocked, start, goal)
    if route is None:
        return None
    windows = tile_windows(route, tile)
    tiles = [tile_blocked(blocked, lo, tile) for lo, _, _ in windows]
    inputs = [encode(t, s, g, grid) for t, (_, s, g) in zip(tiles, windows)]
    e1, e2 = (np.stack([x[n] for x in inputs]) for n in (0, 1))
    probability = np.concatenate([run(e1[b:b + BATCH], e2[b:b + BATCH])[:, 0] for b in range(0, len(e1), BATCH)])
    flats, weights = [], []
    for (lo, _, _), t, p in zip(windows, tiles, probability):
        found_flat, found_weight = _tile_region(np.ascontiguousarray(p, np.float32), t, np.asarray(lo, np.int64),
                                                np.array(blocked.shape, np.int64), np.float32(threshold))
        flats.append(found_flat)
        weights.append(found_weight)
    for end in (start, goal):
        flats.append(np.array([np.ravel_multi_index(tuple(end), blocked.shape)]))
        weights.append(np.array([threshold], np.float32))
    flat, weight = np.concatenate(flats), np.concatenate(weights)
    order = np.argsort(flat, kind="stable")
    flat, weight = flat[order], weight[order]
    first = np.flatnonzero(np.concatenate([[True], flat[1:] != flat[:-1]]))
    flat, weight = flat[first], np.maximum.reduceat(weight, first)  # a voxel in two tiles keeps the larger weight
    return SparseVolume(tuple(blocked.shape), flat, weight, len(windows))


@njit(cache=True, nogil=True)
def _tile_region(probability, tile, lo, shape, threshold):
    """Flat map indices (int64) and weights (float32) of the tile's free voxels whose network voxel (the block of
    ``tile / g`` voxels holding it) has ``probability >= threshold``; voxels outside the map are blocked in ``tile``.

    A network voxel below the threshold skips its whole block unread."""
    g = probability.shape[0]
    scale = tile.shape[0] // g
    above = 0
    for a in range(g):
        for b in range(g):
            for c in range(g):
                if probability[a, b, c] >= threshold:
                    above += 1
    flat = np.empty(above * scale ** 3, np.int64)
    weight = np.empty(above * scale ** 3, np.float32)
    m = 0
    for a in range(g):
        for b in range(g):
            for c in range(g):
                p = probability[a, b, c]
                if p < threshold:
                    continue
                for i in range(a * scale, a * scale + scale):
                    for j in range(b * scale, b * scale + scale):
                        row = ((lo[0] + i) * shape[1] + (lo[1] + j)) * shape[2] + lo[2]
                        for k in range(c * scale, c * scale + scale):
                            if not tile[i, j, k]:
                                flat[m] = row + k
                                weight[m] = p
                                m += 1
    return flat[:m], weight[:m]
