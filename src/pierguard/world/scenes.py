"""Seeded generators of the paper's scenes and of the scalability maps, and the scene registry.

The paper's map 1 and map 2, the scalability study's random boxes and the demo pier
live here; the generalisation families in :mod:`pierguard.world.families`, the jetty
in :mod:`pierguard.world.jetty`, and the canvas they draw on (with the scaling from
the paper's units) in :mod:`pierguard.world.canvas`. :data:`SCENES` registers them all.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from pierguard.errors import InputError
from pierguard.registry import Registry
from pierguard.world.canvas import (  # noqa: F401  (the canvas's names stay importable from here)
    CYLINDERS_PER_UNIT2,
    DECK_UNDERSIDE_UNITS,
    DEFAULT_RESOLUTION,
    DEFAULT_SHAPE,
    PAPER_DEPTH_UNITS,
    PAPER_WIDTH_UNITS,
    _Canvas,
    _check_shape,
    _clutter,
    _cylinder_count,
    _pier,
    _seabed,
    _unit_field,
)
from pierguard.world.families import fender_rows, pile_bents, sheet_wall
from pierguard.world.grid import OccupancyGrid
from pierguard.world.jetty import jetty, jetty_shape


def map1(
    rng: int | np.random.Generator | None = None,
    *,
    shape: tuple[int, int, int] = DEFAULT_SHAPE,
    resolution: float = DEFAULT_RESOLUTION,
) -> OccupancyGrid:
    """The paper's first scenario: cylinders on a flat seabed (Sec. V.B, map 1).

    Parameters
    ----------
    rng : int or Generator, optional
        Seed; the same seed and extent give the same scene.
    shape : tuple of int
        Voxels along x, y, z.
    resolution : float
        Voxel edge in metres.

    Returns
    -------
    OccupancyGrid
        About 48 cylinders per 64 x 64 square units, radius 0.4-2.5 and height
        0.5-7.5 units (see the module notes for the scaling).
    """
    shape, resolution = _check_shape(shape, resolution)
    seed = rng if isinstance(rng, (int, np.integer)) else None
    rng = np.random.default_rng(rng)
    canvas = _Canvas(shape, resolution)
    seabed = _seabed(canvas)
    canvas.heightfield(seabed)
    _clutter(canvas, rng, seabed, _cylinder_count(canvas, 1.0))
    return canvas.grid({"generator": "map1", "seed": seed})


def map2(
    rng: int | np.random.Generator | None = None,
    *,
    shape: tuple[int, int, int] = DEFAULT_SHAPE,
    resolution: float = DEFAULT_RESOLUTION,
    pile_spacing: float = 8.0,
    hollow_base: bool = True,
    seagrass: bool = True,
) -> OccupancyGrid:
    """The paper's second scenario: map 1's clutter under a piled pier (Sec. V.B, map 2).

    A deck slab (10.5-12 units) covers the middle 80 % of the map along x and y. Under
    it stand rows and bays of piles every ``pile_spacing`` units (jittered; one in
    five a square column, one in ten missing) from the seabed to the deck, 5.5-10.5
    units tall where the base rises to 5 units. Thin seagrass stalks grow in patches.

    Parameters
    ----------
    rng : int or Generator, optional
        Seed.
    shape, resolution
        As in :func:`map1`.
    pile_spacing : float
        Distance between pile rows and bays in horizontal units.
    hollow_base : bool
        Raise an irregular foundation with hollows (0-5 units, mostly low) under the deck.
    seagrass : bool
        Add seagrass stalks one voxel thick.
    """
    shape, resolution = _check_shape(shape, resolution)
    seed = rng if isinstance(rng, (int, np.integer)) else None
    rng = np.random.default_rng(rng)
    canvas = _Canvas(shape, resolution)
    ex, ey, ez = canvas.extent
    x0, x1, y0, y1 = 0.1 * ex, 0.9 * ex, 0.1 * ey, 0.9 * ey
    seabed = _seabed(canvas)
    if hollow_base:
        lattice_x = np.arange(int(np.ceil(ex / canvas.unit_h)) + 1) * canvas.unit_h
        lattice_y = np.arange(int(np.ceil(ey / canvas.unit_h)) + 1) * canvas.unit_h
        inside = np.outer((lattice_x >= x0) & (lattice_x <= x1), (lattice_y >= y0) & (lattice_y <= y1)).astype(float)
        footprint = _unit_field(canvas, rng, 2.0, values=inside)
        relief = _unit_field(canvas, rng, 5.0)
        seabed = seabed + 5.0 * canvas.unit_v * footprint * relief**2
    canvas.heightfield(seabed)
    _clutter(canvas, rng, seabed, _cylinder_count(canvas, 0.6))

    deck = DECK_UNDERSIDE_UNITS * canvas.unit_v
    spacing = pile_spacing * canvas.unit_h
    for px in np.arange(x0 + spacing / 2, x1, spacing):
        for py in np.arange(y0 + spacing / 2, y1, spacing):
            kind = rng.random()
            jx, jy = rng.uniform(-0.5, 0.5, size=2) * canvas.unit_h
            size = rng.uniform(0.8, 1.4) * canvas.unit_h
            if kind < 0.1:
                continue
            canvas.pile(px + jx, py + jy, size, deck, "square" if kind < 0.3 else "round")
    canvas.deck_slab(x0, x1, y0, y1, deck)

    if seagrass:
        for _ in range(max(1, _cylinder_count(canvas, 0.125))):
            patch = rng.uniform((0, 0), (ex, ey))
            for _ in range(8):
                sx, sy = patch + rng.normal(0, 1.5 * canvas.unit_h, size=2)
                i, j = int(np.floor(sx / resolution)), int(np.floor(sy / resolution))
                if 0 <= i < shape[0] and 0 <= j < shape[1]:
                    top = seabed[i, j] + rng.uniform(1.0, 4.0) * canvas.unit_v
                    canvas.occupancy[i, j, : int(np.searchsorted(canvas.centres[2], top, "right"))] = True
    return canvas.grid({"generator": "map2", "seed": seed})


def random_map(
    rng: int | np.random.Generator | None = None,
    *,
    size: int = 64,
    density: float = 0.1,
    resolution: float = 1.0,
) -> OccupancyGrid:
    """The scalability study's maps (Table III): random boxes in a ``size``-voxel cube.

    Axis-aligned boxes with edges of 1 to ``max(2, size // 8)`` voxels are dropped at
    random until at least ``density`` of the voxels are blocked (the last box may
    overshoot by one box's volume).

    Parameters
    ----------
    rng : int or Generator, optional
        Seed.
    size : int
        Voxels along each axis (the paper uses 32, 64 and 128).
    density : float
        Target blocked fraction in [0, 0.6] (the paper uses 0.1 and 0.3).
    resolution : float
        Voxel edge in metres; 1 m keeps the default clearance inside one voxel.
    """
    if int(size) < 4:
        raise InputError(f"size must be at least 4 voxels, got {size}")
    if not 0.0 <= float(density) <= 0.6:
        raise InputError(f"density must lie in [0, 0.6], got {density}")
    _check_shape((size, size, size), resolution)
    seed = rng if isinstance(rng, (int, np.integer)) else None
    rng = np.random.default_rng(rng)
    size = int(size)
    occupancy = np.zeros((size, size, size), dtype=bool)
    target = int(np.ceil(density * occupancy.size))
    blocked = 0
    longest = max(2, size // 8)
    while blocked < target:
        edges = rng.integers(1, longest + 1, size=3)
        corner = rng.integers(0, size - edges + 1)
        block = occupancy[tuple(slice(c, c + e) for c, e in zip(corner, edges))]
        blocked += block.size - int(np.count_nonzero(block))
        block[...] = True
    meta = {"generator": "random", "seed": seed, "density": float(density)}
    return OccupancyGrid(occupancy, resolution, (0.0, 0.0, 0.0), meta)


DEMO_SEED = 7
DEMO_SHAPE = (64, 64, 24)


def demo_pier() -> OccupancyGrid:
    """The built-in demo: :func:`map2` with seed 7, 64 x 64 x 24 voxels at 0.5 m (32 x 32 x 12 m)."""
    grid = map2(DEMO_SEED, shape=DEMO_SHAPE, resolution=DEFAULT_RESOLUTION)
    return OccupancyGrid(grid.occupancy, grid.resolution, grid.origin, {**grid.metadata, "name": "demo_pier"})


def _shape_option(shape: tuple[int, int, int] | None = None, **_) -> tuple[int, int, int]:
    """The voxels of a scene that takes a ``shape`` option (:data:`DEFAULT_SHAPE` when it is left out)."""
    return tuple(int(n) for n in (shape or DEFAULT_SHAPE))  # type: ignore[return-value]


@dataclass(frozen=True)
class Scene:
    """A registered scene generator.

    Attributes
    ----------
    name : str
    build : callable
        ``build(seed, **options) -> OccupancyGrid``.
    description : str
        One line for ``pierguard generate --help`` and listings.
    options : tuple of str
        Keyword options ``build`` takes besides the seed.
    shape_of : callable
        ``shape_of(**options) -> (nx, ny, nz)``: the voxels ``build`` makes with these options, known before
        building (by default the ``shape`` option, or :data:`DEFAULT_SHAPE`).
    """

    name: str
    build: Callable[..., OccupancyGrid]
    description: str
    options: tuple[str, ...] = ()
    shape_of: Callable[..., tuple[int, int, int]] = _shape_option

    def make(self, seed: int | np.random.Generator = 0, **options) -> OccupancyGrid:
        """The scene for ``seed``; options it does not take, or left ``None``, are dropped."""
        return self.build(seed, **{k: v for k, v in options.items() if k in self.options and v is not None})


SCENES: Registry[Scene] = Registry("scene", (
    Scene("map1", map1, "the paper's map 1: cylinders on a flat seabed", ("shape", "resolution")),
    Scene("map2", map2, "the paper's map 2: cylinders, pile rows, a deck, a hollow base, seagrass",
          ("shape", "resolution", "hollow_base", "seagrass")),
    Scene("random", random_map, "random boxes at a density (the paper's scalability maps)", ("size", "density", "resolution"),
          lambda size=None, **_: (int(size or 64),) * 3),
    Scene("demo", lambda seed=0: demo_pier(), "the built-in demo pier (map 2, seed 7, 64 x 64 x 24 at 0.5 m)",
          shape_of=lambda **_: DEMO_SHAPE),
    Scene("sheet_wall", sheet_wall, "a pier crossed by a sheet-pile wall with a few small openings", ("shape", "resolution")),
    Scene("pile_bents", pile_bents, "pile bents with X bracing at several depths under a deck", ("shape", "resolution")),
    Scene("fender_rows", fender_rows, "dense fender-pile rows along both edges of a pier", ("shape", "resolution")),
    Scene("jetty", jetty, "a jetty of real size: bents of braced piles, fenders, a sloping seabed (--length, "
          "--resolution, default 150 m at 0.25 m)", ("length", "resolution"),
          lambda length=None, resolution=None, **_: jetty_shape(length or 150.0, resolution or 0.25)),
))
"""The scene registry: name -> :class:`Scene`, listed by ``pierguard generate`` and ``pierguard list scenes``."""


def scene_shape(name: str, shape: tuple[int, int, int] | None = None, size: int | None = None,
                **options) -> tuple[int, int, int]:
    """Voxels along x, y, z that scene ``name`` makes with these options (for memory checks before building)."""
    return SCENES.get(name).shape_of(shape=shape, size=size, **options)
