"""Point clouds from files: PCD (ASCII and uncompressed binary), XYZ and CSV tables, PLY vertices.

PCD files are read here (fields ``x y z`` of any layout); XYZ and CSV as numbers, the
first three columns (a CSV header row is skipped); PLY through trimesh. A cloud with
NaN or infinite coordinates, or none at all, is refused. Each parser is the ``points``
of a cloud importer (:data:`pierguard.world.formats.MAP_FORMATS`) and reads the bytes
its :class:`~pierguard.world.formats.MapSource` holds.
"""

from __future__ import annotations

import io
import os

import numpy as np

from pierguard.errors import MapFormatError
from pierguard.world.formats import MapSource, find_format


def pcd_points(source: MapSource) -> np.ndarray:
    """The points of a PCD file (ASCII or uncompressed binary)."""
    path, data = source.path, source.data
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


def _table(source: MapSource, delimiter: str | None) -> np.ndarray:
    path = source.path
    lines = source.data.decode("utf-8").splitlines()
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


def xyz_points(source: MapSource) -> np.ndarray:
    """The first three columns of a whitespace-separated table."""
    return _table(source, None)


def csv_points(source: MapSource) -> np.ndarray:
    """The first three columns of a comma-separated table, its header row skipped."""
    return _table(source, ",")


def ply_points(source: MapSource) -> np.ndarray:
    """The vertices of a PLY file."""
    return np.asarray(load_trimesh(source).vertices, dtype=np.float64)


def read_points(path: str | os.PathLike | MapSource) -> np.ndarray:
    """Points (n, 3) of a point-cloud file (or a PLY mesh's vertices), by its importer; see the module notes."""
    source = MapSource.of(path)
    try:
        points = find_format(source, ("cloud", "mesh")).read_points(source)
    except (UnicodeDecodeError, OSError) as exc:
        raise MapFormatError(f"{source.path}: unreadable point cloud ({exc})") from None
    if len(points) == 0:
        raise MapFormatError(f"{source.path}: the point cloud is empty")
    bad = int(np.count_nonzero(~np.isfinite(points).all(axis=1)))
    if bad:
        raise MapFormatError(f"{source.path}: {bad} points have NaN or infinite coordinates")
    return points


def load_trimesh(path: str | os.PathLike | MapSource):
    """The trimesh object of a mesh or PLY file, from the bytes its source holds; a one-line error for an unreadable
    one."""
    import trimesh

    source = MapSource.of(path)
    path = source.path
    try:
        return trimesh.load(io.BytesIO(source.data), file_type=source.suffix.lstrip("."))
    except Exception as exc:  # trimesh raises many kinds for a bad file
        raise MapFormatError(f"{path}: not a readable {path.suffix.lstrip('.').upper()} file ({str(exc)[:100]})") from None
