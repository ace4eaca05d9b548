"""A disk cache of inflated maps, keyed by (map fingerprint, clearance), never trusted without both.

An entry is an ``.npz`` read with ``allow_pickle=False``: the bit-packed inflated
voxels, the fingerprint of the map they were inflated from, the radius, the inflation
rule's version and a SHA-256 digest of all of them. A load recomputes the map's
fingerprint and the digest and uses the entry only when everything matches; anything
else (a changed map, another radius, a damaged or foreign file) is reported and
rebuilt. Entries are written atomically, and the cache stays under
``PIERGUARD_CACHE_MB`` megabytes by removing the entries used longest ago.

The folder is ``$PIERGUARD_CACHE_DIR/inflated`` when that variable is set (``off``
turns the cache off), else ``<user cache>/pierguard/inflated``. Maps under
:data:`MIN_VOXELS` are not cached: inflating them is quicker than reading a file.
"""

from __future__ import annotations

import hashlib
import os
import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pierguard.fileio import atomic_write
from pierguard.world.grid import OccupancyGrid

RULE_VERSION = 1
"""Version of the inflation rule (:meth:`pierguard.world.grid.OccupancyGrid.inflate`); entries of another are rebuilt."""
MIN_VOXELS = 4_000_000
"""Maps with fewer voxels are inflated, not cached."""
DEFAULT_CACHE_MB = 4096.0
"""Default size cap of the whole inflation cache, megabytes."""
DIR_ENV, SIZE_ENV = "PIERGUARD_CACHE_DIR", "PIERGUARD_CACHE_MB"


@dataclass(frozen=True)
class CacheLookup:
    """The outcome of one look into the cache.

    Attributes
    ----------
    occupancy : ndarray of bool, shape (nx, ny, nz), or None
        The inflated voxels when the entry was valid.
    path : Path or None
        The entry's file (None when the cache is off or the map is small).
    problem : str or None
        Why an entry that was there was not used.
    """

    occupancy: np.ndarray | None
    path: Path | None
    problem: str | None = None


def cache_folder() -> Path | None:
    """The cache's folder, or None when ``PIERGUARD_CACHE_DIR=off``."""
    value = os.environ.get(DIR_ENV)
    if value is not None:
        return None if value.strip().lower() in ("off", "") else Path(value) / "inflated"
    base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    return base / "pierguard" / "inflated"


def entry_path(fingerprint: str, radius: float) -> Path | None:
    """The file of the entry for a map's ``fingerprint`` inflated by ``radius`` metres (None when the cache is off)."""
    folder = cache_folder()
    return None if folder is None else folder / f"{fingerprint}-{float(radius).hex()}-r{RULE_VERSION}.npz"


def _digest(fingerprint: str, radius: float, shape: np.ndarray, packed: np.ndarray) -> str:
    digest = hashlib.sha256(f"{fingerprint}|{float(radius).hex()}|{RULE_VERSION}".encode())
    digest.update(np.asarray(shape, dtype=np.int64).tobytes())
    digest.update(packed.tobytes())
    return digest.hexdigest()


def lookup(fingerprint: str, shape: tuple[int, int, int], radius: float) -> CacheLookup:
    """The cached inflation of the map with ``fingerprint`` and ``shape`` by ``radius`` metres, when valid."""
    path = entry_path(fingerprint, radius) if np.prod(shape, dtype=np.float64) >= MIN_VOXELS else None
    if path is None or not path.is_file():
        return CacheLookup(None, path)
    try:
        with np.load(path, allow_pickle=False) as entry:
            source, stored_radius = str(entry["source"]), float(entry["radius"])
            rule, stored_shape = int(entry["rule"]), entry["shape"].astype(np.int64)
            packed, digest = entry["packed"], str(entry["digest"])
    except (OSError, KeyError, ValueError, zipfile.BadZipFile) as exc:
        return CacheLookup(None, path, f"unreadable ({type(exc).__name__})")
    if source != fingerprint or stored_radius != float(radius) or rule != RULE_VERSION:
        return CacheLookup(None, path, f"made for map {source} at {stored_radius:g} m (rule {rule})")
    if tuple(stored_shape) != tuple(shape) or digest != _digest(source, stored_radius, stored_shape, packed):
        return CacheLookup(None, path, "its digest does not match its content")
    count = int(np.prod(stored_shape))
    if packed.size != (count + 7) // 8:
        return CacheLookup(None, path, "its content has the wrong size")
    occupancy = np.unpackbits(packed, count=count).astype(bool).reshape(tuple(stored_shape))
    os.utime(path)  # most recently used
    return CacheLookup(occupancy, path)


def store(path: Path, fingerprint: str, radius: float, occupancy: np.ndarray) -> bool:
    """Write an entry atomically and keep the cache under its size cap; False when the folder cannot be written."""
    shape = np.array(occupancy.shape, dtype=np.int64)
    packed = np.packbits(occupancy.reshape(-1))
    fields = {"source": np.array(fingerprint), "radius": np.array(float(radius)), "rule": np.array(RULE_VERSION),
              "shape": shape, "packed": packed, "digest": np.array(_digest(fingerprint, radius, shape, packed))}
    try:
        atomic_write(path, lambda handle: np.savez(handle, **fields))
    except OSError:
        return False
    _trim(path.parent, keep=path)
    return True


def _trim(folder: Path, keep: Path) -> None:
    """Remove the least recently used entries until the folder fits ``PIERGUARD_CACHE_MB``."""
    try:
        cap = float(os.environ.get(SIZE_ENV, DEFAULT_CACHE_MB)) * 1e6
    except ValueError:
        cap = DEFAULT_CACHE_MB * 1e6
    entries = sorted(folder.glob("*.npz"), key=lambda p: p.stat().st_mtime)
    total = sum(p.stat().st_size for p in entries)
    for entry in entries:
        if total <= cap:
            break
        if entry != keep:
            total -= entry.stat().st_size
            entry.unlink(missing_ok=True)


def inflate_cached(grid: OccupancyGrid, radius: float) -> tuple[OccupancyGrid, CacheLookup]:
    """``grid.inflate(radius)`` (:class:`~pierguard.world.grid.OccupancyGrid`), read from the cache when a valid entry exists.

    Returns
    -------
    inflated : OccupancyGrid
    lookup : CacheLookup
        Where the entry lies and, when one was there but not used, why.
    """
    radius = float(radius)
    if radius == 0 or not np.isfinite(radius) or np.prod(grid.shape, dtype=np.float64) < MIN_VOXELS:
        return grid.inflate(radius), CacheLookup(None, None)
    fingerprint = grid.fingerprint()
    found = lookup(fingerprint, grid.shape, radius)
    if found.occupancy is not None:
        meta = {**grid.metadata, "inflation_radius": radius}
        return OccupancyGrid(found.occupancy, grid.resolution, grid.origin, meta), found
    inflated = grid.inflate(radius)
    if found.path is not None:
        store(found.path, fingerprint, radius, inflated.occupancy)
    return inflated, found
