"""The generalisation families: piers crossed by a sheet-pile wall, braced pile bents and fender-pile rows.

Each draws on :class:`~pierguard.world.canvas._Canvas` with the scaling of
:mod:`pierguard.world.canvas` and records its structure (piles, braces, deck).
"""

from __future__ import annotations

import numpy as np

from pierguard.world.canvas import DEFAULT_RESOLUTION, DEFAULT_SHAPE, _Canvas, _check_shape, _pier
from pierguard.world.grid import OccupancyGrid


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
