"""Readers and a writer for the Moving AI 3-D voxel benchmark formats.

``.3dmap``
    First line ``voxel W H D``; then one ``x y z`` line (0-based) per blocked voxel.
    Loaded with resolution 1 m and origin (0, 0, 0), so voxel ``(i, j, k)`` has its
    centre at ``(i + 0.5, j + 0.5, k + 0.5)``.
``.3dscen``
    ``version 1``, the map file name, then ``sx sy sz gx gy gz optimal_length ratio``
    lines (voxel indices).
"""

from __future__ import annotations

import io
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pierguard.errors import MapFormatError
from pierguard.fileio import atomic_write
from pierguard.world.formats import MapSource
from pierguard.world.grid import OccupancyGrid, check_grid_size


def read_3dmap(path: str | os.PathLike | MapSource, **_) -> OccupancyGrid:
    """Read a Moving AI ``.3dmap`` file.

    Parameters
    ----------
    path : path-like or MapSource
        The map file (the ``3dmap`` importer reads a :class:`~pierguard.world.formats.MapSource`).

    Returns
    -------
    OccupancyGrid
        Shape ``(W, H, D)``, resolution 1 m, origin at zero.

    Raises
    ------
    MapFormatError
        On a missing file, a bad header, a malformed line or a voxel out of range.
    """
    source = path if isinstance(path, MapSource) else MapSource(path, "map file not found")
    path = source.path
    header, _, body = source.data.partition(b"\n")
    fields = header.split()
    if len(fields) != 4 or fields[0] != b"voxel":
        raise MapFormatError(f"{path}: first line must be 'voxel W H D', got {header[:60]!r}")
    try:
        shape = tuple(int(f) for f in fields[1:])
    except ValueError:
        raise MapFormatError(f"{path}: map size must be three integers, got {header[:60]!r}") from None
    if min(shape) < 1:
        raise MapFormatError(f"{path}: map size must be positive, got {' '.join(map(str, shape))}")
    check_grid_size(shape, f"{path}: the map")
    try:
        voxels = np.loadtxt(io.BytesIO(body), dtype=np.int64, ndmin=2) if body.strip() else np.empty((0, 3), np.int64)
    except ValueError as exc:
        raise MapFormatError(f"{path}: malformed voxel line ({exc})") from None
    if voxels.shape[1] != 3:
        raise MapFormatError(f"{path}: voxel lines must hold three integers, found {voxels.shape[1]}")
    if voxels.size and (voxels.min() < 0 or np.any(voxels.max(axis=0) >= np.array(shape))):
        raise MapFormatError(f"{path}: a blocked voxel lies outside the {shape} map")
    occupancy = np.zeros(shape, dtype=bool)
    occupancy[voxels[:, 0], voxels[:, 1], voxels[:, 2]] = True
    return OccupancyGrid(occupancy, 1.0, (0.0, 0.0, 0.0), {"source": path.name, "format": "3dmap"})


def write_3dmap(grid: OccupancyGrid, path: str | os.PathLike) -> Path:
    """Write ``grid``'s blocked voxels as a ``.3dmap`` file (resolution and origin dropped)."""
    voxels = np.argwhere(grid.occupancy)

    def write(handle) -> None:
        handle.write(("voxel %d %d %d\n" % grid.shape).encode())
        np.savetxt(handle, voxels, fmt="%d")

    return atomic_write(path, write)


@dataclass(frozen=True)
class Scenario:
    """One ``.3dscen`` line: voxel start and goal and the published optimal length."""

    start: tuple[int, int, int]
    goal: tuple[int, int, int]
    optimal_length: float
    ratio: float


def read_3dscen(path: str | os.PathLike) -> tuple[str, list[Scenario]]:
    """Read a ``.3dscen`` file.

    Returns
    -------
    map_name : str
        The map file named on the second line.
    scenarios : list of Scenario
        One per problem line.
    """
    path = Path(path)
    if path.is_dir():
        raise MapFormatError(f"{path}: is a folder, not a scenario file")
    if not path.is_file():
        raise MapFormatError(f"scenario file not found: {path}")
    lines = [line.strip() for line in path.read_text(errors="replace").splitlines() if line.strip()]
    if len(lines) < 2 or lines[0].split() != ["version", "1"]:
        raise MapFormatError(f"{path}: a .3dscen file starts with 'version 1' and a map name")
    scenarios = []
    for number, line in enumerate(lines[2:], start=3):
        fields = line.split()
        try:
            values = [int(f) for f in fields[:6]] + [float(f) for f in fields[6:8]]
        except ValueError:
            values = []
        if len(values) != 8:
            raise MapFormatError(f"{path}:{number}: expected 'sx sy sz gx gy gz optimal_length ratio'")
        scenarios.append(Scenario(tuple(values[0:3]), tuple(values[3:6]), values[6], values[7]))
    return lines[1], scenarios
