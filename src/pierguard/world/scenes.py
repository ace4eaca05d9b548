"""Seeded generators of cluttered pier-bottom scenes and of the scalability maps.

Scaling from the paper's units
------------------------------
The paper (Sec. V.B) gives obstacle sizes in map units: cylinders of radius 0.4-2.5
and height 0.5-7.5 (map 1), plus piles of height 5.5-10.5 (map 2). Its path costs
(about 90-107 between far corners) fit a map 64 units wide. We read a scene as a box
64 units wide and 12 units deep (piles up to 10.5 units meet a deck slab from 10.5
to 12 units) and scale it to the map's extent in metres:

* one horizontal unit is ``min(extent_x, extent_y) / 64`` metres;
* one vertical unit is ``extent_z / 12`` metres.

The default 64 x 64 x 64 voxels at 0.5 m (a 32 m cube) thus has 0.5 m horizontal and
2.67 m vertical units; the demo pier (64 x 64 x 24 voxels at 0.5 m, 32 m x 32 m x 12 m)
has 0.5 m and 1 m, so its piles stand 5.5-10.5 m tall under a deck at 10.5 m. The
geometry depends on the seed and the extent only, not on the resolution.
Obstacle counts scale with the map's area in square units.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from pierguard.world.grid import OccupancyGrid

PAPER_WIDTH_UNITS = 64.0
PAPER_DEPTH_UNITS = 12.0
DECK_UNDERSIDE_UNITS = 10.5
DEFAULT_SHAPE = (64, 64, 64)
DEFAULT_RESOLUTION = 0.5
CYLINDERS_PER_UNIT2 = 48 / 64**2


class _Canvas:
    """A boolean voxel array with metric rasterisers (positions relative to the origin)."""

    def __init__(self, shape: tuple[int, int, int], resolution: float) -> None:
        self.occupancy = np.zeros(shape, dtype=bool)
        self.resolution = resolution
        self.centres = [(np.arange(n) + 0.5) * resolution for n in shape]
        extent = np.array(shape) * resolution
        self.unit_h = float(min(extent[0], extent[1])) / PAPER_WIDTH_UNITS
        self.unit_v = float(extent[2]) / PAPER_DEPTH_UNITS
        self.extent = extent
        self.piles: list[dict] = []
        self.braces: list[dict] = []
        self.deck: dict | None = None

    def pile(self, cx: float, cy: float, size: float, z1: float, shape: str = "round") -> None:
        """A pile from the seabed to ``z1`` (metres): a cylinder of radius ``size`` or a square column of half side
        ``size``, recorded as structure."""
        if shape == "round":
            self.cylinder(cx, cy, size, 0.0, z1)
        else:
            self.box(cx - size, cx + size, cy - size, cy + size, 0.0, z1)
        i, j = (min(max(int(c / self.resolution), 0), n - 1) for c, n in zip((cx, cy), self.occupancy.shape))
        self.occupancy[i, j, self._range(2, 0.0, z1)] = True  # a pile thinner than a voxel still stands
        self.piles.append({"x": round(float(cx), 6), "y": round(float(cy), 6), "size": round(float(size), 6),
                           "shape": shape, "top": round(float(z1), 6)})

    def brace(self, p0, p1, radius: float) -> None:
        """A brace (:meth:`rod`), recorded as structure."""
        self.rod(p0, p1, radius)
        self.braces.append({"from": [round(float(v), 6) for v in p0], "to": [round(float(v), 6) for v in p1],
                            "radius": round(float(radius), 6)})

    def deck_slab(self, x0: float, x1: float, y0: float, y1: float, z0: float) -> None:
        """The deck: a slab from ``z0`` to the map's top over the plan box, recorded as structure."""
        self.box(x0, x1, y0, y1, z0, self.extent[2])
        self.deck = {"x0": round(float(x0), 6), "x1": round(float(x1), 6), "y0": round(float(y0), 6),
                     "y1": round(float(y1), 6), "underside": round(float(z0), 6)}

    def _range(self, axis: int, lo: float, hi: float) -> slice:
        c = self.centres[axis]
        return slice(int(np.searchsorted(c, lo, "left")), int(np.searchsorted(c, hi, "right")))

    def box(self, x0: float, x1: float, y0: float, y1: float, z0: float, z1: float) -> None:
        """Block voxels whose centres lie in the closed box (metres)."""
        self.occupancy[self._range(0, x0, x1), self._range(1, y0, y1), self._range(2, z0, z1)] = True

    def cylinder(self, cx: float, cy: float, radius: float, z0: float, z1: float) -> None:
        """Block voxels whose centres lie in a vertical cylinder (metres)."""
        sx, sy, sz = self._range(0, cx - radius, cx + radius), self._range(1, cy - radius, cy + radius), self._range(2, z0, z1)
        dx = self.centres[0][sx] - cx
        dy = self.centres[1][sy] - cy
        disc = dx[:, None] ** 2 + dy[None, :] ** 2 <= radius**2
        self.occupancy[sx, sy, sz] |= disc[:, :, None]

    def rod(self, p0: np.ndarray, p1: np.ndarray, radius: float) -> None:
        """Block voxels whose centres lie within ``radius`` of the segment ``p0``-``p1`` (metres): a brace."""
        p0, p1 = np.asarray(p0, dtype=np.float64), np.asarray(p1, dtype=np.float64)
        lo, hi = np.minimum(p0, p1) - radius, np.maximum(p0, p1) + radius
        sx, sy, sz = (self._range(a, lo[a], hi[a]) for a in range(3))
        x, y, z = np.meshgrid(self.centres[0][sx], self.centres[1][sy], self.centres[2][sz], indexing="ij")
        q = np.stack([x, y, z], axis=-1) - p0
        d = p1 - p0
        t = np.clip((q @ d) / max(float(d @ d), 1e-12), 0.0, 1.0)
        self.occupancy[sx, sy, sz] |= np.linalg.norm(q - t[..., None] * d, axis=-1) <= radius

    def heightfield(self, height: np.ndarray) -> None:
        """Block voxels whose centres lie below ``height`` (metres, shape (nx, ny))."""
        self.occupancy |= self.centres[2][None, None, :] < height[:, :, None]

    def grid(self, metadata: dict) -> OccupancyGrid:
        """The scene, its recorded structure (piles, braces, deck; metres) in ``metadata["structure"]``."""
        if self.piles or self.braces or self.deck:
            metadata = {**metadata, "structure": {"piles": self.piles, "braces": self.braces, "deck": self.deck}}
        return OccupancyGrid(self.occupancy, self.resolution, (0.0, 0.0, 0.0), metadata)


def _unit_field(canvas: _Canvas, rng: np.random.Generator, sigma_units: float, values: np.ndarray | None = None) -> np.ndarray:
    """A smooth field on a one-sample-per-unit lattice, read at the voxel centres.

    Random noise scaled to [0, 1] by default; with ``values`` (an array on the unit
    lattice) that array smoothed instead. Working on the unit lattice keeps a scene
    independent of the resolution. Returns shape (nx, ny).
    """
    lattice = (int(np.ceil(canvas.extent[0] / canvas.unit_h)) + 1, int(np.ceil(canvas.extent[1] / canvas.unit_h)) + 1)
    raw = rng.standard_normal(lattice) if values is None else values
    field = ndimage.gaussian_filter(raw, sigma=sigma_units, mode="wrap" if values is None else "constant")
    if values is None:
        span = field.max() - field.min()
        field = (field - field.min()) / span if span > 0 else np.zeros(lattice)
    u, v = np.meshgrid(canvas.centres[0] / canvas.unit_h, canvas.centres[1] / canvas.unit_h, indexing="ij")
    return ndimage.map_coordinates(field, [u, v], order=1, mode="nearest")


def _check_shape(shape: tuple[int, int, int], resolution: float) -> tuple[tuple[int, int, int], float]:
    shape = tuple(int(n) for n in shape)
    if len(shape) != 3 or min(shape) < 4:
        raise ValueError(f"a scene needs at least 4 voxels along each axis, got {shape}")
    if not np.isfinite(resolution) or resolution <= 0:
        raise ValueError(f"resolution must be a positive number of metres, got {resolution}")
    return shape, float(resolution)  # type: ignore[return-value]


def _seabed(canvas: _Canvas) -> np.ndarray:
    """Flat seabed height (metres, shape (nx, ny)): half a vertical unit, at least one voxel."""
    nx, ny, _ = canvas.occupancy.shape
    return np.full((nx, ny), max(0.5 * canvas.unit_v, canvas.resolution))


def _clutter(canvas: _Canvas, rng: np.random.Generator, seabed: np.ndarray, count: int) -> None:
    """Map 1's cylinders: radius 0.4-2.5 and height 0.5-7.5 units, standing on the seabed."""
    ex, ey = canvas.extent[0], canvas.extent[1]
    for _ in range(count):
        cx, cy = rng.uniform(0, ex), rng.uniform(0, ey)
        radius = rng.uniform(0.4, 2.5) * canvas.unit_h
        height = rng.uniform(0.5, 7.5) * canvas.unit_v
        i = min(int(cx / canvas.resolution), seabed.shape[0] - 1)
        j = min(int(cy / canvas.resolution), seabed.shape[1] - 1)
        canvas.cylinder(cx, cy, radius, 0.0, seabed[i, j] + height)


def _cylinder_count(canvas: _Canvas, scale: float) -> int:
    area_units = (canvas.extent[0] / canvas.unit_h) * (canvas.extent[1] / canvas.unit_h)
    return int(round(scale * CYLINDERS_PER_UNIT2 * area_units))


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
        raise ValueError(f"size must be at least 4 voxels, got {size}")
    if not 0.0 <= float(density) <= 0.6:
        raise ValueError(f"density must lie in [0, 0.6], got {density}")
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


def _pier(canvas: _Canvas, rng: np.random.Generator, clutter: float) -> tuple[float, float, float, float, float, float]:
    """A flat seabed with map 1's clutter (``clutter`` times its density) and a deck over the middle 80 %;
    returns the deck's footprint ``x0, x1, y0, y1``, its underside and the seabed height (metres)."""
    ex, ey, ez = canvas.extent
    seabed = _seabed(canvas)
    canvas.heightfield(seabed)
    _clutter(canvas, rng, seabed, _cylinder_count(canvas, clutter))
    x0, x1, y0, y1 = 0.1 * ex, 0.9 * ex, 0.1 * ey, 0.9 * ey
    deck = DECK_UNDERSIDE_UNITS * canvas.unit_v
    canvas.deck_slab(x0, x1, y0, y1, deck)
    return x0, x1, y0, y1, deck, float(seabed[0, 0])


def sheet_wall(
    rng: int | np.random.Generator | None = None,
    *,
    shape: tuple[int, int, int] = DEFAULT_SHAPE,
    resolution: float = DEFAULT_RESOLUTION,
    openings: int = 3,
) -> OccupancyGrid:
    """A pier crossed by a sheet-pile wall with a few small openings (a generalisation family).

    Map 1's clutter at half density on a flat seabed, a deck as in :func:`map2`, piles
    every 8 units under it, and a wall one unit thick (at least two voxels) across
    the whole map at 35-65 % of its length, from the seabed to the surface. The wall
    has ``openings`` rectangular holes, 4-7 units wide and 2-4 vertical units tall,
    between the seabed and the deck: the only ways from one side to the other.
    """
    shape, resolution = _check_shape(shape, resolution)
    if int(openings) < 0:
        raise ValueError(f"openings must be non-negative, got {openings}")
    seed = rng if isinstance(rng, (int, np.integer)) else None
    rng = np.random.default_rng(rng)
    canvas = _Canvas(shape, resolution)
    ex, ey, ez = canvas.extent
    x0, x1, y0, y1, deck, bed = _pier(canvas, rng, 0.5)
    spacing = 8.0 * canvas.unit_h
    for px in np.arange(x0 + spacing / 2, x1, spacing):
        for py in np.arange(y0 + spacing / 2, y1, spacing):
            canvas.pile(px, py, rng.uniform(0.8, 1.2) * canvas.unit_h, deck)
    thickness = max(canvas.unit_h, 2 * resolution)
    wx = rng.uniform(0.35, 0.65) * ex
    slab = canvas._range(0, wx - thickness, wx + thickness)  # the wall and half its thickness each side
    canvas.occupancy[slab] = False
    canvas.box(wx - thickness / 2, wx + thickness / 2, 0.0, ey, 0.0, ez)
    holes = []
    for _ in range(int(openings)):
        width, height = rng.uniform(4.0, 7.0) * canvas.unit_h, rng.uniform(2.0, 4.0) * canvas.unit_v
        cy = rng.uniform(y0 + width / 2, y1 - width / 2)
        z0 = rng.uniform(bed + resolution, max(bed + resolution, deck - height - resolution))
        canvas.occupancy[slab, canvas._range(1, cy - width / 2, cy + width / 2), canvas._range(2, z0, z0 + height)] = False
        holes.append([round(float(cy), 3), round(float(width), 3), round(float(z0), 3), round(float(height), 3)])
    canvas.piles = [p for p in canvas.piles if abs(p["x"] - wx) > thickness + p["size"]]  # the slab cleared these
    return canvas.grid({"generator": "sheet_wall", "seed": seed, "wall_x": round(float(wx), 3), "openings": holes,
                        "wall": {"x": round(float(wx), 6), "thickness": round(float(thickness), 6)}})


def pile_bents(
    rng: int | np.random.Generator | None = None,
    *,
    shape: tuple[int, int, int] = DEFAULT_SHAPE,
    resolution: float = DEFAULT_RESOLUTION,
) -> OccupancyGrid:
    """Pile bents with cross-bracing at several depths (a generalisation family).

    Under a deck as in :func:`map2`: a bent every 8-10 units along x, each a row of
    piles every 5-7 units along y (radius 0.6-0.9 units) from the seabed to the deck,
    braced between neighbouring piles by X braces (radius 0.3 units, at least half a
    voxel diagonal, so that a brace is one piece) in two or three depth bands, and now and then a horizontal waler joining
    two bents. Map 1's clutter at a quarter of its density.
    """
    shape, resolution = _check_shape(shape, resolution)
    seed = rng if isinstance(rng, (int, np.integer)) else None
    rng = np.random.default_rng(rng)
    canvas = _Canvas(shape, resolution)
    x0, x1, y0, y1, deck, bed = _pier(canvas, rng, 0.25)
    brace = max(0.3 * canvas.unit_h, 0.5 * np.sqrt(3) * resolution)  # every voxel the axis crosses: one piece
    bents = np.arange(x0 + 4.0 * canvas.unit_h, x1 - 2.0 * canvas.unit_h, rng.uniform(8.0, 10.0) * canvas.unit_h)
    rows = np.arange(y0 + 2.0 * canvas.unit_h, y1 - 1.0 * canvas.unit_h, rng.uniform(5.0, 7.0) * canvas.unit_h)
    bands = np.sort(rng.uniform(bed + 0.1 * (deck - bed), deck - 0.1 * (deck - bed), size=int(rng.integers(2, 4))))
    band_height = 0.5 * (deck - bed) / (len(bands) + 1)
    for bx in bents:
        for py in rows:
            canvas.pile(bx, py, rng.uniform(0.6, 0.9) * canvas.unit_h, deck)
        for ya, yb in zip(rows[:-1], rows[1:]):
            for z in bands:
                lo, hi = z - band_height / 2, z + band_height / 2
                canvas.brace((bx, ya, lo), (bx, yb, hi), brace)
                canvas.brace((bx, ya, hi), (bx, yb, lo), brace)
    for xa, xb in zip(bents[:-1], bents[1:]):
        if rng.random() < 0.5:
            py, z = rows[int(rng.integers(len(rows)))], rng.uniform(bands[0], bands[-1])
            canvas.brace((xa, py, z), (xb, py, z), brace)
    return canvas.grid({"generator": "pile_bents", "seed": seed})


def fender_rows(
    rng: int | np.random.Generator | None = None,
    *,
    shape: tuple[int, int, int] = DEFAULT_SHAPE,
    resolution: float = DEFAULT_RESOLUTION,
) -> OccupancyGrid:
    """Dense fender-pile rows along both long edges of a pier (a generalisation family).

    Under a deck as in :func:`map2`: along each long edge two staggered rows of fender
    piles (radius 0.5-0.7 units) 2.2-3 units apart, so the gaps between them are about
    one unit; sparse bearing piles every 12 units inside; map 1's clutter at half its
    density.
    """
    shape, resolution = _check_shape(shape, resolution)
    seed = rng if isinstance(rng, (int, np.integer)) else None
    rng = np.random.default_rng(rng)
    canvas = _Canvas(shape, resolution)
    x0, x1, y0, y1, deck, _ = _pier(canvas, rng, 0.5)
    for edge, inward in ((y0, 1.0), (y1, -1.0)):
        for row in range(2):
            pitch = rng.uniform(2.2, 3.0) * canvas.unit_h
            offset = row * pitch / 2
            py = edge + inward * (1.0 + 1.5 * row) * canvas.unit_h
            for px in np.arange(x0 + offset, x1, pitch):
                canvas.pile(px, py, rng.uniform(0.5, 0.7) * canvas.unit_h, deck)
    spacing = 12.0 * canvas.unit_h
    for px in np.arange(x0 + spacing / 2, x1, spacing):
        for py in np.arange(y0 + spacing / 2 + 3.0 * canvas.unit_h, y1 - 3.0 * canvas.unit_h, spacing):
            canvas.pile(px, py, rng.uniform(0.8, 1.2) * canvas.unit_h, deck)
    return canvas.grid({"generator": "fender_rows", "seed": seed})


DEMO_SEED = 7
DEMO_SHAPE = (64, 64, 24)


def demo_pier() -> OccupancyGrid:
    """The built-in demo: :func:`map2` with seed 7, 64 x 64 x 24 voxels at 0.5 m (32 x 32 x 12 m)."""
    grid = map2(DEMO_SEED, shape=DEMO_SHAPE, resolution=DEFAULT_RESOLUTION)
    return OccupancyGrid(grid.occupancy, grid.resolution, grid.origin, {**grid.metadata, "name": "demo_pier"})


from pierguard.world.jetty import jetty, jetty_shape  # noqa: E402  (it draws on the canvas above)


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
    shape_of : callable, optional
        ``shape_of(**options) -> (nx, ny, nz)``: the voxels ``build`` makes with these options, known before building.
    """

    name: str
    build: Callable[..., OccupancyGrid]
    description: str
    options: tuple[str, ...] = ()
    shape_of: Callable[..., tuple[int, int, int]] | None = None

    def make(self, seed: int | np.random.Generator = 0, **options) -> OccupancyGrid:
        """The scene for ``seed``; options it does not take, or left ``None``, are dropped."""
        return self.build(seed, **{k: v for k, v in options.items() if k in self.options and v is not None})


SCENES: dict[str, Scene] = {scene.name: scene for scene in (
    Scene("map1", map1, "the paper's map 1: cylinders on a flat seabed", ("shape", "resolution")),
    Scene("map2", map2, "the paper's map 2: cylinders, pile rows, a deck, a hollow base, seagrass",
          ("shape", "resolution", "hollow_base", "seagrass")),
    Scene("random", random_map, "random boxes at a density (the paper's scalability maps)", ("size", "density", "resolution")),
    Scene("demo", lambda seed=0: demo_pier(), "the built-in demo pier (map 2, seed 7, 64 x 64 x 24 at 0.5 m)"),
    Scene("sheet_wall", sheet_wall, "a pier crossed by a sheet-pile wall with a few small openings", ("shape", "resolution")),
    Scene("pile_bents", pile_bents, "pile bents with X bracing at several depths under a deck", ("shape", "resolution")),
    Scene("fender_rows", fender_rows, "dense fender-pile rows along both edges of a pier", ("shape", "resolution")),
    Scene("jetty", jetty, "a jetty of real size: bents of braced piles, fenders, a sloping seabed (--length, "
          "--resolution, default 150 m at 0.25 m)", ("length", "resolution"),
          lambda length=None, resolution=None, **_: jetty_shape(length or 150.0, resolution or 0.25)),
)}
"""The scene registry: name -> :class:`Scene`, listed by ``pierguard generate``."""


def scene_shape(name: str, shape: tuple[int, int, int] | None = None, size: int | None = None,
                **options) -> tuple[int, int, int]:
    """Voxels along x, y, z that scene ``name`` makes with these options (for memory checks before building)."""
    if SCENES[name].shape_of is not None:
        return SCENES[name].shape_of(**options)
    if name == "demo":
        return DEMO_SHAPE
    if name == "random":
        return (size or 64,) * 3
    return tuple(shape or DEFAULT_SHAPE)
