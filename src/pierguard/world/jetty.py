"""A jetty of real size: a long deck on rows of piled bents with cross-bracing, fender piles along both edges and a
seabed sloping from the shore, in metres at any resolution.

The layout follows common open-piled jetties (bents every 5 m along the jetty, piles
every 4 m across it, 0.6 m round piles, X-bracing between neighbouring piles of a bent,
timber fender piles every 2.5 m along the berthing faces); the seed jitters the piles
and places the clutter (boulders) and seagrass. The map leaves :data:`MARGIN` metres
of water round the deck; the shore end is shallower (the seabed rises from
:data:`DEEP` to :data:`SHALLOW` metres below the deck's underside), and the water
surface is the map's top. Every pile, brace and the deck are recorded in
``metadata["structure"]``.
"""

from __future__ import annotations

import numpy as np

from pierguard.errors import InputError
from pierguard.world.canvas import _Canvas
from pierguard.world.grid import OccupancyGrid

MARGIN = 4.0
"""m of water beyond the deck on every side."""
WIDTH = 18.0
"""m: the deck's width across the jetty."""
BENT_SPACING = 5.0
"""m between bents along the jetty."""
PILE_SPACING = 4.0
"""m between piles across a bent."""
PILE_RADIUS = 0.3
"""m: bearing piles."""
FENDER_SPACING = 2.5
"""m between fender piles along each berthing face."""
FENDER_RADIUS = 0.2
"""m: fender piles."""
DEEP, SHALLOW = 9.0, 4.0
"""m of water under the deck at the seaward end and at the shore end."""
DECK_THICKNESS = 1.0
"""m: the deck slab, from its underside to the map's top (the surface)."""


def jetty_shape(length: float = 150.0, resolution: float = 0.25) -> tuple[int, int, int]:
    """Voxels along x, y, z of a jetty ``length`` metres long at ``resolution`` (for memory checks before building)."""
    extent = np.array([length + 2 * MARGIN, WIDTH + 2 * MARGIN, DEEP + DECK_THICKNESS + 1.0])
    return tuple(int(np.ceil(e / resolution)) for e in extent)  # type: ignore[return-value]


def jetty(rng: int | np.random.Generator | None = None, *, length: float = 150.0,
          resolution: float = 0.25) -> OccupancyGrid:
    """A jetty ``length`` metres long (see the module notes).

    Parameters
    ----------
    rng : int or Generator, optional
        Seed; the same seed gives the same jetty.
    length : float
        m along the jetty, 20-500.
    resolution : float
        Voxel edge, m.
    """
    if not (np.isfinite(length) and 20.0 <= length <= 500.0):
        raise InputError(f"a jetty is 20-500 m long, got {length:g}")
    if not (np.isfinite(resolution) and 0 < resolution <= 1.0):
        raise InputError(f"a jetty's resolution is a positive number of metres up to 1, got {resolution:g}")
    seed = rng if isinstance(rng, (int, np.integer)) else None
    rng = np.random.default_rng(rng)
    shape = jetty_shape(length, resolution)
    canvas = _Canvas(shape, resolution)
    ex, ey, ez = canvas.extent
    underside = ez - DECK_THICKNESS
    x0, x1, y0, y1 = MARGIN, MARGIN + length, MARGIN, MARGIN + WIDTH
    # The seabed slopes from the shore (x = 0) to the sea; one voxel at least everywhere.
    along = canvas.centres[0] / ex
    bed = underside - (SHALLOW + (DEEP - SHALLOW) * along)
    noise = 0.15 * rng.standard_normal(len(along)).cumsum() / np.sqrt(len(along))
    canvas.heightfield(np.maximum(np.broadcast_to((bed + noise)[:, None], shape[:2]), resolution))
    for bx in np.arange(x0 + 1.0, x1 - 0.5, BENT_SPACING):
        rows = np.arange(y0 + 1.0, y1 - 0.5, PILE_SPACING)
        jitter = rng.uniform(-0.1, 0.1, (len(rows), 2))
        for (jx, jy), py in zip(jitter, rows):
            canvas.pile(bx + jx, py + jy, PILE_RADIUS, underside)
        bottom = underside - (SHALLOW + (DEEP - SHALLOW) * bx / ex)
        lo, hi = bottom + 0.35 * (underside - bottom), underside - 0.25 * (underside - bottom)
        brace = max(0.15, 0.5 * np.sqrt(3) * resolution)
        for (ja, ya), (jb, yb) in zip(zip(jitter, rows), zip(jitter[1:], rows[1:])):
            a, b = (bx + ja[0], ya + ja[1]), (bx + jb[0], yb + jb[1])
            canvas.brace((a[0], a[1], lo), (b[0], b[1], hi), brace)
            canvas.brace((a[0], a[1], hi), (b[0], b[1], lo), brace)
    for edge in (y0 - 0.3, y1 + 0.3):
        for fx in np.arange(x0 + 0.5, x1, FENDER_SPACING):
            canvas.pile(fx, edge, FENDER_RADIUS, underside)
    canvas.deck_slab(x0, x1, y0 - 0.5, y1 + 0.5, underside)
    for _ in range(int(length / 10)):  # boulders and debris on the seabed, clear of the piles
        cx, cy = rng.uniform(1.0, ex - 1.0), rng.uniform(1.0, ey - 1.0)
        i = min(int(cx / resolution), shape[0] - 1)
        canvas.cylinder(cx, cy, rng.uniform(0.3, 0.8), 0.0, float(bed[i]) + rng.uniform(0.3, 1.2))
    return canvas.grid({"generator": "jetty", "seed": seed, "length": float(length), "name": f"jetty-{length:g}m"})
