"""Reading and writing occupancy grids as ``.npz`` without pickle.

A PierGuard map file is a NumPy ``.npz`` archive holding three arrays:

``occupancy_bits``
    ``uint8``, the C-order occupancy packed with :func:`numpy.packbits`.
``shape``
    ``int64``, shape (3,): voxels along x, y, z.
``meta_json``
    ``uint8``, UTF-8 JSON with ``format``, ``version``, ``resolution``, ``origin``
    and a free-form ``metadata`` object.

It is always read with ``allow_pickle=False``.
"""

from __future__ import annotations

import io
import json
import os
import zipfile
from pathlib import Path

import numpy as np

from pierguard.errors import MapFormatError
from pierguard.fileio import atomic_write
from pierguard.world.formats import MapSource, find_format, map_format
from pierguard.world.grid import OccupancyGrid, check_grid_size

FORMAT_NAME = "pierguard-grid"
FORMAT_VERSION = 1


def save_grid(grid: OccupancyGrid, path: str | os.PathLike) -> Path:
    """Write ``grid`` to ``path`` (``.npz``) atomically.

    Parameters
    ----------
    grid : OccupancyGrid
        The map to store.
    path : path-like
        Destination file.

    Returns
    -------
    Path
        The written path.
    """
    meta = {
        "format": FORMAT_NAME,
        "version": FORMAT_VERSION,
        "resolution": grid.resolution,
        "origin": grid.origin.tolist(),
        "metadata": grid.metadata,
    }
    arrays = {
        "occupancy_bits": np.packbits(grid.occupancy.reshape(-1)),
        "shape": np.array(grid.shape, dtype=np.int64),
        "meta_json": np.frombuffer(json.dumps(meta, sort_keys=True).encode("utf-8"), dtype=np.uint8),
    }
    return atomic_write(path, lambda handle: np.savez_compressed(handle, **arrays))


def load_grid(path: str | os.PathLike) -> OccupancyGrid:
    """Read a map written by :func:`save_grid`.

    Raises
    ------
    MapFormatError
        When the file is missing, truncated, holds objects (pickle), or its arrays
        have the wrong dtype or shape.
    """
    return read_npz(MapSource(path, "map file not found"))


def read_npz(source: MapSource, **_) -> OccupancyGrid:
    """The map in ``source``'s bytes (the ``npz`` importer; see :func:`load_grid`)."""
    path = source.path
    if not zipfile.is_zipfile(io.BytesIO(source.data)):
        raise MapFormatError(f"{path}: truncated or not an .npz archive")
    try:
        with np.load(io.BytesIO(source.data), allow_pickle=False) as archive:
            missing = {"occupancy_bits", "shape", "meta_json"} - set(archive.files)
            if missing:
                raise MapFormatError(f"{path}: not a PierGuard map (missing {', '.join(sorted(missing))})")
            bits = archive["occupancy_bits"]
            shape = archive["shape"]
            meta_bytes = archive["meta_json"]
    except MapFormatError:
        raise
    except ValueError as exc:
        if "pickle" in str(exc).lower():
            raise MapFormatError(f"{path}: holds pickled objects, which PierGuard never loads") from None
        raise MapFormatError(f"{path}: unreadable map ({exc})") from None
    except (OSError, EOFError, zipfile.BadZipFile, KeyError) as exc:
        raise MapFormatError(f"{path}: truncated or not an .npz archive ({type(exc).__name__})") from None
    return _decode(path, bits, shape, meta_bytes)


def _decode(path: Path, bits: np.ndarray, shape: np.ndarray, meta_bytes: np.ndarray) -> OccupancyGrid:
    if shape.dtype.kind not in "iu" or shape.shape != (3,) or np.any(shape < 1):
        raise MapFormatError(f"{path}: 'shape' must be three positive integers, got {shape.tolist()}")
    if bits.dtype != np.uint8 or bits.ndim != 1:
        raise MapFormatError(f"{path}: 'occupancy_bits' must be a 1-D uint8 array, got {bits.dtype} {bits.shape}")
    check_grid_size(shape.tolist(), f"{path}: the map")
    count = int(np.prod(shape.astype(np.int64)))
    if bits.size != (count + 7) // 8:
        raise MapFormatError(f"{path}: 'occupancy_bits' holds {bits.size} bytes, shape {shape.tolist()} needs {(count + 7) // 8}")
    if meta_bytes.dtype != np.uint8 or meta_bytes.ndim != 1:
        raise MapFormatError(f"{path}: 'meta_json' must be a 1-D uint8 array")
    try:
        meta = json.loads(meta_bytes.tobytes().decode("utf-8"))
        if meta.get("format") != FORMAT_NAME:
            raise MapFormatError(f"{path}: format is {meta.get('format')!r}, expected {FORMAT_NAME!r}")
        if meta.get("version") != FORMAT_VERSION:
            raise MapFormatError(f"{path}: format version {meta.get('version')!r} is not supported")
        occupancy = np.unpackbits(bits, count=count).astype(bool).reshape(tuple(int(s) for s in shape))
        return OccupancyGrid(occupancy, meta["resolution"], meta["origin"], meta.get("metadata", {}))
    except MapFormatError:
        raise
    except (UnicodeDecodeError, json.JSONDecodeError, KeyError, TypeError, ValueError, AttributeError) as exc:
        raise MapFormatError(f"{path}: bad metadata ({exc})") from None


def load_map(path: str | os.PathLike) -> OccupancyGrid:
    """Load a voxel map by its importer (a ``map`` kind of :data:`pierguard.world.formats.MAP_FORMATS`).

    Raises
    ------
    MapFormatError
        For a missing file, an extension that is not a voxel map or malformed content.
    """
    map_format(path, ("map",))  # a scan's suffix is refused before the file is read
    source = MapSource(path, "map file not found")
    return find_format(source, ("map",)).read(source)
