"""The importer registry: every map file PierGuard reads, by what it holds, its suffixes and a sniff.

``map`` formats hold voxels and load as they are (:func:`pierguard.world.io.load_map`);
every other kind is a scan that ``pierguard import`` voxelises at a resolution
(:func:`pierguard.world.importers.import_map`). The dispatch is the registry: the first
entry whose suffixes hold the file's and whose ``sniff`` (where a suffix is ambiguous,
as ``.ply`` is: a mesh when its header declares faces, a point cloud otherwise) accepts
the file's first bytes reads it. A file is read once: :class:`MapSource` keeps the
bytes the sniff saw for the reader.

A built-in reader is named ``"module:function"`` and imported on first use (the readers
import this module; a new entry may give the function itself), and is called as ``read(source, **options)`` with the import options of
:func:`~pierguard.world.importers.import_map` (a ``map`` reader takes none).
"""

from __future__ import annotations

import importlib
import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from pierguard.errors import MapFormatError
from pierguard.registry import Registry

KINDS = ("map", "mesh", "cloud", "octomap")
HEAD_BYTES = 1 << 16
"""Bytes a sniff sees: the start of the file."""


class MapSource:
    """A map file and its bytes, read at most once (on the first :attr:`data` or :attr:`head`).

    Raises
    ------
    MapFormatError
        When ``path`` is a folder or no file.
    """

    def __init__(self, path: str | os.PathLike, missing: str = "file not found") -> None:
        self.path = Path(path)
        if self.path.is_dir():
            raise MapFormatError(f"{self.path}: is a folder, not a map file")
        if not self.path.is_file():
            raise MapFormatError(f"{missing}: {self.path}")
        self._data: bytes | None = None

    @classmethod
    def of(cls, source: str | os.PathLike | MapSource) -> MapSource:
        """``source`` itself when it already is one."""
        return source if isinstance(source, MapSource) else cls(source)

    @property
    def suffix(self) -> str:
        return self.path.suffix.lower()

    @property
    def data(self) -> bytes:
        """The whole file."""
        if self._data is None:
            try:
                self._data = self.path.read_bytes()
            except OSError as exc:
                raise MapFormatError(f"{self.path}: unreadable ({exc.strerror or exc})") from None
        return self._data

    @property
    def head(self) -> bytes:
        """The first :data:`HEAD_BYTES` of the file."""
        return self.data[:HEAD_BYTES]


@dataclass(frozen=True)
class MapFormat:
    """An importer: the file suffixes it reads, the kind it holds (one of :data:`KINDS`) and its reader.

    Attributes
    ----------
    name : str
    description : str
    suffixes : tuple of str
        Lower case, with the dot.
    kind : str
    reader : str or callable
        The reader, or its ``"module:function"`` (imported by :attr:`read` on first use); see the module notes.
    sniff : callable, optional
        ``sniff(head) -> bool`` on the file's first bytes, for a suffix several entries share.
    points : str or callable, optional
        A cloud's parser (or its ``"module:function"``) giving its points (n, 3) metres from a :class:`MapSource`
        (:func:`pierguard.world.pointclouds.read_points`).
    """

    name: str
    description: str
    suffixes: tuple[str, ...]
    kind: str
    reader: str | Callable[..., object]
    sniff: Callable[[bytes], bool] | None = None
    points: str | Callable[[MapSource], object] | None = None

    @property
    def read(self) -> Callable[..., object]:
        """The reader, ``read(source, **options) -> OccupancyGrid``."""
        return _resolve(self.reader)

    @property
    def suffix(self) -> str:
        """The first of :attr:`suffixes`."""
        return self.suffixes[0]

    @property
    def read_points(self) -> Callable[[MapSource], object]:
        """A cloud's point parser (see :attr:`points`)."""
        if self.points is None:
            raise MapFormatError(f"{self.name} files hold no point cloud")
        return _resolve(self.points)


def _resolve(reference: str | Callable) -> Callable:
    if callable(reference):
        return reference
    module, _, attr = reference.partition(":")
    return getattr(importlib.import_module(module), attr)


def _ply_has_faces(head: bytes) -> bool:
    """Whether a PLY header declares at least one face; a header that does not end within ``head`` is taken for a
    mesh's (its surfaces are then never read as free water)."""
    if b"end_header" not in head:
        return True
    for line in head.split(b"end_header", 1)[0].splitlines():
        words = line.split()
        if len(words) == 3 and words[0] == b"element" and words[1] == b"face":
            return words[2].isdigit() and int(words[2]) > 0
    return False


_SCAN, _CLOUD = "pierguard.world.importers", "pierguard.world.pointclouds"
MAP_FORMATS: Registry[MapFormat] = Registry("importer", (
    MapFormat("npz", "PierGuard map", (".npz",), "map", "pierguard.world.io:read_npz"),
    MapFormat("3dmap", "Moving AI 3-D voxel map (1 m voxels)", (".3dmap",), "map", "pierguard.world.movingai:read_3dmap"),
    MapFormat("mesh", "STL, Wavefront OBJ or Collada mesh", (".stl", ".obj", ".dae"), "mesh", f"{_SCAN}:read_mesh"),
    MapFormat("ply-mesh", "PLY mesh (a header declaring faces)", (".ply",), "mesh", f"{_SCAN}:read_mesh", _ply_has_faces,
              points=f"{_CLOUD}:ply_points"),
    MapFormat("ply-cloud", "PLY point cloud (vertices only)", (".ply",), "cloud", f"{_SCAN}:read_cloud",
              points=f"{_CLOUD}:ply_points"),
    MapFormat("pcd", "PCD point cloud (ASCII or binary)", (".pcd",), "cloud", f"{_SCAN}:read_cloud",
              points=f"{_CLOUD}:pcd_points"),
    MapFormat("xyz", "XYZ point table", (".xyz",), "cloud", f"{_SCAN}:read_cloud", points=f"{_CLOUD}:xyz_points"),
    MapFormat("csv", "CSV point table (a header row is skipped)", (".csv",), "cloud", f"{_SCAN}:read_cloud",
              points=f"{_CLOUD}:csv_points"),
    MapFormat("octomap", "OctoMap binary (.bt) or full (.ot) tree", (".bt", ".ot"), "octomap", f"{_SCAN}:read_octomap"),
))
"""Every importer, by name; :func:`find_format` picks one for a file."""

IMPORTERS = MAP_FORMATS
"""The importer registry under its family's name."""


def _suffixes(kinds: tuple[str, ...]) -> list[str]:
    return list(dict.fromkeys(s for f in MAP_FORMATS.values() if f.kind in kinds for s in f.suffixes))


def find_format(source: MapSource, kinds: tuple[str, ...] = KINDS) -> MapFormat:
    """The importer of ``source`` among ``kinds``: the first whose suffixes hold its suffix and whose sniff, if any,
    accepts its head; a one-line :class:`MapFormatError` otherwise."""
    path, suffix = source.path, source.suffix
    candidates = [f for f in MAP_FORMATS.values() if suffix in f.suffixes]
    for spec in candidates:
        if spec.sniff is None or spec.sniff(source.head):
            if spec.kind in kinds:
                return spec
            break
    hint = "; import a scan with 'pierguard import' first" if candidates else ""
    raise MapFormatError(f"{path}: unknown map type {suffix or '(no extension)'}; "
                         f"expected {', '.join(_suffixes(kinds))}{hint}")


def map_format(path: str | os.PathLike, kinds: tuple[str, ...] = KINDS) -> MapFormat:
    """The first importer of ``path``'s suffix among ``kinds`` (no sniff: the file is not read)."""
    path = Path(path)
    for spec in MAP_FORMATS.values():
        if path.suffix.lower() in spec.suffixes and spec.kind in kinds:
            return spec
    known = any(path.suffix.lower() in f.suffixes for f in MAP_FORMATS.values())
    hint = "; import a scan with 'pierguard import' first" if known else ""
    raise MapFormatError(f"{path}: unknown map type {path.suffix or '(no extension)'}; "
                         f"expected {', '.join(_suffixes(kinds))}{hint}")


def described(kinds: tuple[str, ...] = KINDS) -> str:
    """The suffixes of ``kinds`` as one line for help texts: ``map: .npz .3dmap; mesh: .stl ...``."""
    groups: dict[str, list[str]] = {}
    for f in MAP_FORMATS.values():
        if f.kind in kinds:
            group = groups.setdefault(f.kind, [])
            group.extend(s for s in f.suffixes if s not in group)
    return "; ".join(f"{kind}: {' '.join(suffixes)}" for kind, suffixes in groups.items())
