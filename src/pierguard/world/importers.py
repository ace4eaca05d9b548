"""Real data into an :class:`OccupancyGrid`: point clouds, meshes and Moving AI maps.

Every importer bins what it reads into voxels of the chosen resolution over the
data's bounding box padded by the robot's clearance plus one voxel on every side,
so a robot can pass around the outermost obstacles; the clearance is recorded in the
map's metadata (planning applies it, see :mod:`pierguard.collision.checker`).

Point clouds (``.ply``, ``.pcd``, ``.xyz``, ``.csv``)
    A voxel is blocked when at least ``min_points`` points fall in it, which drops
    isolated sonar returns. PCD files are read here (ASCII and uncompressed binary,
    fields ``x y z``); PLY through trimesh; XYZ and CSV as numbers, the first three
    columns (a CSV header row is skipped). A cloud with NaN or infinite coordinates is
    refused.
Meshes (``.stl``, ``.obj``, ``.dae``, and ``.ply`` holding faces)
    Voxelised with trimesh at the resolution. A watertight mesh is filled (its inside
    is solid); an open shell (a hull scanned from one side) is kept as its surface.
    Empty meshes and non-manifold ones (an edge shared by more than two faces) are
    refused.
OctoMap ``.bt`` / ``.ot`` (pyoctomap)
    Each leaf is a cube: an occupied leaf blocks every voxel it overlaps, a free leaf
    frees the voxels whose centres it holds, and space no leaf covers (and the padding)
    is ``unknown``: blocked by default (the safe choice underwater) or free.
Moving AI ``.3dmap``
    Read as in :mod:`pierguard.world.movingai` (the resolution is fixed at 1 m).

A grid larger than ``max_memory_mb`` (counting 16 bytes a voxel: the grid and the
distance transform that inflation needs) is refused before anything is allocated.
"""

from __future__ import annotations

import contextlib
import os
import sys
from pathlib import Path

import numpy as np

from pierguard.errors import MapFormatError
from pierguard.world.grid import OccupancyGrid
from pierguard.world.movingai import read_3dmap

POINT_FORMATS = (".pcd", ".xyz", ".csv")
OCTOMAP_FORMATS = (".bt", ".ot")
MESH_FORMATS = (".stl", ".obj", ".dae")
BYTES_PER_VOXEL = 16
DEFAULT_MAX_MEMORY_MB = 4096


def _read_pcd(path: Path) -> np.ndarray:
    data = path.read_bytes()
    header: dict[str, list[str]] = {}
    offset = 0
    while True:
        end = data.find(b"\n", offset)
        if end < 0:
            raise MapFormatError(f"{path}: PCD header has no DATA line")
        words = data[offset:end].decode("ascii", "replace").split()
        offset = end + 1
        if words and not words[0].startswith("#"):
            header[words[0].upper()] = words[1:]
            if words[0].upper() == "DATA":
                break
    try:
        fields = header["FIELDS"]
        sizes = [int(s) for s in header["SIZE"]]
        types = header["TYPE"]
        counts = [int(c) for c in header.get("COUNT", ["1"] * len(fields))]
        points = int(header["POINTS"][0])
        kind = header["DATA"][0].lower()
    except (KeyError, ValueError, IndexError):
        raise MapFormatError(f"{path}: not a PCD file (FIELDS, SIZE, TYPE, POINTS and DATA are needed)") from None
    if not {"x", "y", "z"} <= set(fields):
        raise MapFormatError(f"{path}: PCD has no x, y, z fields")
    columns = np.cumsum([0] + counts)
    if kind == "ascii":
        table = np.loadtxt(data[offset:].decode("ascii").splitlines(), ndmin=2)
        return table[:, [columns[fields.index(a)] for a in "xyz"]]
    if kind != "binary":
        raise MapFormatError(f"{path}: PCD DATA {kind} is not supported; save it as ascii or binary")
    codes = {"F": "f", "I": "i", "U": "u"}
    dtype = np.dtype([(name, f"<{codes[t]}{s}", (c,)) for name, s, t, c in zip(fields, sizes, types, counts)])
    if len(data) - offset < points * dtype.itemsize:
        raise MapFormatError(f"{path}: PCD is truncated ({points} points declared)")
    table = np.frombuffer(data, dtype=dtype, count=points, offset=offset)
    return np.column_stack([table[a][:, 0].astype(np.float64) for a in "xyz"])


def _read_table(path: Path, delimiter: str | None) -> np.ndarray:
    lines = path.read_text(encoding="utf-8").splitlines()
    if lines and delimiter == ",":
        try:
            [float(v) for v in lines[0].split(",")[:3]]
        except ValueError:
            lines = lines[1:]
    if not any(line.strip() for line in lines):
        return np.empty((0, 3))
    try:
        table = np.loadtxt(lines, delimiter=delimiter, ndmin=2)
    except ValueError as exc:
        raise MapFormatError(f"{path}: not a table of numbers ({exc})") from None
    if table.shape[1] < 3:
        raise MapFormatError(f"{path}: needs x, y, z columns, found {table.shape[1]}")
    return table[:, :3]


def read_points(path: str | os.PathLike) -> np.ndarray:
    """Points (n, 3) of a point-cloud file; see the module notes."""
    path = Path(path)
    suffix = path.suffix.lower()
    try:
        if suffix == ".pcd":
            points = _read_pcd(path)
        elif suffix in (".xyz", ".csv"):
            points = _read_table(path, "," if suffix == ".csv" else None)
        elif suffix == ".ply":
            points = np.asarray(_trimesh_load(path).vertices, dtype=np.float64)
        else:
            raise MapFormatError(f"{path}: not a point cloud ({', '.join(POINT_FORMATS + ('.ply',))})")
    except (UnicodeDecodeError, OSError) as exc:
        raise MapFormatError(f"{path}: unreadable point cloud ({exc})") from None
    if len(points) == 0:
        raise MapFormatError(f"{path}: the point cloud is empty")
    bad = int(np.count_nonzero(~np.isfinite(points).all(axis=1)))
    if bad:
        raise MapFormatError(f"{path}: {bad} points have NaN or infinite coordinates")
    return points


def _trimesh_load(path: Path):
    import trimesh

    try:
        return trimesh.load(path)
    except Exception as exc:  # trimesh raises many kinds for a bad file
        raise MapFormatError(f"{path}: not a readable {path.suffix.lstrip('.').upper()} file ({str(exc)[:100]})") from None


def _frame(lo: np.ndarray, hi: np.ndarray, resolution: float, clearance: float, max_memory_mb: float):
    pad = clearance + resolution
    origin = lo - pad
    shape = np.ceil((hi + pad - origin) / resolution).astype(np.int64)
    voxels = int(np.prod(shape))
    need = voxels * BYTES_PER_VOXEL / 1e6
    if need > max_memory_mb:
        raise MapFormatError(f"resolution {resolution} m gives {tuple(shape)} = {voxels:,} voxels, about {need:,.0f} MB "
                             f"with inflation, over the {max_memory_mb:,.0f} MB cap (--max-memory-mb)")
    return origin, tuple(int(n) for n in shape)


def bin_points(points: np.ndarray, resolution: float, clearance: float, *, min_points: int = 1,
               max_memory_mb: float = DEFAULT_MAX_MEMORY_MB, metadata: dict | None = None) -> OccupancyGrid:
    """Voxels holding at least ``min_points`` of ``points`` (n, 3), on the padded bounding box."""
    if not resolution > 0 or not np.isfinite(resolution):
        raise MapFormatError(f"--resolution must be a positive number of metres, got {resolution}")
    if min_points < 1:
        raise MapFormatError(f"--min-points must be at least 1, got {min_points}")
    origin, shape = _frame(points.min(axis=0), points.max(axis=0), resolution, clearance, max_memory_mb)
    index = np.minimum(((points - origin) / resolution).astype(np.int64), np.array(shape) - 1)
    flat = np.ravel_multi_index(index.T, shape)
    counts = np.bincount(flat, minlength=int(np.prod(shape)))
    occupancy = (counts >= min_points).reshape(shape)
    return OccupancyGrid(occupancy, resolution, origin, {"clearance": clearance, **(metadata or {})})


def mesh_grid(path: str | os.PathLike, resolution: float, clearance: float, *,
              max_memory_mb: float = DEFAULT_MAX_MEMORY_MB) -> OccupancyGrid:
    """Voxelise a mesh file: filled when watertight, its surface otherwise (see the module notes)."""
    import trimesh

    path = Path(path)
    mesh = _trimesh_load(path)
    if isinstance(mesh, trimesh.Scene):
        mesh = mesh.to_geometry() if hasattr(mesh, "to_geometry") else mesh.dump(concatenate=True)
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
        raise MapFormatError(f"{path}: the mesh has no faces")
    if not np.isfinite(mesh.vertices).all():
        raise MapFormatError(f"{path}: the mesh has NaN or infinite vertices")
    edges = np.sort(mesh.edges, axis=1)
    _, uses = np.unique(edges, axis=0, return_counts=True)
    if (uses > 2).any():
        raise MapFormatError(f"{path}: the mesh is non-manifold ({int((uses > 2).sum())} edges shared by more than two faces)")
    if not resolution > 0 or not np.isfinite(resolution):
        raise MapFormatError(f"--resolution must be a positive number of metres, got {resolution}")
    lo, hi = mesh.bounds
    _frame(lo, hi, resolution, clearance, max_memory_mb)
    watertight = bool(mesh.is_watertight)
    voxels = mesh.voxelized(pitch=resolution)
    if watertight:
        voxels = voxels.fill()
    centres = np.asarray(voxels.points, dtype=np.float64)
    return bin_points(centres, resolution, clearance, max_memory_mb=max_memory_mb,
                      metadata={"source": path.name, "filled": watertight})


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
                 max_memory_mb: float = DEFAULT_MAX_MEMORY_MB) -> OccupancyGrid:
    """An OctoMap file's leaves on a grid of ``resolution``; see the module notes."""
    import pyoctomap

    path = Path(path)
    if unknown not in ("occupied", "free"):
        raise MapFormatError(f"--unknown must be 'occupied' or 'free', got {unknown!r}")
    if not resolution > 0 or not np.isfinite(resolution):
        raise MapFormatError(f"--resolution must be a positive number of metres, got {resolution}")
    tree = pyoctomap.OcTree(0.1)
    with _quiet_stderr():
        loaded = tree.readBinary(str(path)) if path.suffix.lower() == ".bt" else tree.read(str(path))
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
    origin, shape = _frame((centres - half).min(axis=0), (centres + half).max(axis=0), resolution, clearance, max_memory_mb)
    grid = np.full(shape, unknown == "occupied", dtype=bool)
    top = np.array(shape)
    for blocked in (False, True):
        for centre, h in zip(centres[occupied == blocked], half[occupied == blocked]):
            lo_edge, hi_edge = (centre - h - origin) / resolution, (centre + h - origin) / resolution
            if blocked:
                lo, hi = np.floor(lo_edge).astype(np.int64), np.ceil(hi_edge).astype(np.int64)
            else:
                lo, hi = np.ceil(lo_edge - 0.5).astype(np.int64), np.floor(hi_edge - 0.5).astype(np.int64) + 1
            lo, hi = np.clip(lo, 0, top), np.clip(hi, 0, top)
            grid[lo[0]:hi[0], lo[1]:hi[1], lo[2]:hi[2]] = blocked
    return OccupancyGrid(grid, resolution, origin, {"clearance": clearance, "source": path.name, "unknown": unknown})


def import_map(path: str | os.PathLike, resolution: float, clearance: float, *, min_points: int = 1,
               max_memory_mb: float = DEFAULT_MAX_MEMORY_MB, unknown: str = "occupied") -> OccupancyGrid:
    """Any supported file as an occupancy grid; a ``.ply`` with faces is a mesh, without them a cloud."""
    path = Path(path)
    if not path.is_file():
        raise MapFormatError(f"file not found: {path}")
    suffix = path.suffix.lower()
    if suffix == ".3dmap":
        return read_3dmap(path)
    if suffix in OCTOMAP_FORMATS:
        return octomap_grid(path, resolution, clearance, unknown=unknown, max_memory_mb=max_memory_mb)
    if suffix in MESH_FORMATS or (suffix == ".ply" and len(getattr(_trimesh_load(path), "faces", ())) > 0):
        return mesh_grid(path, resolution, clearance, max_memory_mb=max_memory_mb)
    points = read_points(path)
    return bin_points(points, resolution, clearance, min_points=min_points, max_memory_mb=max_memory_mb,
                      metadata={"source": path.name, "min_points": min_points})
