"""What to inspect: the exposed faces of a map's structures, as surface elements.

A surface element is one face of a blocked voxel that borders free water: centre
(3,) metres, area ``resolution**2``, the face's own axis normal and the surface's
normal, estimated from the gradient of the occupancy smoothed over about a voxel (a
voxelised pile faces radially, not in four directions). By default the targets
are the faces of the *structures* and the deck's underside, told apart from voxels
alone so that it works on generated, imported and ``.3dmap`` maps alike:

- **shell**: a face layer of the map blocked all over (the one-voxel shell ``import``
  puts around the water) is not a target and is left out of the rules below.
- **deck**: the top layers blocked over more than half their area; only its
  downward faces are targets (the underside).
- **seabed**: in each column, the blocked run that starts at the bottom layer, up to
  the local terrain height (the median of those runs over
  :data:`~pierguard.world.arrays.TERRAIN_WINDOW` metres, wider than a pile, so a pile standing on the seabed is
  not taken for it); its faces are not targets.
- **thin growth** (seagrass): what a horizontal opening with a 2 x 2 voxel footprint
  removes, i.e. anything one voxel thick; not a target.
- **structures**: every remaining connected blocked component that reaches the deck
  or stands at least half the water column tall (piles, columns, walls, braces joined to
  them); shorter free-standing components are boulders and clutter, not targets.

Users can give targets instead: a boolean mask (nx, ny, nz) of blocked voxels, pile
axes (centre x, y and radius), or a box.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from pierguard.errors import PierGuardError
from pierguard.world.arrays import deck_layers, seabed_layers
from pierguard.world.grid import OccupancyGrid

DIRECTIONS = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]])


class TargetError(PierGuardError):
    """Targets that cannot be inspected as given."""


@dataclass(frozen=True)
class Surface:
    """Surface elements: ``centres`` (n, 3) m, surface ``normals`` (n, 3), ``faces`` (n, 3) the faces' axis normals,
    ``voxels`` (n, 3) int, ``area`` m^2 each."""

    centres: np.ndarray
    normals: np.ndarray
    faces: np.ndarray
    voxels: np.ndarray
    area: float

    def subset(self, keep: np.ndarray) -> Surface:
        """The elements ``keep`` (indices or mask) selects."""
        return Surface(self.centres[keep], self.normals[keep], self.faces[keep], self.voxels[keep], self.area)

    def __len__(self) -> int:
        return len(self.centres)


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


def structure_mask(grid: OccupancyGrid) -> tuple[np.ndarray, np.ndarray]:
    """Blocked voxels of the structures (see the module notes) and of the deck, two masks (nx, ny, nz)."""
    shell = shell_mask(grid.occupancy)
    occupancy = grid.occupancy & ~shell
    below_shell = occupancy.shape[2] - int(shell[:, :, -1].all())
    deck = np.zeros_like(occupancy)
    deck[:, :, :below_shell] = deck_layers(occupancy[:, :, :below_shell])
    rest = occupancy & ~deck & ~seabed_layers(grid.occupancy, grid.resolution)
    thick = ndimage.binary_opening(rest, structure=np.ones((2, 2, 1), dtype=bool))
    labels, count = ndimage.label(thick | deck, structure=np.ones((3, 3, 3), dtype=bool))
    keep = np.zeros(count + 1, dtype=bool)
    deck_labels = np.unique(labels[deck])
    keep[deck_labels[deck_labels > 0]] = True
    water = max(int(np.count_nonzero(~deck.all(axis=(0, 1)))), 1)
    for index, spans in enumerate(ndimage.find_objects(labels), start=1):
        if spans is not None and spans[2].stop - spans[2].start >= 0.5 * water:
            keep[index] = True
    return keep[labels] & thick, deck


def surface_normals(grid: OccupancyGrid, voxels: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Unit normals (n, 3): minus the gradient of the occupancy smoothed with a one-voxel Gaussian, averaged over
    each face's two voxels; the face's own normal where that gradient vanishes or points into the obstacle."""
    smooth = ndimage.gaussian_filter(grid.occupancy.astype(np.float64), sigma=1.0, mode="nearest")
    gradient = np.stack(np.gradient(smooth), axis=-1)
    outside = np.clip(voxels + faces.astype(np.int64), 0, np.array(grid.shape) - 1)
    g = -(gradient[tuple(voxels.T)] + gradient[tuple(outside.T)])
    length = np.linalg.norm(g, axis=1)
    good = (length > 1e-6) & (np.sum(g * faces, axis=1) > 0.2 * length)
    normals = faces.astype(np.float64).copy()
    normals[good] = g[good] / length[good, None]
    return normals


def exposed_faces(grid: OccupancyGrid, blocked: np.ndarray, directions: np.ndarray = DIRECTIONS) -> Surface:
    """The faces of voxels ``blocked`` (nx, ny, nz) that border free voxels of ``grid``, for each direction given."""
    free = ~grid.occupancy
    centres, normals, voxels = [], [], []
    for d in directions:
        neighbour = np.zeros_like(free)
        src = tuple(slice(max(-s, 0), n - max(s, 0)) for s, n in zip(d, free.shape))
        dst = tuple(slice(max(s, 0), n - max(-s, 0)) for s, n in zip(d, free.shape))
        neighbour[src] = free[dst]
        index = np.argwhere(blocked & neighbour)
        centres.append(grid.index_to_world(index) + 0.5 * grid.resolution * d)
        normals.append(np.broadcast_to(d.astype(np.float64), index.shape))
        voxels.append(index)
    voxels = np.vstack(voxels).astype(np.int64)
    faces = np.vstack(normals)
    return Surface(np.vstack(centres), surface_normals(grid, voxels, faces), faces, voxels, grid.resolution**2)


def default_targets(grid: OccupancyGrid) -> Surface:
    """The structures' exposed faces and the deck's underside (see the module notes)."""
    structures, deck = structure_mask(grid)
    sides = exposed_faces(grid, structures)
    underside = exposed_faces(grid, deck, DIRECTIONS[5:6])
    surface = _join(sides, underside)
    if not len(surface):
        raise TargetError("the map has no structure to inspect (no piles, walls or deck found); give targets")
    return surface


def _join(a: Surface, b: Surface) -> Surface:
    return Surface(np.vstack([a.centres, b.centres]), np.vstack([a.normals, b.normals]), np.vstack([a.faces, b.faces]),
                   np.vstack([a.voxels, b.voxels]), a.area)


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
    mask = np.zeros(grid.shape, dtype=bool)
    for x, y, radius in piles:
        near = np.hypot(centres[..., 0] - x, centres[..., 1] - y) <= radius + grid.resolution
        if not np.any(near & standing):
            raise TargetError(f"no obstacle stands at the pile ({x:g}, {y:g}) m")
        mask |= near & standing
    return _nonempty(exposed_faces(grid, mask), "the piles")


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
