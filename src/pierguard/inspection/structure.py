"""The pier's structure found from voxels alone: piles (any cross-section), walls, braces and the deck.

The rule, which works on generated, imported and ``.3dmap`` maps alike:

- **shell**: a face layer of the map blocked all over (the one-voxel shell ``import``
  puts around the water) is left out of what follows.
- **deck**: the top layers blocked over more than half their area, less what is
  narrower than :data:`DECK_MIN_WIDTH` or smaller than :data:`MIN_DECK_AREA` in plan
  (a pile's head beyond the deck's edge).
- **seabed**: per column, the blocked run from the bottom up to the local terrain
  height (:func:`~pierguard.world.arrays.seabed_layers`).
- **pile**: a footprint (4-connected in plan) of *full columns*, blocked from the
  bottom of the map up to its top (the deck, the surface or the shell), gaps of at
  most :data:`GAP_VOXELS` voxels closed first (a scan's holes). Any cross-section
  counts, one voxel included. A footprint wider than :data:`MAX_HALF_WIDTH` (land, a
  breakwater's core) is not a pile; one much longer than wide is a **wall**.
- **brace**: what is left (neither seabed, deck nor pile) in 26-connected components
  that join two piles or walls, or a pile and the deck, or hang from a pile clear of
  the seabed.
- **seagrass and clutter** are the rest: components that stand on the seabed (or
  float free) and touch at most one pile and not the deck; *seagrass* when no 2 x 2
  voxel horizontal block fits in them (thin), *clutter* otherwise (boulders, stumps,
  debris).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from pierguard.world.arrays import deck_layers, seabed_layers
from pierguard.world.grid import OccupancyGrid, check_grid_size

STRUCTURE_BYTES_PER_VOXEL = 20
"""Peak bytes a voxel costs while the structure is found: the masks, the closing, two int32 label arrays."""
GAP_VOXELS = 2
"""Vertical gaps of up to this many free voxels in a column are closed before testing it for a pile."""
MAX_HALF_WIDTH = 2.5
"""m: the largest distance from a footprint's inside to its edge that a pile or wall has; wider is land."""
WALL_ELONGATION = 4.0
"""A footprint whose longer plan extent exceeds this many times its shorter one is a wall."""
DECK_MIN_WIDTH = 1.5
"""m: the narrowest part of a deck in plan."""
MIN_DECK_AREA = 25.0
"""m^2: the smallest plan area of a piece of deck."""
ROOM_REACH = 10.0
"""m: how far :attr:`Pile.room` looks for the nearest other obstacle."""


@dataclass(frozen=True)
class Pile:
    """One pile or wall.

    Attributes
    ----------
    number : int
        Its index in :attr:`Structure.piles` (numbered by x, then y).
    kind : str
        ``"pile"`` or ``"wall"``.
    centre : ndarray (2,)
        Plan centre of its footprint, metres.
    radius : float
        Equivalent radius ``sqrt(area / pi)``, metres.
    reach : float
        Largest distance from ``centre`` to a point of its footprint, metres.
    area : float
        Footprint area, m^2.
    bottom, top : float
        Heights (map z, metres) of its exposed shaft: the mudline and the deck underside (or the surface).
    room : float
        Plan distance from its surface to the nearest other obstacle standing in the water (not seabed or deck),
        metres, at most :data:`ROOM_REACH`.
    """

    number: int
    kind: str
    centre: np.ndarray
    radius: float
    reach: float
    area: float
    bottom: float
    top: float
    room: float

    def to_dict(self) -> dict:
        return {"number": self.number, "kind": self.kind, "x": round(float(self.centre[0]), 3),
                "y": round(float(self.centre[1]), 3), "radius": round(self.radius, 3), "reach": round(self.reach, 3),
                "area_m2": round(self.area, 3), "bottom_z": round(self.bottom, 3), "top_z": round(self.top, 3),
                "height_m": round(self.top - self.bottom, 3), "room_m": round(self.room, 3)}


@dataclass(frozen=True)
class Structure:
    """What :func:`find_structure` found.

    Attributes
    ----------
    piles : tuple of Pile
    pile_label : ndarray of int32, shape (nx, ny, nz)
        ``number + 1`` of the pile whose shaft holds each voxel, 0 elsewhere.
    brace : ndarray of bool, shape (nx, ny, nz)
    deck : ndarray of bool, shape (nx, ny, nz)
    rejected : dict
        Counts of the components left out: ``seagrass``, ``clutter``, ``land``.
    """

    piles: tuple[Pile, ...]
    pile_label: np.ndarray
    brace: np.ndarray
    deck: np.ndarray
    rejected: dict

    @property
    def mask(self) -> np.ndarray:
        """Every structure voxel (piles, walls, braces, deck), bool (nx, ny, nz)."""
        return (self.pile_label > 0) | self.brace | self.deck


def shell_mask(occupancy: np.ndarray) -> np.ndarray:
    """The map's face layers that are blocked all over (an import's shell), as a mask."""
    shell = np.zeros_like(occupancy)
    for axis in range(3):
        for index in (0, occupancy.shape[axis] - 1):
            layer = [slice(None)] * 3
            layer[axis] = index
            if occupancy[tuple(layer)].all():
                shell[tuple(layer)] = True
    return shell


def full_columns(occupancy: np.ndarray, gap: int = GAP_VOXELS) -> np.ndarray:
    """Columns (nx, ny) bool blocked from the bottom layer to the top one once gaps of ``gap`` voxels are closed."""
    closed = occupancy.copy()
    if gap > 0:
        closed |= ndimage.binary_closing(occupancy, structure=np.ones((1, 1, gap + 1), dtype=bool))
    return closed.all(axis=2)


def find_structure(grid: OccupancyGrid) -> Structure:
    """The map's piles, walls, braces and deck by the rule of the module notes.

    Raises
    ------
    ResourceLimitError
        When its arrays would exceed the memory cap (:data:`STRUCTURE_BYTES_PER_VOXEL` a voxel).
    """
    check_grid_size(grid.shape, "finding the structure of the map", STRUCTURE_BYTES_PER_VOXEL)
    occupancy = grid.occupancy
    shell = shell_mask(occupancy)
    inner = occupancy & ~shell
    below_shell = occupancy.shape[2] - int(shell[:, :, -1].all())
    deck = _deck(grid, inner, below_shell)
    seabed = seabed_layers(occupancy, grid.resolution)
    footprint = full_columns(occupancy)
    labels2d, count = ndimage.label(footprint)
    heights = grid.origin[2] + grid.resolution * np.arange(occupancy.shape[2])
    deck_bottom = np.where(deck.any(axis=2), np.argmax(deck, axis=2), below_shell)
    half_width = ndimage.distance_transform_edt(np.pad(footprint, 1))[1:-1, 1:-1] * grid.resolution
    raw, rejected = [], {"seagrass": 0, "clutter": 0, "land": 0}
    pile_label = np.zeros(occupancy.shape, dtype=np.int32)
    for index, spans in enumerate(ndimage.find_objects(labels2d), start=1):
        cells = np.argwhere(labels2d[spans] == index) + np.array([spans[0].start, spans[1].start])
        if half_width[tuple(cells.T)].max() > MAX_HALF_WIDTH + 0.5 * grid.resolution:
            rejected["land"] += 1
            continue
        raw.append(cells)
    columns = raw
    centres = [grid.index_to_world(np.c_[c, np.zeros(len(c))])[:, :2].mean(axis=0) for c in columns]
    order = sorted(range(len(columns)), key=lambda i: (round(float(centres[i][0]), 6), round(float(centres[i][1]), 6)))
    standing = inner & ~seabed & ~deck
    piles = []
    for number, i in enumerate(order):
        cells = columns[i]
        shaft = standing[cells[:, 0], cells[:, 1]]
        for (a, b), column in zip(cells, shaft):
            pile_label[a, b, column] = number + 1
        bottom_layer = int(np.median(seabed[cells[:, 0], cells[:, 1]].sum(axis=1)))
        top_layer = int(np.median(deck_bottom[cells[:, 0], cells[:, 1]]))
        piles.append((number, cells, centres[i], heights[0] + grid.resolution * bottom_layer,
                      heights[0] + grid.resolution * top_layer))
    brace = _braces(standing & (pile_label == 0) & ~footprint[:, :, None], pile_label, deck, seabed, rejected)
    records = tuple(_pile_record(grid, number, cells, centre, bottom, top, standing, pile_label)
                    for number, cells, centre, bottom, top in piles)
    return Structure(records, pile_label, brace, deck, rejected)


def _deck(grid: OccupancyGrid, inner: np.ndarray, below_shell: int) -> np.ndarray:
    """The deck (see the module notes) as a mask (nx, ny, nz)."""
    deck = np.zeros_like(inner)
    deck[:, :, :below_shell] = deck_layers(inner[:, :, :below_shell])
    side = max(3, int(np.ceil(DECK_MIN_WIDTH / grid.resolution)))
    plan = ndimage.binary_opening(deck.any(axis=2), structure=np.ones((side, side), dtype=bool))
    labels, _ = ndimage.label(plan)
    area = np.bincount(labels.reshape(-1)) * grid.resolution**2
    keep = area >= MIN_DECK_AREA
    keep[0] = False
    return deck & keep[labels][:, :, None]


def _braces(rest: np.ndarray, pile_label: np.ndarray, deck: np.ndarray, seabed: np.ndarray, rejected: dict) -> np.ndarray:
    """Components of ``rest`` that join two piles, or a pile and the deck (see the module notes)."""
    labels, count = ndimage.label(rest, structure=np.ones((3, 3, 3), dtype=bool))
    brace = np.zeros_like(rest)
    shape = np.array(rest.shape)
    for index, spans in enumerate(ndimage.find_objects(labels), start=1):
        lo = np.maximum([s.start - 1 for s in spans], 0)
        hi = np.minimum([s.stop + 1 for s in spans], shape)
        window = tuple(slice(a, b) for a, b in zip(lo, hi))
        own = labels[window] == index
        around = ndimage.binary_dilation(own, structure=np.ones((3, 3, 3), dtype=bool))
        touched = np.unique(pile_label[window][around])
        piles = int(np.count_nonzero(touched))
        on_deck = bool(deck[window][around].any())
        on_seabed = bool(seabed[window][around].any())
        if piles >= 2 or (piles >= 1 and (on_deck or not on_seabed)):
            brace[window] |= own
        elif ndimage.binary_opening(own, structure=np.ones((2, 2, 1), dtype=bool)).any():
            rejected["clutter"] += 1
        else:
            rejected["seagrass"] += 1
    return brace


def _pile_record(grid: OccupancyGrid, number: int, cells: np.ndarray, centre: np.ndarray, bottom: float, top: float,
                 standing: np.ndarray, pile_label: np.ndarray) -> Pile:
    area = len(cells) * grid.resolution**2
    corners = grid.origin[:2] + grid.resolution * (cells[:, None, :] + np.array([[0, 0], [0, 1], [1, 0], [1, 1]]))
    reach = float(np.linalg.norm(corners - centre, axis=2).max())
    xs, ys = cells[:, 0], cells[:, 1]
    elongation = (np.ptp(xs) + 1) / (np.ptp(ys) + 1)
    kind = "wall" if max(elongation, 1 / elongation) > WALL_ELONGATION else "pile"
    reach_voxels = int(np.ceil(ROOM_REACH / grid.resolution))
    lo = np.maximum(cells.min(axis=0) - reach_voxels, 0)
    hi = np.minimum(cells.max(axis=0) + reach_voxels + 1, np.array(grid.shape[:2]))
    k0 = int(np.clip((bottom - grid.origin[2]) / grid.resolution, 0, grid.shape[2] - 1))
    k1 = int(np.clip((top - grid.origin[2]) / grid.resolution, k0 + 1, grid.shape[2]))
    window = (slice(lo[0], hi[0]), slice(lo[1], hi[1]), slice(k0, k1))
    others = (standing[window] & (pile_label[window] != number + 1)).any(axis=2)
    room = ROOM_REACH
    if others.any():
        # Cube-to-cube distance: the centre distance to the obstacles grown by one voxel (as in inflation).
        grown = ndimage.binary_dilation(others, structure=np.ones((3, 3), dtype=bool))
        gap = ndimage.distance_transform_edt(~grown) * grid.resolution
        room = float(min(ROOM_REACH, gap[tuple((cells - lo).T)].min()))
    return Pile(number, kind, np.asarray(centre, dtype=np.float64), float(np.sqrt(area / np.pi)), reach, float(area),
                float(bottom), float(top), room)
