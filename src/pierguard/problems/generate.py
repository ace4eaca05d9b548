"""Seeded sampling of start/goal problems on a map, with a ``hard`` filter.

Start and goal are voxel centres drawn from the largest 6-connected component of
the inflated free space (so A* always joins them) and at least ``min_separation``
of the map's diagonal apart. A ``hard`` problem also has its straight line blocked
and an estimate of the continuous optimum at least ``min_detour`` longer than the
straight line. The default estimate is the shortcut A* path (a 26-connected grid path
runs long of the straight line it follows, which would overstate the detour); shortcut A* still runs up to several
per cent long, so benchmarks pass a planner-based estimate
(:func:`pierguard.bench.reference.estimate_optimum`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from pierguard.errors import PierGuardError
from pierguard.problems.cells import MaskCells
from pierguard.problems.problem import DEFAULT_CLEARANCE, Problem
from pierguard.world.grid import OccupancyGrid, check_grid_size

COMPONENT_BYTES_PER_VOXEL = 6
"""Peak bytes a voxel costs while the largest body of free water is found (int32 labels, two masks); one byte a
voxel stays (:class:`~pierguard.problems.cells.MaskCells`)."""
SPREAD_CANDIDATES = 65536
"""Goals a spread draw considers for one start (a random subset of the free water)."""


def _largest_free_component(blocked: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The largest 6-connected body of free voxels as a mask (nx, ny, nz) and its bounding box's edge lengths in
    voxels, shape (3,)."""
    check_grid_size(blocked.shape, "labelling the map's free water", COMPONENT_BYTES_PER_VOXEL)
    labels, count = ndimage.label(~blocked)
    if count == 0:
        return np.zeros(blocked.shape, bool), np.zeros(3)
    sizes = np.bincount(labels.reshape(-1))[1:]
    best = int(np.argmax(sizes))
    box = ndimage.find_objects(labels, max_label=best + 1)[best]
    return labels == best + 1, np.array([b.stop - b.start for b in box], dtype=np.float64)


def _inside(grid: OccupancyGrid, margin: float) -> tuple[slice, slice, slice]:
    """The voxels whose centres lie at least ``margin`` metres inside every face of ``grid``, as slices."""
    lo, hi = grid.bounds
    centres = [grid.origin[a] + grid.resolution * (np.arange(n) + 0.5) for a, n in enumerate(grid.shape)]
    keep = [np.flatnonzero((c >= lo[a] + margin) & (c <= hi[a] - margin)) for a, c in enumerate(centres)]
    return tuple(slice(int(k[0]), int(k[-1]) + 1) if len(k) else slice(0, 0) for k in keep)


def _spread_pair(cells: MaskCells, shape, rng: np.random.Generator, need: float) -> np.ndarray | None:
    """Two voxel indices (2, 3) of ``cells`` at least ``need`` voxel edges apart: a start, then a goal among a random
    subset of the water far enough from it (None when that subset holds none)."""
    start = np.array(np.unravel_index(cells[rng.integers(len(cells))], shape))
    subset = cells[rng.integers(len(cells), size=min(len(cells), SPREAD_CANDIDATES))]
    points = np.stack(np.unravel_index(subset, shape), axis=1)
    far = points[np.sum((points - start) ** 2, axis=1) >= need * need]
    return None if len(far) == 0 else np.stack([start, far[rng.integers(len(far))]])


@dataclass
class _Draw:
    """What one :func:`sample_problems` call draws from, and the separation it needs so far."""

    grid: OccupancyGrid
    probe: Problem
    cells: MaskCells
    extent: np.ndarray
    rng: np.random.Generator
    need: float
    label: str
    hard: bool
    min_separation: float
    min_detour: float
    optimum: Callable[[Problem], float] | None
    spread: bool = False
    """Set once the map's diagonal proved too long a separation for its water."""


def _endpoints(d: _Draw) -> tuple[np.ndarray, np.ndarray] | None:
    """A candidate start and goal (metres), or None when a spread draw found no goal far enough."""
    grid = d.grid
    if d.spread:
        pair = _spread_pair(d.cells, grid.shape, d.rng, d.need / grid.resolution)
        if pair is None:
            return None
        start, goal = grid.index_to_world(pair)
        return start, goal
    flat = d.cells[d.rng.choice(len(d.cells), size=2, replace=False)]
    start, goal = grid.index_to_world(np.stack(np.unravel_index(flat, grid.shape), axis=1))
    return start, goal


def _candidate(d: _Draw, index: int) -> Problem | None:
    """Problem ``index`` from one candidate pair, or None when the pair fails the separation or the hard test."""
    ends = _endpoints(d)
    if ends is None:
        return None
    start, goal = ends
    straight = float(np.linalg.norm(goal - start))
    if straight < d.need:
        return None
    candidate = d.probe.with_endpoints(start, goal, f"{d.label}-{index}")
    blocked_line = not d.probe.checker.segment_free(start, goal)
    if d.hard and not blocked_line:
        return None
    found = candidate.grid_path()
    if d.hard and found.cost < (1.0 + d.min_detour) * straight:
        return None
    estimate = found.cost if d.optimum is None or not d.hard else min(found.cost, d.optimum(candidate))
    if d.hard and estimate < (1.0 + d.min_detour) * straight:
        return None
    candidate.metadata.update(
        separation_m=d.need, straight_line=straight, astar_cost=found.grid_cost, shortcut_cost=found.cost,
        line_blocked=blocked_line, optimum_estimate=estimate,
    )
    return candidate


def _draw_one(d: _Draw, index: int, max_tries: int, clearance: float) -> Problem:
    """Problem ``index``: candidates until one passes, measuring the water instead of the map after ``max_tries``."""
    for attempt in range(max_tries if d.spread else 2 * max_tries):
        if len(d.cells) < 2:
            raise PierGuardError(f"{d.label}: too little free space for a problem with {clearance:g} m clearance")
        if attempt == max_tries and not d.spread:  # no pair that far apart in max_tries: measure the water instead
            d.spread = True
            d.need = min(d.need, d.min_separation * d.grid.resolution * float(np.linalg.norm(d.extent)))
        candidate = _candidate(d, index)
        if candidate is not None:
            return candidate
    raise PierGuardError(f"no {'hard ' if d.hard else ''}problem found on {d.label} in {max_tries} tries")


def sample_problems(
    grid: OccupancyGrid,
    count: int,
    rng: int | np.random.Generator | None = None,
    *,
    clearance: float = DEFAULT_CLEARANCE,
    hard: bool = False,
    min_separation: float = 0.5,
    min_detour: float = 0.02,
    max_tries: int = 200,
    optimum: Callable[[Problem], float] | None = None,
    edge_margin: float = 0.0,
) -> list[Problem]:
    """Draw ``count`` problems on ``grid``.

    Parameters
    ----------
    grid : OccupancyGrid
        Raw map.
    count : int
        Number of problems.
    rng : int or Generator, optional
        Seed; the same seed gives the same problems.
    clearance : float
        Robot radius plus margin, metres.
    hard : bool
        Keep only problems whose straight line is blocked and whose optimum estimate
        is at least ``1 + min_detour`` times the straight line.
    min_separation : float
        Minimum start-goal distance as a fraction of the map's diagonal.
    min_detour : float
        Relative detour a hard problem needs.
    max_tries : int
        Candidate pairs tried per problem before giving up.
    optimum : callable, optional
        Optimum estimate of a candidate (metres) for the ``hard`` test; the shortcut A*
        cost when omitted. It is recorded as ``metadata["optimum_estimate"]``.
    edge_margin : float
        Keep end points at least this many metres inside the map's faces, so that a
        vehicle's hull placed there lies inside the mapped box.

    Returns
    -------
    list of Problem
        Each with ``name`` ``"<map>-<index>"`` and hardness figures in ``metadata``.

    Raises
    ------
    PierGuardError
        When no suitable problem is found within ``max_tries`` candidates.
    """
    rng = np.random.default_rng(rng)
    probe = Problem(grid, grid.index_to_world(np.zeros(3)), grid.index_to_world(np.zeros(3)), clearance)
    water, extent = _largest_free_component(probe.checker.inflated.occupancy)
    lo, hi = grid.bounds
    if edge_margin > 0:
        inside = np.zeros_like(water)
        inside[_inside(grid, edge_margin)] = True
        water &= inside
    label = grid.metadata.get("name") or grid.metadata.get("generator") or "map"
    draw = _Draw(grid, probe, MaskCells(water), extent, rng, min_separation * float(np.linalg.norm(hi - lo)), label,
                 hard, min_separation, min_detour, optimum)
    return [_draw_one(draw, index, max_tries, clearance) for index in range(count)]
