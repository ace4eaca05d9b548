"""The registry of map file formats: what each extension holds and how it is read.

``map`` files hold voxels and load as they are (:func:`pierguard.world.io.load_map`);
every other kind is a scan that ``pierguard import`` voxelises at a resolution
(:func:`pierguard.world.importers.import_map`). A ``.ply`` holds a mesh when it has
faces and a point cloud otherwise.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from pierguard.errors import MapFormatError

KINDS = ("map", "mesh", "cloud", "octomap", "mesh or cloud")


@dataclass(frozen=True)
class MapFormat:
    """One file extension: its kind (one of :data:`KINDS`) and a description for help texts."""

    suffix: str
    kind: str
    description: str


MAP_FORMATS: dict[str, MapFormat] = {f.suffix: f for f in (
    MapFormat(".npz", "map", "PierGuard map"),
    MapFormat(".3dmap", "map", "Moving AI 3-D voxel map (1 m voxels)"),
    MapFormat(".stl", "mesh", "STL mesh"),
    MapFormat(".obj", "mesh", "Wavefront OBJ mesh"),
    MapFormat(".dae", "mesh", "Collada mesh"),
    MapFormat(".ply", "mesh or cloud", "PLY mesh or point cloud"),
    MapFormat(".pcd", "cloud", "PCD point cloud (ASCII or binary)"),
    MapFormat(".xyz", "cloud", "XYZ point table"),
    MapFormat(".csv", "cloud", "CSV point table"),
    MapFormat(".bt", "octomap", "OctoMap binary tree"),
    MapFormat(".ot", "octomap", "OctoMap full tree"),
)}
"""Every extension PierGuard reads, by suffix."""


def map_format(path: str | Path, kinds: tuple[str, ...] = KINDS) -> MapFormat:
    """The registered format of ``path`` among ``kinds``; a one-line :class:`MapFormatError` otherwise."""
    path = Path(path)
    found = MAP_FORMATS.get(path.suffix.lower())
    if found is None or found.kind not in kinds:
        known = ", ".join(s for s, f in MAP_FORMATS.items() if f.kind in kinds)
        hint = "; import a scan with 'pierguard import' first" if found is not None else ""
        raise MapFormatError(f"{path}: unknown map type {path.suffix or '(no extension)'}; expected {known}{hint}")
    return found


def described(kinds: tuple[str, ...] = KINDS) -> str:
    """The formats of ``kinds`` as one line for help texts: ``.stl .obj ... (meshes), ...``."""
    groups: dict[str, list[str]] = {}
    for f in MAP_FORMATS.values():
        if f.kind in kinds:
            groups.setdefault(f.kind, []).append(f.suffix)
    return "; ".join(f"{kind}: {' '.join(suffixes)}" for kind, suffixes in groups.items())
