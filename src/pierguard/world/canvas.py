"""The scene canvas: a voxel array with metric rasterisers, and the parts every pier scene shares.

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

import numpy as np
from scipy import ndimage

from pierguard.errors import InputError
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
        raise InputError(f"a scene needs at least 4 voxels along each axis, got {shape}")
    if not np.isfinite(resolution) or resolution <= 0:
        raise InputError(f"resolution must be a positive number of metres, got {resolution}")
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
