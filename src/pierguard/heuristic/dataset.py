"""The labelled dataset: maps, start/goal problems, A* paths and dilated path masks.

A dataset is a folder of shards and a ``manifest.json`` (PierGuard Sec. V.A: about
30,000 samples, 80 % for training and validation, 20 % on unseen maps for testing).

Map ``k`` (a global index) draws its family (by default map 1, map 2, random 10 %,
random 30 %; any of :data:`FAMILY_BUILDERS`) and its layout from ``SeedSequence([seed, k])``; it carries
:attr:`DatasetSpec.problems_per_map` problems, half of them hard when the map allows
(see :func:`pierguard.problems.generate.sample_problems`). Every fifth map
(``k % 5 == 4``) belongs to the test split, so test maps are never seen in training.
A map with no room for its problems is redrawn from ``SeedSequence([seed, k, attempt])``.
The label is the voxel path of :attr:`DatasetSpec.label_path` (grid A* by default,
or any-angle Lazy Theta*: :data:`pierguard.heuristic.labels.LABEL_PATHS`) dilated by
:attr:`DatasetSpec.dilation` voxels (26-connected steps) within the inflated free space.

Shard ``s`` holds maps ``s * maps_per_shard ...`` and depends only on the seed, the
spec and ``s``: shards are written atomically with fixed zip timestamps, so a build
killed at any moment and run again skips the finished shards and ends byte-identical
to an uninterrupted build.

Shard arrays (``numpy.load(..., allow_pickle=False)``):

==================  ===============  ==============================================
``map_occupancy``   uint8 (m, b)     inflated occupancy, C order, ``packbits``
``map_family``      uint8 (m,)       index into the spec's ``families``
``map_index``       int64 (m,)       global map index ``k``
``sample_map``      int32 (n,)       row of the sample's map in this shard
``split``           uint8 (n,)       0 train, 1 test
``start``/``goal``  int16 (n, 3)     voxel indices
``path_offsets``    int64 (n + 1,)   sample ``i``'s path is rows ``o[i]:o[i+1]``
``path_voxels``     int16 (p, 3)     the label paths' voxels
``mask``            uint8 (n, b)     dilated path masks, ``packbits``
==================  ===============  ==============================================
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pierguard.errors import PierGuardError
from pierguard.fileio import atomic_write_text, read_document, write_npz
from pierguard.heuristic.labels import LABEL_PATHS, path_mask
from pierguard.heuristic.tile_data import TILE_SOURCES, is_tile_family, source_of, tile_problem
from pierguard.heuristic.tiles import TILE
from pierguard.problems.generate import sample_problems
from pierguard.problems.problem import DEFAULT_CLEARANCE, Problem
from pierguard.workers import Workers
from pierguard.world import scenes
from pierguard.world.grid import OccupancyGrid

GENERATOR_VERSION = 1
FORMAT = "pierguard-dataset"
FAMILIES = ("map1", "map2", "random10", "random30")
"""The map families of a dataset unless its spec names others (the shipped model's)."""
MANIFEST = "manifest.json"
TEST_EVERY = 5
DEFAULT_DILATION = 4
"""Label dilation in map voxels: 2 m at 0.5 m, wide enough that a planner confined to the corridor can
still reach the optimum's neighbourhood (a narrower corridor holds it above the optimum)."""


class DatasetError(PierGuardError):
    """A dataset folder is missing, incomplete, corrupt or built with another spec."""


@dataclass(frozen=True)
class DatasetSpec:
    """What a dataset build makes; two builds with the same spec are byte-identical."""

    samples: int
    size: int = 64
    seed: int = 0
    problems_per_map: int = 4
    """Problems on each map (1 for tile families: a tile's problem is the route's way through it)."""
    maps_per_shard: int = 32
    dilation: int = DEFAULT_DILATION
    resolution: float = 0.5
    clearance: float = DEFAULT_CLEARANCE
    families: tuple[str, ...] = FAMILIES
    label_path: str = "astar"

    def __post_init__(self) -> None:
        if self.label_path not in LABEL_PATHS:
            raise DatasetError(f"--label-path must be one of {', '.join(LABEL_PATHS)}, got {self.label_path!r}")
        known = (*FAMILY_BUILDERS, *TILE_SOURCES)
        unknown = [f for f in self.families if f not in known]
        if not self.families or unknown or len(set(self.families)) != len(self.families):
            raise DatasetError(f"--families must name distinct families of {', '.join(known)}; "
                               f"got {', '.join(self.families) or 'none'}")
        tiles = [is_tile_family(f) for f in self.families]
        if any(tiles) and not (all(tiles) and self.size == TILE):
            raise DatasetError(f"tile families ({', '.join(TILE_SOURCES)}) go alone, with --size {TILE}")
        if any(tiles):  # a tile's one problem is the route's way through it
            object.__setattr__(self, "problems_per_map", 1)
        if self.samples < 1:
            raise DatasetError(f"--samples must be at least 1, got {self.samples}")
        if not 8 <= self.size <= 256:
            raise DatasetError(f"--size must be between 8 and 256 voxels, got {self.size}")
        if self.seed < 0:
            raise DatasetError(f"--seed must be non-negative, got {self.seed}")
        if self.problems_per_map < 1 or self.maps_per_shard < 1 or self.dilation < 0:
            raise DatasetError("problems per map and maps per shard must be positive, the dilation non-negative")

    @property
    def maps(self) -> int:
        return -(-self.samples // self.problems_per_map)

    @property
    def shards(self) -> int:
        return -(-self.maps // self.maps_per_shard)

    def shard_name(self, shard: int) -> str:
        return f"shard-{shard:05d}.npz"


def make_map(spec: DatasetSpec, k: int, attempt: int = 0) -> tuple[int, OccupancyGrid]:
    """Index into ``spec.families`` and raw grid of global map ``k`` (``attempt`` > 0: a redraw)."""
    rng = np.random.default_rng(np.random.SeedSequence([spec.seed, k] + ([attempt] if attempt else [])))
    family = int(rng.integers(len(spec.families)))
    return family, FAMILY_BUILDERS[spec.families[family]](rng, spec)


def _scene(name: str) -> Callable[[np.random.Generator, DatasetSpec], OccupancyGrid]:
    return lambda rng, spec: scenes.SCENES[name].make(rng, shape=(spec.size,) * 3, resolution=spec.resolution)


def _random(density: float) -> Callable[[np.random.Generator, DatasetSpec], OccupancyGrid]:
    return lambda rng, spec: scenes.random_map(rng, size=spec.size, density=density, resolution=spec.resolution)


FAMILY_BUILDERS: dict[str, Callable[[np.random.Generator, DatasetSpec], OccupancyGrid]] = {
    "map1": _scene("map1"), "map2": _scene("map2"), "random10": _random(0.1), "random30": _random(0.3),
    "sheet_wall": _scene("sheet_wall"), "pile_bents": _scene("pile_bents"), "fender_rows": _scene("fender_rows"),
}
"""The map families a dataset can draw from: name -> ``build(rng, spec)``, cubic maps of ``spec.size``."""


def _problems(spec: DatasetSpec, grid: OccupancyGrid, k: int, count: int) -> list[Problem]:
    rng = np.random.default_rng(np.random.SeedSequence([spec.seed, k, 1]))
    hard = count // 2
    found: list[Problem] = []
    if hard:
        try:
            found = sample_problems(grid, hard, rng, clearance=spec.clearance, hard=True, max_tries=40)
        except PierGuardError:
            found = []
    return found + sample_problems(grid, count - len(found), rng, clearance=spec.clearance)


MAX_REDRAWS = 20
"""Redraws of a map on which no problem can be placed before the build fails."""


def labelled_map(spec: DatasetSpec, k: int, count: int) -> tuple[int, list[Problem]]:
    """Family and ``count`` problems of map ``k``, redrawing the map while it has no room for them (a tile family's
    map: its tile, :func:`pierguard.heuristic.tile_data.tile_problem`)."""
    if is_tile_family(spec.families[0]):
        source = source_of(k)
        family = int(np.random.default_rng(np.random.SeedSequence([spec.seed, source])).integers(len(spec.families)))
        for attempt in range(MAX_REDRAWS):
            try:
                return family, [tile_problem(spec.families[family], spec.seed, k, spec.clearance, attempt=attempt)]
            except PierGuardError:
                continue
        raise DatasetError(f"tile map {k}: no labelled tile in {MAX_REDRAWS} draws")
    for attempt in range(MAX_REDRAWS):
        family, grid = make_map(spec, k, attempt)
        try:
            return family, _problems(spec, grid, k, count)
        except PierGuardError:
            continue
    raise DatasetError(f"map {k}: no room for {count} problems in {MAX_REDRAWS} draws; use a larger --size")


def split_key(spec: DatasetSpec, k: int) -> int:
    """The index that puts map ``k`` in a split: the map's own, or a tile's source map's (so no source is in both)."""
    return source_of(k) if is_tile_family(spec.families[0]) else k


def build_shard(spec: DatasetSpec, shard: int) -> dict[str, np.ndarray]:
    """The arrays of shard ``shard`` (see the module notes)."""
    first = shard * spec.maps_per_shard
    maps = range(first, min(first + spec.maps_per_shard, spec.maps))
    occupancy, families, rows, splits, starts, goals, paths, masks = [], [], [], [], [], [], [], []
    for row, k in enumerate(maps):
        count = min(spec.problems_per_map, spec.samples - k * spec.problems_per_map)
        family, problems = labelled_map(spec, k, count)
        blocked = problems[0].checker.blocked
        occupancy.append(np.packbits(blocked.reshape(-1)))
        families.append(family)
        for problem in problems:
            voxels = LABEL_PATHS[spec.label_path](problem)
            rows.append(row)
            splits.append(int(split_key(spec, k) % TEST_EVERY == TEST_EVERY - 1))
            starts.append(voxels[0])
            goals.append(voxels[-1])
            paths.append(voxels.astype(np.int16))
            masks.append(np.packbits(path_mask(blocked.shape, voxels, spec.dilation, blocked).reshape(-1)))
    lengths = np.array([len(p) for p in paths], dtype=np.int64)
    return {
        "map_occupancy": np.stack(occupancy),
        "map_family": np.array(families, dtype=np.uint8),
        "map_index": np.array(list(maps), dtype=np.int64),
        "sample_map": np.array(rows, dtype=np.int32),
        "split": np.array(splits, dtype=np.uint8),
        "start": np.array(starts, dtype=np.int16),
        "goal": np.array(goals, dtype=np.int16),
        "path_offsets": np.concatenate([[0], np.cumsum(lengths)]).astype(np.int64),
        "path_voxels": np.concatenate(paths),
        "mask": np.stack(masks),
    }


def _sha256(path: Path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def _shard_arrays(job: tuple[DatasetSpec, int]) -> dict[str, np.ndarray]:
    return build_shard(*job)


def _spec_json(spec: DatasetSpec) -> dict:
    fields = dataclasses.asdict(spec)
    fields["families"] = list(spec.families)
    if spec.families == FAMILIES:
        del fields["families"]  # datasets built before families could be chosen keep their manifests
    if spec.label_path == "astar":
        del fields["label_path"]  # and those built before label paths could be chosen
    return {"format": FORMAT, "generator_version": GENERATOR_VERSION, "spec": fields}


def _check_folder(out: Path, spec: DatasetSpec) -> None:
    manifest = out / MANIFEST
    if not manifest.exists():
        if out.exists() and any(p.name.startswith("shard-") for p in out.iterdir()):
            raise DatasetError(f"{out} holds shards but no {MANIFEST}: not a PierGuard dataset folder")
        return
    held = read_document(manifest, "json", DatasetError, f"{manifest}: unreadable manifest (missing)",
                         f"{manifest}: unreadable manifest")
    if {k: held.get(k) for k in ("format", "generator_version", "spec")} != _spec_json(spec):
        raise DatasetError(f"{out} holds a dataset built with another spec; choose a new --out folder")


def build(spec: DatasetSpec, out: str | os.PathLike, *, jobs: int | None = None,
          progress: Callable[[int], None] | None = None, ray: str | None = None) -> dict:
    """Build (or resume) the dataset ``spec`` in folder ``out``; return the manifest.

    Parameters
    ----------
    spec : DatasetSpec
    out : path-like
        Dataset folder; finished shards found there are kept, half-written
        temporary files of a killed build removed.
    jobs : int, optional
        Worker processes (default: the local cores).
    progress : callable, optional
        Called with the number of samples of each finished shard (resumed ones included).
    ray : str, optional
        Build the shards on Ray (:class:`pierguard.workers.Workers`); this process writes them, so the bytes are
        those of a local build.
    """
    out = Path(out)
    _check_folder(out, spec)
    out.mkdir(parents=True, exist_ok=True)
    for stale in out.glob(".*.tmp"):
        stale.unlink()
    atomic_write_text(out / MANIFEST, json.dumps({**_spec_json(spec), "complete": False}, indent=1, sort_keys=True))
    todo = [s for s in range(spec.shards) if not (out / spec.shard_name(s)).exists()]
    for s in range(spec.shards):
        if s not in todo and progress is not None:
            progress(_shard_samples(spec, s))
    if ray is None:
        jobs = max(1, min(jobs or os.cpu_count() or 1, len(todo) or 1))
    with Workers(jobs, ray) as workers:
        for shard, arrays in zip(todo, workers.imap(_shard_arrays, [(spec, s) for s in todo])):
            write_npz(out / spec.shard_name(shard), arrays)  # written here, whichever machine built it
            if progress is not None:
                progress(len(arrays["split"]))
    return _finish(spec, out)


def _shard_samples(spec: DatasetSpec, shard: int) -> int:
    first = shard * spec.maps_per_shard * spec.problems_per_map
    return min(spec.samples, first + spec.maps_per_shard * spec.problems_per_map) - first


def _finish(spec: DatasetSpec, out: Path) -> dict:
    shards = []
    for s in range(spec.shards):
        path = out / spec.shard_name(s)
        with np.load(path, allow_pickle=False) as data:
            split = data["split"]
        shards.append({"file": path.name, "samples": int(split.size), "test": int(split.sum()), "sha256": _sha256(path)})
    test = sum(s["test"] for s in shards)
    manifest = {
        **_spec_json(spec),
        "complete": True,
        "samples": sum(s["samples"] for s in shards),
        "train": sum(s["samples"] for s in shards) - test,
        "test": test,
        "maps": spec.maps,
        "shards": shards,
    }
    atomic_write_text(out / MANIFEST, json.dumps(manifest, indent=1, sort_keys=True))
    return manifest


SHARD_KEYS = ("map_occupancy", "map_family", "map_index", "sample_map", "split", "start", "goal",
              "path_offsets", "path_voxels", "mask")


def read_manifest(folder: str | os.PathLike) -> dict:
    """The manifest of a complete dataset folder."""
    path = Path(folder) / MANIFEST
    manifest = read_document(path, "json", DatasetError, f"{folder}: no {MANIFEST}; build it with 'pierguard dataset build'",
                             f"{path}: unreadable manifest")
    if manifest.get("format") != FORMAT or manifest.get("generator_version") != GENERATOR_VERSION:
        raise DatasetError(f"{path}: not a version-{GENERATOR_VERSION} PierGuard dataset")
    if not manifest.get("complete"):
        raise DatasetError(f"{folder}: the build did not finish; run 'pierguard dataset build' again to resume")
    return manifest


def verify(folder: str | os.PathLike) -> dict:
    """Check every shard's checksum and arrays against the manifest; return the manifest.

    Raises
    ------
    DatasetError
        On the first inconsistency, naming the shard.
    """
    folder = Path(folder)
    manifest = read_manifest(folder)
    fields = dict(manifest["spec"])
    if "families" in fields:
        fields["families"] = tuple(fields["families"])
    spec = DatasetSpec(**fields)
    voxels = spec.size**3
    if len(manifest["shards"]) != spec.shards:
        raise DatasetError(f"{folder}: {len(manifest['shards'])} shards listed, the spec makes {spec.shards}")
    for entry in manifest["shards"]:
        path = folder / entry["file"]
        if not path.exists():
            raise DatasetError(f"{path}: missing")
        if _sha256(path) != entry["sha256"]:
            raise DatasetError(f"{path}: checksum mismatch (corrupt or changed)")
        data = read_shard(path)
        n = data["split"].size
        consistent = (
            n == entry["samples"] and int(data["split"].sum()) == entry["test"]
            and data["map_occupancy"].shape[1] * 8 >= voxels and data["mask"].shape == (n, data["map_occupancy"].shape[1])
            and data["start"].shape == data["goal"].shape == (n, 3) and data["path_offsets"].size == n + 1
            and int(data["path_offsets"][-1]) == len(data["path_voxels"])
            and data["sample_map"].size == n and int(data["sample_map"].max()) < len(data["map_family"])
        )
        if not consistent:
            raise DatasetError(f"{path}: arrays inconsistent with the manifest")
    return manifest


def read_shard(path: str | os.PathLike) -> dict[str, np.ndarray]:
    """All arrays of one shard, loaded without pickle."""
    try:
        with np.load(path, allow_pickle=False) as data:
            arrays = {key: data[key] for key in SHARD_KEYS}
    except (OSError, ValueError, KeyError, EOFError) as exc:
        raise DatasetError(f"{path}: unreadable shard ({exc})") from None
    return arrays


@dataclass(frozen=True)
class Sample:
    """One labelled problem at map resolution."""

    blocked: np.ndarray
    start: np.ndarray
    goal: np.ndarray
    path: np.ndarray
    mask: np.ndarray
    family: str
    map_index: int


def iter_samples(folder: str | os.PathLike, split: str | None = None, limit: int | None = None):
    """Yield :class:`Sample` objects of ``split`` ("train", "test" or all) in shard order."""
    folder = Path(folder)
    manifest = read_manifest(folder)
    size = manifest["spec"]["size"]
    families = tuple(manifest["spec"].get("families", FAMILIES))
    shape = (size, size, size)
    wanted = {"train": 0, "test": 1, None: None}[split]
    given = 0
    for entry in manifest["shards"]:
        data = read_shard(folder / entry["file"])
        maps = {}
        for i in range(data["split"].size):
            if wanted is not None and data["split"][i] != wanted:
                continue
            if limit is not None and given >= limit:
                return
            row = int(data["sample_map"][i])
            if row not in maps:
                maps[row] = np.unpackbits(data["map_occupancy"][row], count=size**3).reshape(shape).astype(bool)
            o = data["path_offsets"]
            yield Sample(
                blocked=maps[row],
                start=data["start"][i].astype(np.int64),
                goal=data["goal"][i].astype(np.int64),
                path=data["path_voxels"][o[i]:o[i + 1]].astype(np.int64),
                mask=np.unpackbits(data["mask"][i], count=size**3).reshape(shape).astype(bool),
                family=families[int(data["map_family"][row])],
                map_index=int(data["map_index"][row]),
            )
            given += 1
