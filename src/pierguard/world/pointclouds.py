"""Point clouds from files: PCD (ASCII and uncompressed binary), XYZ and CSV tables, PLY vertices.

PCD files are read here (fields ``x y z`` of any layout); XYZ and CSV as numbers, the
first three columns (a CSV header row is skipped); PLY through trimesh. A cloud with
NaN or infinite coordinates, or none at all, is refused.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from pierguard.errors import MapFormatError
from pierguard.world.formats import described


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
            points = np.asarray(load_trimesh(path).vertices, dtype=np.float64)
        else:
            raise MapFormatError(f"{path}: not a point cloud ({described(('cloud', 'mesh or cloud'))})")
    except (UnicodeDecodeError, OSError) as exc:
        raise MapFormatError(f"{path}: unreadable point cloud ({exc})") from None
    if len(points) == 0:
        raise MapFormatError(f"{path}: the point cloud is empty")
    bad = int(np.count_nonzero(~np.isfinite(points).all(axis=1)))
    if bad:
        raise MapFormatError(f"{path}: {bad} points have NaN or infinite coordinates")
    return points


def load_trimesh(path: Path):
    """The trimesh object of a mesh or PLY file; a one-line error for an unreadable one."""
    import trimesh

    try:
        return trimesh.load(path)
    except Exception as exc:  # trimesh raises many kinds for a bad file
        raise MapFormatError(f"{path}: not a readable {path.suffix.lstrip('.').upper()} file ({str(exc)[:100]})") from None
