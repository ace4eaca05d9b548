"""What to inspect: the exposed faces of a map's structures, as surface elements.

A surface element is one face of a blocked voxel that borders free water: centre
(3,) metres, area ``resolution**2``, the face's own axis normal (:attr:`Surface.faces`)
and a surface normal (:attr:`Surface.normals`). The surface normal of a pile's side
face is fitted to that pile alone: minus the gradient of its own footprint smoothed
over about a voxel, horizontal (a voxelised round pile faces radially, a square column
along its sides), never mixing in the deck, the seabed or a neighbour; every other
face's surface normal is its axis normal. A face counts as seen only when its surface
normal faces the camera within the incidence limit and the camera lies in front of the
voxel face itself (:mod:`pierguard.inspection.camera`).

By default the targets are the structure :func:`~pierguard.inspection.structure.find_structure`
finds: every pile's and wall's shaft, every brace, and the deck's underside (its
downward faces). Each element records its **owner**: the pile's number, :data:`DECK`
or :data:`BRACE`. Users can give targets instead: a boolean mask (nx, ny, nz) of
blocked voxels, pile axes (centre x, y and radius), or a box (owner :data:`USER`,
or the given pile's index).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from pierguard.errors import PierGuardError
from pierguard.inspection.structure import Structure, find_structure
from pierguard.world.arrays import seabed_layers
from pierguard.world.grid import OccupancyGrid

DIRECTIONS = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]])
DECK = -1
"""Owner of the deck underside's elements."""
BRACE = -2
"""Owner of the braces' elements."""
USER = -3
"""Owner of elements a user's mask or box selects."""


class TargetError(PierGuardError):
    """Targets that cannot be inspected as given."""


@dataclass(frozen=True)
class Surface:
    """Surface elements: ``centres`` (n, 3) m, surface ``normals`` (n, 3), ``faces`` (n, 3) the faces' axis normals,
    ``voxels`` (n, 3) int, ``owner`` (n,) int (a pile number, :data:`DECK`, :data:`BRACE` or :data:`USER`),
    ``area`` m^2 each."""

    centres: np.ndarray
    normals: np.ndarray
    faces: np.ndarray
    voxels: np.ndarray
    owner: np.ndarray
    area: float

    def subset(self, keep: np.ndarray) -> Surface:
        """The elements ``keep`` (indices or mask) selects."""
        return Surface(self.centres[keep], self.normals[keep], self.faces[keep], self.voxels[keep], self.owner[keep],
                       self.area)

    def __len__(self) -> int:
        return len(self.centres)


def pile_normals(structure: Structure, voxels: np.ndarray, faces: np.ndarray, owner: np.ndarray) -> np.ndarray:
    """Surface normals (n, 3): for the horizontal faces of piles, fitted to each pile's own footprint (see the module
    notes); the axis normal elsewhere and where the fit is degenerate."""
    normals = faces.astype(np.float64).copy()
    side = (owner >= 0) & (faces[:, 2] == 0)
    for number in np.unique(owner[side]):
        mine = np.flatnonzero(side & (owner == number))
        plan = (structure.pile_label == number + 1).any(axis=2)
        cells = np.argwhere(plan)
        lo = np.maximum(cells.min(axis=0) - 3, 0)
        hi = np.minimum(cells.max(axis=0) + 4, np.array(plan.shape))
        local = plan[lo[0]:hi[0], lo[1]:hi[1]].astype(np.float64)
        smooth = ndimage.gaussian_filter(local, sigma=1.0, mode="constant")
        gx, gy = np.gradient(smooth)
        inside = voxels[mine, :2] - lo
        outside = np.clip(inside + faces[mine, :2], 0, np.array(local.shape) - 1)
        g = -np.column_stack([gx[tuple(inside.T)] + gx[tuple(outside.T)], gy[tuple(inside.T)] + gy[tuple(outside.T)]])
        length = np.linalg.norm(g, axis=1)
        good = (length > 1e-9) & (np.sum(g * faces[mine, :2], axis=1) > 0.2 * length)
        normals[mine[good], :2] = g[good] / length[good, None]
    return normals


def exposed_faces(grid: OccupancyGrid, blocked: np.ndarray, directions: np.ndarray = DIRECTIONS,
                  owner: np.ndarray | int = USER) -> Surface:
    """The faces of voxels ``blocked`` (nx, ny, nz) that border free voxels of ``grid``, for each direction given.

    ``owner`` is one owner for all, or an int array (nx, ny, nz) read at each face's voxel. Surface normals are the
    axis normals (see :func:`pile_normals` for the piles').
    """
    free = ~grid.occupancy
    centres, normals, voxels = [], [], []
    for d in directions:
        neighbour = np.zeros_like(free)
        src = tuple(slice(max(-s, 0), n - max(s, 0)) for s, n in zip(d, free.shape))
        dst = tuple(slice(max(s, 0), n - max(-s, 0)) for s, n in zip(d, free.shape))
        neighbour[src] = free[dst]
        index = np.argwhere(blocked & neighbour)
        centres.append(grid.index_to_world(index) + 0.5 * grid.resolution * d)
        normals.append(np.broadcast_to(d.astype(np.int64), index.shape))
        voxels.append(index)
    voxels = np.vstack(voxels).astype(np.int64)
    faces = np.vstack(normals)
    owners = np.asarray(owner)[tuple(voxels.T)] if np.ndim(owner) == 3 else np.full(len(voxels), int(owner))
    return Surface(np.vstack(centres), faces.astype(np.float64), faces, voxels, owners.astype(np.int64),
                   grid.resolution**2)


def default_targets(grid: OccupancyGrid, structure: Structure | None = None) -> Surface:
    """The structure's exposed faces and the deck's underside (see the module notes)."""
    structure = structure if structure is not None else find_structure(grid)
    owner = np.where(structure.pile_label > 0, structure.pile_label.astype(np.int64) - 1, BRACE)
    sides = exposed_faces(grid, (structure.pile_label > 0) | structure.brace, owner=owner)
    underside = exposed_faces(grid, structure.deck, DIRECTIONS[5:6], owner=DECK)
    surface = _join(sides, underside)
    if not len(surface):
        raise TargetError("the map has no structure to inspect (no piles, walls or deck found); give targets")
    normals = pile_normals(structure, surface.voxels, surface.faces, surface.owner)
    return Surface(surface.centres, normals, surface.faces, surface.voxels, surface.owner, surface.area)


def _join(a: Surface, b: Surface) -> Surface:
    return Surface(np.vstack([a.centres, b.centres]), np.vstack([a.normals, b.normals]), np.vstack([a.faces, b.faces]),
                   np.vstack([a.voxels, b.voxels]), np.concatenate([a.owner, b.owner]), a.area)


def mask_targets(grid: OccupancyGrid, mask: np.ndarray) -> Surface:
    """The exposed faces of the blocked voxels a boolean ``mask`` (the map's shape) selects."""
    mask = np.asarray(mask)
    if mask.shape != grid.shape or mask.dtype != np.bool_:
        raise TargetError(f"a target mask must be boolean with the map's shape {grid.shape}, got {mask.dtype} {mask.shape}")
    if np.any(mask & ~grid.occupancy):
        raise TargetError(f"the target mask marks {int(np.count_nonzero(mask & ~grid.occupancy))} free voxels; "
                          "targets are blocked voxels")
    return _nonempty(exposed_faces(grid, mask), "the target mask")


def pile_targets(grid: OccupancyGrid, piles: np.ndarray) -> Surface:
    """Faces of blocked voxels within ``radius + resolution`` of each pile axis; ``piles`` (m, 3) rows x, y, radius."""
    piles = np.asarray(piles, dtype=np.float64).reshape(-1, 3)
    lo, hi = grid.bounds
    if not len(piles) or not np.all(np.isfinite(piles)) or np.any(piles[:, 2] <= 0):
        raise TargetError("piles are rows of three finite numbers: x y radius (metres, radius > 0)")
    outside = ~np.all((piles[:, :2] >= lo[:2]) & (piles[:, :2] <= hi[:2]), axis=1)
    if outside.any():
        x, y, _ = piles[np.flatnonzero(outside)[0]]
        raise TargetError(f"pile at ({x:g}, {y:g}) m lies outside the map")
    centres = grid.index_to_world(np.indices(grid.shape).reshape(3, -1).T).reshape(*grid.shape, 3)
    standing = grid.occupancy & ~seabed_layers(grid.occupancy, grid.resolution)
    owner = np.full(grid.shape, USER, dtype=np.int64)
    for number, (x, y, radius) in enumerate(piles):
        near = np.hypot(centres[..., 0] - x, centres[..., 1] - y) <= radius + grid.resolution
        if not np.any(near & standing):
            raise TargetError(f"no obstacle stands at the pile ({x:g}, {y:g}) m")
        owner[near & standing & (owner == USER)] = number
    return _nonempty(exposed_faces(grid, owner >= 0, owner=owner), "the piles")


def box_targets(grid: OccupancyGrid, box: np.ndarray) -> Surface:
    """Exposed faces of every blocked voxel above the seabed whose centres lie in the box ``(x0, y0, z0, x1, y1, z1)``
    (whatever the structure: the box is the user's choice)."""
    box = np.asarray(box, dtype=np.float64).reshape(2, 3)
    lo, hi = grid.bounds
    if not np.all(np.isfinite(box)) or np.any(box[0] >= box[1]):
        raise TargetError("a target box is X0 Y0 Z0 X1 Y1 Z1 with each lower corner below the upper one")
    if np.any(box[1] < lo) or np.any(box[0] > hi):
        raise TargetError("the target box lies outside the map")
    surface = exposed_faces(grid, grid.occupancy & ~seabed_layers(grid.occupancy, grid.resolution))
    inside = np.all((surface.centres >= box[0]) & (surface.centres <= box[1]), axis=1)
    return _nonempty(surface.subset(inside), "the target box")


def _nonempty(surface: Surface, what: str) -> Surface:
    if not len(surface):
        raise TargetError(f"{what} selects no exposed surface to inspect")
    return surface
