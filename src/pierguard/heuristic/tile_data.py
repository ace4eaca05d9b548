"""Training samples for the native-resolution heuristic: tiles of large maps, as the tiled inference reads them.

A tile family's map ``k`` is one :data:`~pierguard.heuristic.tiles.TILE`-voxel tile of a
large source map: the source (shared by :data:`TILES_PER_SOURCE` consecutive maps)
is drawn from ``SeedSequence([seed, source])``, inflated by the spec's clearance, and
given :data:`ROUTES_PER_SOURCE` long problems; map ``k`` takes one of those problems'
coarse routes and one tile along it (:func:`pierguard.heuristic.tiles.tile_windows`),
exactly as :func:`~pierguard.heuristic.tiles.tiled_volume` places tiles. The sample's
start and goal are where the route enters and leaves the tile, moved to the nearest
free voxel of the tile; its label is the grid A* path between them inside the tile.
The tile is stored already inflated (its problem has clearance 0), with what lies
beyond the source map blocked, as at inference. Tiles of one source are all in the
same split (the test split holds every fifth source), so test tiles come from maps
never seen in training.
"""

from __future__ import annotations

import functools
from collections.abc import Callable

import numpy as np

from pierguard.errors import PierGuardError
from pierguard.heuristic.tiles import TILE, coarse_route, tile_blocked, tile_windows
from pierguard.problems.generate import sample_problems
from pierguard.problems.problem import Problem
from pierguard.world import scenes
from pierguard.world.grid import OccupancyGrid

TILES_PER_SOURCE = 16
"""Consecutive maps of a tile family cut from one source map."""
ROUTES_PER_SOURCE = 4
"""Long problems drawn on each source map; its tiles take their routes in turn."""
SNAP_REACH = 6
"""Voxels around a route point searched for the free voxel a sample's end point moves to."""


def _jetty(rng: np.random.Generator, spec) -> OccupancyGrid:
    return scenes.jetty(rng, length=float(rng.uniform(25.0, 40.0)), resolution=float(rng.choice([0.1, 0.15, 0.2])))


def _bents(rng: np.random.Generator, spec) -> OccupancyGrid:
    return scenes.pile_bents(rng, shape=(192, 96, 40), resolution=float(rng.choice([0.15, 0.25])))


def _boxes(rng: np.random.Generator, spec) -> OccupancyGrid:
    return scenes.random_map(rng, size=144, density=float(rng.choice([0.1, 0.3])), resolution=0.5)


TILE_SOURCES: dict[str, Callable[[np.random.Generator, object], OccupancyGrid]] = {
    "jetty_tiles": _jetty, "bents_tiles": _bents, "boxes_tiles": _boxes,
}
"""Tile families: name -> ``build(rng, spec)`` of a large source map (a short jetty at 0.1-0.2 m, pile bents at
0.15-0.25 m, 144^3 random boxes at 10 or 30 %)."""


def is_tile_family(name: str) -> bool:
    return name in TILE_SOURCES


def source_of(k: int) -> int:
    """The source map of tile-family map ``k``."""
    return k // TILES_PER_SOURCE


@functools.lru_cache(maxsize=2)
def _source(seed: int, source: int, family: str, clearance: float) -> tuple[np.ndarray, list[np.ndarray]]:
    """A source map's inflated voxels and the coarse routes of its problems (voxel coordinates)."""
    rng = np.random.default_rng(np.random.SeedSequence([seed, source, 7]))
    grid = TILE_SOURCES[family](rng, None)
    problems = sample_problems(grid, ROUTES_PER_SOURCE, rng, clearance=clearance, min_separation=0.5)
    blocked = problems[0].checker.blocked  # the problems share one inflation
    routes = []
    for problem in problems:
        route = coarse_route(blocked, grid.voxel_of(problem.start), grid.voxel_of(problem.goal))
        if route is not None and len(tile_windows(route)) > 1:
            routes.append(route)
    if not routes:
        raise PierGuardError(f"source map {source}: no route crosses two tiles")
    return blocked, routes


def _snap(blocked: np.ndarray, point: np.ndarray) -> np.ndarray | None:
    """The free voxel of ``blocked`` nearest ``point`` within :data:`SNAP_REACH` (ties: the first in C order)."""
    point = np.clip(point, 0, np.array(blocked.shape) - 1)
    lo = np.maximum(point - SNAP_REACH, 0)
    hi = np.minimum(point + SNAP_REACH + 1, np.array(blocked.shape))
    free = np.argwhere(~blocked[lo[0]:hi[0], lo[1]:hi[1], lo[2]:hi[2]]) + lo
    if len(free) == 0:
        return None
    return free[int(np.argmin(np.sum((free - point) ** 2, axis=1)))]


def tile_problem(family: str, seed: int, k: int, clearance: float, resolution: float = 1.0,
                 attempt: int = 0) -> Problem:
    """The labelled problem of tile-family map ``k``: its tile as an already inflated map, entry to exit.

    Raises
    ------
    PierGuardError
        When the drawn tile's end points have no free voxel near them or no path joins them inside the tile (the
        caller redraws with the next ``attempt``).
    """
    blocked, routes = _source(seed, source_of(k), family, clearance)
    rng = np.random.default_rng(np.random.SeedSequence([seed, k, 3, attempt]))
    route = routes[(k + attempt) % len(routes)]
    windows = tile_windows(route)
    lo, entry, exit_ = windows[int(rng.integers(len(windows)))]
    tile = tile_blocked(blocked, lo, TILE)
    start, goal = _snap(tile, entry), _snap(tile, exit_)
    if start is None or goal is None or np.array_equal(start, goal):
        raise PierGuardError(f"tile map {k}: no free end points")
    grid = OccupancyGrid(tile, resolution, metadata={"tile_of": int(source_of(k)), "tile_lo": lo.tolist()})
    problem = Problem(grid, grid.index_to_world(start), grid.index_to_world(goal), 0.0)
    problem.grid_path()  # raises NoPathError when the tile alone does not join them
    return problem
