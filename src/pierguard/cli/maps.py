"""Map commands: ``generate``, ``info``, ``import``, ``crop`` and ``georef``."""

from __future__ import annotations

import json
from enum import Enum
from pathlib import Path
from typing import Annotated, Optional

import numpy as np
import typer
from rich.table import Table

from pierguard.cli.common import JsonOpt, MapArg, clearance_of, err, out, output_file
from pierguard.errors import PierGuardError
from pierguard.mission.geo import GeoOrigin
from pierguard.problems.problem import DEFAULT_CLEARANCE
from pierguard.world import scenes
from pierguard.world.formats import described
from pierguard.world.grid import INFLATION_BYTES_PER_VOXEL, OccupancyGrid, check_grid_size
from pierguard.world.io import load_map, save_grid
from pierguard.world.movingai import write_3dmap
from pierguard.world.summary import brief, map_facts

SceneKind = Enum("SceneKind", {name: name for name in scenes.SCENES}, type=str)


MAP_OUTPUTS = (".npz", ".3dmap")
"""What ``generate`` and ``crop`` write: PierGuard's map, or Moving AI's (1 m voxels from the origin)."""


def _check_output(output: Path) -> None:
    if output.suffix.lower() not in MAP_OUTPUTS:
        raise PierGuardError(f"{output}: unknown map type {output.suffix or '(none)'}; use .npz or .3dmap")


def _write(output: Path, grid: OccupancyGrid) -> None:
    if output.suffix.lower() == ".3dmap":
        write_3dmap(grid, output)
    else:
        save_grid(grid, output)


def generate(
    kind: Annotated[SceneKind, typer.Argument(help="; ".join(f"{s.name}: {s.description}" for s in scenes.SCENES.values()) + ".")],
    output: Annotated[Path, typer.Option("-o", "--output", help="Destination .npz (or .3dmap).")],
    seed: Annotated[int, typer.Option(min=0, help="Random seed; the same seed gives the same map.")] = 0,
    shape: Annotated[Optional[tuple[int, int, int]], typer.Option(help="Voxels along x y z (map1, map2).")] = None,
    resolution: Annotated[Optional[float], typer.Option(help="Voxel edge in metres (0.5 for map1/map2, 1 for random).")] = None,
    size: Annotated[int, typer.Option(help="Cube edge in voxels (random).")] = 64,
    density: Annotated[float, typer.Option(help="Blocked fraction (random).")] = 0.1,
    hollow_base: Annotated[bool, typer.Option(help="Irregular foundation under the deck (map2).")] = True,
    seagrass: Annotated[bool, typer.Option(help="Seagrass stalks (map2).")] = True,
    length: Annotated[Optional[float], typer.Option(help="Length along the jetty, m (jetty; default 150).")] = None,
) -> None:
    """Generate a seeded scene and save it."""
    if resolution is not None and not (np.isfinite(resolution) and resolution > 0):
        raise PierGuardError(f"--resolution must be a positive number of metres, got {resolution:g}")
    if shape is not None and min(shape) < 1:
        raise PierGuardError(f"--shape must be three positive voxel counts, got {' '.join(map(str, shape))}")
    if size < 1 or not 0 <= density < 1:
        raise PierGuardError(f"--size must be positive and --density in [0, 1), got {size} and {density:g}")
    if length is not None and not (np.isfinite(length) and 20 <= length <= 500):
        raise PierGuardError(f"--length must lie in 20..500 m, got {length:g}")
    check_grid_size(scenes.scene_shape(kind.value, shape, size, length=length, resolution=resolution), "the scene",
                    INFLATION_BYTES_PER_VOXEL)
    _check_output(output)
    output_file(output)
    grid = scenes.SCENES[kind.value].make(seed, shape=shape, resolution=resolution, size=size, density=density,
                                          hollow_base=hollow_base, seagrass=seagrass, length=length)
    _write(output, grid)
    out.print(f"wrote {output}: {kind.value} {grid.shape} at {grid.resolution:g} m, {100 * grid.occupied_fraction:.1f} % blocked")


def info(
    map_path: MapArg,
    clearance: Annotated[Optional[float], typer.Option(help="Also report free space after inflating by this clearance (m).")] = None,
    as_json: JsonOpt = False,
) -> None:
    """Print a map's size, resolution, occupancy and free volume."""
    grid = load_map(map_path)
    facts = map_facts(grid, str(map_path))
    if clearance is not None:
        clearance, _ = clearance_of(grid, clearance)
        inflated = grid.inflate(clearance)
        facts["clearance_m"] = clearance
        facts["inflated_free_volume_m3"] = round(inflated.free_volume, 6)
    if as_json:
        print(json.dumps(facts))
        return
    table = Table(title=str(map_path), show_header=False)
    for key, value in facts.items():
        if key != "metadata":
            table.add_row(key, str(value))
    for key, value in facts["metadata"].items():  # whole in --json, one short line each here
        table.add_row(f"metadata.{key}", brief(value))
    out.print(table)


def import_source(
    source: Annotated[Path, typer.Argument(help=f"A scan or map: {described()}.")],
    output: Annotated[Path, typer.Option("-o", "--output", help="PierGuard .npz map to write.")],
    resolution: Annotated[float, typer.Option(help="Voxel edge in metres.")] = 0.25,
    clearance: Annotated[float, typer.Option(help="Robot radius plus margin (m), recorded in the map: planning on it uses this clearance unless told otherwise.")] = DEFAULT_CLEARANCE,
    min_points: Annotated[int, typer.Option("--min-points", help="Points a voxel needs to count as blocked (sonar noise filter).")] = 1,
    seabed: Annotated[str, typer.Option(help="'lowest': block each column at and below its deepest return (the seabed); 'none': only what the data shows.")] = "lowest",
    surface_z: Annotated[Optional[float], typer.Option("--surface-z", help="Map z of the water surface: voxels above it are blocked.")] = None,
    bounds: Annotated[Optional[tuple[float, float, float, float, float, float]], typer.Option(help="X0 Y0 Z0 X1 Y1 Z1: the water box (default: the data's box). Data outside it is dropped; beyond it is blocked.")] = None,
    max_memory_mb: Annotated[Optional[float], typer.Option("--max-memory-mb", help="Refuse imports that would need more memory (default: PIERGUARD_MAX_MEMORY_MB or 8192).")] = None,
    unknown: Annotated[str, typer.Option(help="OctoMap space no leaf covers: 'occupied' (safe) or 'free'.")] = "occupied",
) -> None:
    """Import a scan of a pier (mesh, point cloud, OctoMap or .3dmap) into a voxel map of its water."""
    from pierguard.world.importers import WaterModel, import_map

    if output.suffix.lower() != ".npz":
        raise PierGuardError(f"{output}: imported maps are written as .npz")
    if not (np.isfinite(resolution) and resolution > 0):
        raise PierGuardError(f"--resolution must be a positive number of metres, got {resolution:g}")
    if not (np.isfinite(clearance) and clearance >= 0):
        raise PierGuardError(f"--clearance must be a non-negative number of metres, got {clearance:g}")
    output_file(output, source)
    water = WaterModel(seabed, surface_z, None if bounds is None else np.reshape(bounds, (2, 3)))
    grid = import_map(source, resolution, clearance, min_points=min_points, water=water, max_memory_mb=max_memory_mb,
                      unknown=unknown, warn=lambda line: err.print(f"warning: {line}", highlight=False))
    save_grid(grid, output)
    dims = " x ".join(map(str, grid.shape))
    out.print(f"wrote {output}: {dims} voxels at {grid.resolution:g} m, {100 * grid.occupied_fraction:.1f} % blocked, "
              f"clearance {clearance:g} m recorded")


def crop(
    map_path: MapArg,
    output: Annotated[Path, typer.Option("-o", "--output", help="Destination .npz (or .3dmap, written at 1 m from the origin).")],
    lo: Annotated[tuple[int, int, int], typer.Option(help="First voxel of the box: I J K.")],
    shape: Annotated[tuple[int, int, int], typer.Option(help="Voxels of the box along x y z.")],
    clearance: Annotated[Optional[float], typer.Option(help="The largest clearance (m) the crop will be planned with: voxels within it of an obstacle beyond the box are blocked (default: the map's, else 0.5; 0 for a point robot).")] = None,
) -> None:
    """Cut a box of voxels out of a map (a region of a survey, a crop of a Moving AI map) and save it."""
    _check_output(output)
    output_file(output, map_path)
    grid = load_map(map_path)
    box = grid.crop(lo, shape, clearance=clearance_of(grid, clearance)[0])
    _write(output, box)
    dims = " x ".join(map(str, box.shape))
    out.print(f"wrote {output}: {dims} voxels from voxel {' '.join(map(str, lo))} of {map_path}, "
              f"{100 * box.occupied_fraction:.1f} % blocked, safe to plan with a clearance up to {box.metadata['crop']['clearance']:g} m")


def georef(
    map_path: Annotated[Path, typer.Argument(help="Map file (.npz or .3dmap).")],
    lat: Annotated[float, typer.Option(help="Latitude of the map origin (x = y = 0), degrees.")],
    lon: Annotated[float, typer.Option(help="Longitude of the map origin, degrees.")],
    output: Annotated[Path, typer.Option("-o", "--output", help="Geo-referenced .npz map to write.")],
    surface_z: Annotated[Optional[float], typer.Option("--surface-z", help="Map z of the water surface (default: the map's, else its top); voxels above it are blocked.")] = None,
) -> None:
    """Attach a WGS84 origin and a surface datum to a map; plans on it carry them into missions."""
    if output.suffix.lower() != ".npz":
        raise PierGuardError(f"{output}: a geo-referenced map is written as .npz")
    output_file(output, map_path)
    grid = load_map(map_path)
    if surface_z is not None:
        grid = grid.with_surface(surface_z)
    origin = GeoOrigin(lat, lon, grid.surface_z)
    tagged = OccupancyGrid(grid.occupancy, grid.resolution, grid.origin, {**grid.metadata, "geo_origin": origin.to_dict()})
    out.print(f"wrote {save_grid(tagged, output)} (origin {origin.latitude:.8f}, {origin.longitude:.8f}, "
              f"surface z {origin.surface_z:g} m; voxels above it blocked)")


COMMANDS = {"generate": generate, "info": info, "import": import_source, "crop": crop, "georef": georef}
