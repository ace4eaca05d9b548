"""Seeded sampling of start/goal problems on a map, with a ``hard`` filter.

Start and goal are voxel centres drawn from the largest 6-connected component of
the inflated free space (so A* always joins them) and at least ``min_separation``
of the map's diagonal apart. A ``hard`` problem also has its straight line blocked
and an estimate of the continuous optimum at least ``min_detour`` longer than the
straight line. The default estimate is the shortcut A* path (grid A* alone runs
4-8 % long, which would overstate the detour); shortcut A* still runs up to several
per cent long, so benchmarks pass a planner-based estimate
(:func:`pierguard.bench.reference.estimate_optimum`).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from scipy import ndimage

from pierguard.errors import PierGuardError
from pierguard.problems.problem import DEFAULT_CLEARANCE, Problem
from pierguard.world.grid import OccupancyGrid


def _largest_free_component(blocked: np.ndarray) -> np.ndarray:
    labels, count = ndimage.label(~blocked)
    if count == 0:
        return np.empty((0, 3), np.int64)
    sizes = np.bincount(labels.reshape(-1))[1:]
    return np.argwhere(labels == 1 + int(np.argmax(sizes)))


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
    inflated = probe.checker.inflated
    cells = _largest_free_component(inflated.occupancy)
    lo, hi = grid.bounds
    if edge_margin > 0:
        centres = grid.index_to_world(cells)
        cells = cells[np.all((centres >= lo + edge_margin) & (centres <= hi - edge_margin), axis=1)]
    need = min_separation * float(np.linalg.norm(hi - lo))
    label = grid.metadata.get("name") or grid.metadata.get("generator") or "map"
    problems: list[Problem] = []
    for index in range(count):
        for _ in range(max_tries):
            if len(cells) < 2:
                break
            start, goal = grid.index_to_world(cells[rng.choice(len(cells), size=2, replace=False)])
            straight = float(np.linalg.norm(goal - start))
            if straight < need:
                continue
            candidate = probe.with_endpoints(start, goal, f"{label}-{index}")
            blocked_line = not probe.checker.segment_free(start, goal)
            if hard and not blocked_line:
                continue
            found = candidate.grid_path()
            if hard and found.cost < (1.0 + min_detour) * straight:
                continue
            estimate = found.cost if optimum is None or not hard else min(found.cost, optimum(candidate))
            if hard and estimate < (1.0 + min_detour) * straight:
                continue
            candidate.metadata.update(
                straight_line=straight, astar_cost=found.grid_cost, shortcut_cost=found.cost, line_blocked=blocked_line,
                optimum_estimate=estimate,
            )
            problems.append(candidate)
            break
        else:
            raise PierGuardError(f"no {'hard ' if hard else ''}problem found on {label} in {max_tries} tries")
        if len(problems) <= index:
            raise PierGuardError(f"{label}: too little free space for a problem with {clearance:g} m clearance")
    return problems
