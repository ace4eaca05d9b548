"""Real data into an :class:`OccupancyGrid`: point clouds, meshes and OctoMaps, as water.

The water model
---------------
What is not water is blocked, so an imported map is safe to plan on as it stands:

* **Edges.** The grid covers the *water box*, the data's bounding box (or ``bounds``,
  where the user says where the water is; data outside it is dropped), inside a shell
  one voxel thick that is blocked: nothing is known beyond the box, and the planners'
  clearance keeps the robot that far from its edges too.
* **Seabed** (``seabed="lowest"``, the default). Each column of voxels is blocked at and
  below its lowest blocked voxel (the deepest return: the scanned seabed); a column
  with no data takes the seabed of the nearest column that has some. ``"none"`` keeps
  only what the data shows (for scenes with no seabed in them).
* **Surface** (``surface_z``, map metres). Voxels reaching above the water surface are
  blocked; the water box reaches up to the surface when the data ends below it.

The map records ``clearance``, ``seabed``, ``surface_z`` and ``water_box`` in its metadata.

Point clouds (``.ply``, ``.pcd``, ``.xyz``, ``.csv``; read by :mod:`pierguard.world.pointclouds`)
    A point blocks the voxel that holds it (index ``floor((p - origin) / resolution)``,
    so it lies in that voxel's closed cube); a voxel stays blocked when at least
    ``min_points`` points fall in it, which drops isolated sonar returns.
Meshes (``.stl``, ``.obj``, ``.dae``, and ``.ply`` holding faces)
    Read with trimesh and voxelised here (:mod:`pierguard.world.rasterise`): every voxel
    whose closed cube a triangle touches is blocked, so every point of the surface lies
    in a blocked voxel at any resolution and orientation. A watertight mesh is then
    filled (its inside is solid); an open or non-manifold one (a hull scanned from one
    side, a photogrammetry mesh) is kept as its surface, with a warning.
OctoMap ``.bt`` / ``.ot`` (pyoctomap)
    Each leaf is a cube: an occupied leaf blocks every voxel it overlaps, a free leaf
    frees the voxels whose centres it holds, and space no leaf covers is ``unknown``:
    blocked by default (the safe choice underwater) or free.
Moving AI ``.3dmap``
    Read as in :mod:`pierguard.world.movingai` (the resolution is fixed at 1 m).

A grid whose import would exceed the memory cap (``max_memory_mb``; see
:mod:`pierguard.limits`) is refused before anything is allocated.
"""

from __future__ import annotations

import contextlib
import os
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy import ndimage

from pierguard.errors import MapFormatError
from pierguard.world.formats import MapSource, find_format
from pierguard.world.grid import OccupancyGrid, check_grid_size
from pierguard.world.pointclouds import load_trimesh, read_points
from pierguard.world.rasterise import rasterise_triangles

SEABED_MODES = ("lowest", "none")
IMPORT_BYTES_PER_VOXEL = 8
"""Peak bytes a voxel costs during an import (the grid, hole filling, the seabed pass): an upper bound the memory
check counts."""


@dataclass(frozen=True)
class WaterModel:
    """Where the water is: see the module notes.

    Parameters
    ----------
    seabed : {"lowest", "none"}
    surface_z : float, optional
        Map height of the water surface, metres.
    bounds : ndarray, shape (2, 3), optional
        Minimum and maximum corners of the water box, metres.
    """

    seabed: str = "lowest"
    surface_z: float | None = None
    bounds: np.ndarray | None = None

    def __post_init__(self) -> None:
        if self.seabed not in SEABED_MODES:
            raise MapFormatError(f"--seabed must be one of {', '.join(SEABED_MODES)}, got {self.seabed!r}")
        if self.surface_z is not None and not np.isfinite(self.surface_z):
            raise MapFormatError(f"--surface-z must be a finite height in metres, got {self.surface_z}")
        if self.bounds is not None:
            box = np.asarray(self.bounds, dtype=np.float64).reshape(2, 3)
            if not np.all(np.isfinite(box)) or np.any(box[1] <= box[0]):
                raise MapFormatError("--bounds must be six finite numbers X0 Y0 Z0 X1 Y1 Z1 with X1 > X0, Y1 > Y0, Z1 > Z0")
            object.__setattr__(self, "bounds", box)

    def water_box(self, lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The water box for data spanning ``lo .. hi`` (metres, shape (3,) each)."""
        if self.bounds is not None:
            lo, hi = self.bounds[0].copy(), self.bounds[1].copy()
        else:
            lo, hi = np.array(lo, dtype=np.float64), np.array(hi, dtype=np.float64)
            if self.surface_z is not None and self.surface_z > hi[2]:
                hi[2] = self.surface_z
        if self.surface_z is not None and not lo[2] < self.surface_z <= hi[2]:
            raise MapFormatError(f"--surface-z {self.surface_z:g} m lies outside the map's height range "
                                 f"{lo[2]:g} .. {hi[2]:g} m")
        return lo, hi


def _frame(lo: np.ndarray, hi: np.ndarray, resolution: float, max_memory_mb: float | None):
    """Origin and shape of a grid covering ``lo .. hi`` inside a one-voxel shell (``resolution`` already checked)."""
    inner = np.maximum(np.ceil((hi - lo) / resolution - 1e-9), 1)
    shape = tuple(int(n) + 2 for n in inner)
    check_grid_size(shape, f"the map at {resolution:g} m", IMPORT_BYTES_PER_VOXEL, max_memory_mb)
    return lo - resolution, shape


def _check_resolution(resolution: float) -> None:
    if not np.isfinite(resolution) or not resolution > 0:
        raise MapFormatError(f"--resolution must be a positive number of metres, got {resolution}")


def _check_clearance(clearance: float) -> None:
    if not np.isfinite(clearance) or clearance < 0:
        raise MapFormatError(f"--clearance must be a non-negative number of metres, got {clearance}")


def _finish(occupancy: np.ndarray, origin: np.ndarray, resolution: float, clearance: float, water: WaterModel,
            box: tuple[np.ndarray, np.ndarray], metadata: dict, warn: Callable[[str], None] | None) -> OccupancyGrid:
    """Apply the water model to ``occupancy`` (modified in place) and wrap it as a map."""
    inner = occupancy[1:-1, 1:-1, 1:-1]
    if water.seabed == "lowest":
        high = _fill_seabed(inner)
        if high and warn is not None:
            warn(f"the seabed fill blocked {high} of {inner.shape[0] * inner.shape[1]} columns up to more than half "
                 "the map's height: if the data shows no seabed there, import with --seabed none")
    for axis in range(3):
        np.moveaxis(occupancy, axis, 0)[[0, -1]] = True
    meta = {"clearance": clearance, "seabed": water.seabed, "water_box": [box[0].tolist(), box[1].tolist()], **metadata}
    grid = OccupancyGrid(occupancy, resolution, origin, meta)
    return grid if water.surface_z is None else grid.with_surface(water.surface_z)


def _fill_seabed(occupancy: np.ndarray) -> int:
    """Block each column at and below its lowest blocked voxel (in place); empty columns copy the nearest.

    Returns the number of columns whose seabed lies above half the height.
    """
    seen = occupancy.any(axis=2)
    if not seen.any():
        return 0
    lowest = np.argmax(occupancy, axis=2)
    if not seen.all():
        nearest = ndimage.distance_transform_edt(~seen, return_distances=False, return_indices=True)
        lowest = lowest[nearest[0], nearest[1]]
    for k in range(occupancy.shape[2]):
        occupancy[:, :, k] |= lowest >= k
    return int(np.count_nonzero(lowest >= occupancy.shape[2] / 2))


def bin_points(points: np.ndarray, resolution: float, clearance: float, *, min_points: int = 1,
               water: WaterModel = WaterModel(), max_memory_mb: float | None = None,
               metadata: dict | None = None, warn: Callable[[str], None] | None = None) -> OccupancyGrid:
    """Voxels holding at least ``min_points`` of ``points`` (n, 3) in the water box, with the water model applied."""
    _check_resolution(resolution)
    _check_clearance(clearance)
    if min_points < 1:
        raise MapFormatError(f"--min-points must be at least 1, got {min_points}")
    box = water.water_box(points.min(axis=0), points.max(axis=0))
    origin, shape = _frame(*box, resolution, max_memory_mb)
    inside = np.all((points >= box[0]) & (points <= box[1]), axis=1)
    if not inside.any():
        raise MapFormatError("no point lies inside --bounds")
    index = np.floor((points[inside] - origin) / resolution).astype(np.int64)
    index = np.clip(index, 1, np.array(shape) - 2)
    flat, counts = np.unique(np.ravel_multi_index(index.T, shape), return_counts=True)
    if not (counts >= min_points).any():
        raise MapFormatError(f"no voxel holds {min_points} points at {resolution:g} m: the map would be empty; "
                             f"lower --min-points (the fullest voxel holds {int(counts.max())})")
    occupancy = np.zeros(shape, dtype=bool)
    occupancy.reshape(-1)[flat[counts >= min_points]] = True
    return _finish(occupancy, origin, resolution, clearance, water, box, dict(metadata or {}), warn)


def _mesh_defects(mesh) -> str:
    """Why a mesh cannot be filled ("" when it is watertight and manifold)."""
    edges = np.sort(mesh.edges, axis=1)
    _, uses = np.unique(edges, axis=0, return_counts=True)
    if (uses > 2).any():
        return f"non-manifold ({int((uses > 2).sum())} edges shared by more than two faces)"
    if (uses == 1).any() or not mesh.is_watertight:
        return f"not watertight ({int((uses == 1).sum())} open edges)"
    return ""


def mesh_grid(path: str | os.PathLike | MapSource, resolution: float, clearance: float, *,
              water: WaterModel = WaterModel(), max_memory_mb: float | None = None,
              warn: Callable[[str], None] | None = None) -> OccupancyGrid:
    """Voxelise a mesh file: filled when watertight, its surface otherwise (see the module notes)."""
    import trimesh

    source = MapSource.of(path)
    path = source.path
    _check_resolution(resolution)
    _check_clearance(clearance)
    mesh = load_trimesh(source)
    if isinstance(mesh, trimesh.Scene):
        mesh = mesh.to_geometry() if hasattr(mesh, "to_geometry") else mesh.dump(concatenate=True)
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
        raise MapFormatError(f"{path}: the mesh has no faces")
    if not np.isfinite(mesh.vertices).all():
        raise MapFormatError(f"{path}: the mesh has NaN or infinite vertices")
    box = water.water_box(*mesh.bounds)
    origin, shape = _frame(*box, resolution, max_memory_mb)
    defects = _mesh_defects(mesh)
    if defects and warn is not None:
        warn(f"{path.name}: the mesh is {defects}; voxelised as a surface, its inside not filled")
    occupancy = np.zeros(shape, dtype=bool)
    triangles = (np.asarray(mesh.triangles, dtype=np.float64) - origin) / resolution
    rasterise_triangles(np.ascontiguousarray(triangles), occupancy)
    if not defects:
        occupancy = ndimage.binary_fill_holes(occupancy)
    return _finish(occupancy, origin, resolution, clearance, water, box, {"source": path.name, "filled": not defects}, warn)


_OCTOMAP_READ = {".bt": "readBinary", ".ot": "read"}
"""The OcTree method that reads each OctoMap file."""


@contextlib.contextmanager
def _quiet_stderr():
    """Silence what a C++ library prints on file descriptor 2 (OctoMap reports bad files there)."""
    sys.stderr.flush()
    saved = os.dup(2)
    with open(os.devnull, "wb") as null:
        os.dup2(null.fileno(), 2)
        try:
            yield
        finally:
            os.dup2(saved, 2)
            os.close(saved)


def octomap_grid(path: str | os.PathLike, resolution: float, clearance: float, *, unknown: str = "occupied",
                 water: WaterModel = WaterModel(), max_memory_mb: float | None = None,
                 warn: Callable[[str], None] | None = None) -> OccupancyGrid:
    """An OctoMap file's leaves on a grid of ``resolution``; see the module notes."""
    import pyoctomap

    path = Path(path)
    if unknown not in ("occupied", "free"):
        raise MapFormatError(f"--unknown must be 'occupied' or 'free', got {unknown!r}")
    _check_resolution(resolution)
    _check_clearance(clearance)
    tree = pyoctomap.OcTree(0.1)
    with _quiet_stderr():  # pyoctomap reads the file itself: the one read
        loaded = getattr(tree, _OCTOMAP_READ.get(path.suffix.lower(), "read"))(str(path))
    if loaded is False or loaded is None:
        raise MapFormatError(f"{path}: not a readable OctoMap {path.suffix} file")
    if not isinstance(loaded, bool):
        tree = loaded
    leaves = [(leaf.getCoordinate(), leaf.getSize(), tree.isNodeOccupied(leaf.current_node)) for leaf in tree.begin_leafs()]
    if not leaves:
        raise MapFormatError(f"{path}: the OctoMap holds no known space")
    centres = np.array([c for c, _, _ in leaves], dtype=np.float64)
    half = np.array([s for _, s, _ in leaves], dtype=np.float64)[:, None] / 2.0
    occupied = np.array([o for _, _, o in leaves], dtype=bool)
    box = water.water_box((centres - half).min(axis=0), (centres + half).max(axis=0))
    origin, shape = _frame(*box, resolution, max_memory_mb)
    grid = np.full(shape, unknown == "occupied", dtype=bool)
    top = np.array(shape) - 1
    for blocked in (False, True):
        for centre, h in zip(centres[occupied == blocked], half[occupied == blocked]):
            lo_edge, hi_edge = (centre - h - origin) / resolution, (centre + h - origin) / resolution
            if blocked:
                lo, hi = np.floor(lo_edge).astype(np.int64), np.ceil(hi_edge).astype(np.int64)
            else:
                lo, hi = np.ceil(lo_edge - 0.5).astype(np.int64), np.floor(hi_edge - 0.5).astype(np.int64) + 1
            lo, hi = np.clip(lo, 1, top), np.clip(hi, 1, top)
            grid[lo[0]:hi[0], lo[1]:hi[1], lo[2]:hi[2]] = blocked
    return _finish(grid, origin, resolution, clearance, water, box, {"source": path.name, "unknown": unknown}, warn)


def read_mesh(source: MapSource, resolution: float, clearance: float, *, water: WaterModel = WaterModel(),
              max_memory_mb: float | None = None, warn: Callable[[str], None] | None = None, **_) -> OccupancyGrid:
    """The mesh importers' reader (:func:`mesh_grid`)."""
    return mesh_grid(source, resolution, clearance, water=water, max_memory_mb=max_memory_mb, warn=warn)


def read_cloud(source: MapSource, resolution: float, clearance: float, *, min_points: int = 1,
               water: WaterModel = WaterModel(), max_memory_mb: float | None = None,
               warn: Callable[[str], None] | None = None, **_) -> OccupancyGrid:
    """The point-cloud importers' reader: the importer's points (:func:`read_points`) binned (:func:`bin_points`)."""
    return bin_points(read_points(source), resolution, clearance, min_points=min_points, water=water,
                      max_memory_mb=max_memory_mb, metadata={"source": source.path.name, "min_points": min_points},
                      warn=warn)


def read_octomap(source: MapSource, resolution: float, clearance: float, *, unknown: str = "occupied",
                 water: WaterModel = WaterModel(), max_memory_mb: float | None = None,
                 warn: Callable[[str], None] | None = None, **_) -> OccupancyGrid:
    """The OctoMap importer's reader (:func:`octomap_grid`)."""
    return octomap_grid(source.path, resolution, clearance, unknown=unknown, water=water, max_memory_mb=max_memory_mb,
                        warn=warn)


def import_map(path: str | os.PathLike, resolution: float, clearance: float, *, min_points: int = 1,
               unknown: str = "occupied", water: WaterModel = WaterModel(), max_memory_mb: float | None = None,
               warn: Callable[[str], None] | None = None) -> OccupancyGrid:
    """Any registered format (:data:`pierguard.world.formats.MAP_FORMATS`) as an occupancy grid, the file read once.

    A voxel map loads as it is; scans are voxelised at ``resolution`` with the water model.

    Parameters
    ----------
    path : path-like
    resolution : float
        Voxel edge, metres.
    clearance : float
        Robot radius plus margin, metres: recorded in the map, which planning uses by default.
    min_points : int
        Points a voxel needs to be blocked (clouds).
    unknown : {"occupied", "free"}
        OctoMap space no leaf covers.
    water : WaterModel
        Seabed, surface and water box (see the module notes).
    max_memory_mb : float, optional
        Memory cap for the import (default: :mod:`pierguard.limits`).
    warn : callable, optional
        Receives one-line warnings (a mesh kept as a surface, a seabed fill reaching high).
    """
    source = MapSource(path)
    return find_format(source).read(source, resolution=resolution, clearance=clearance, min_points=min_points,
                                    unknown=unknown, water=water, max_memory_mb=max_memory_mb, warn=warn)
