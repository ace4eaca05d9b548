"""The ``export`` command: a plan becomes a mission file."""

from __future__ import annotations

import json
from enum import Enum
from pathlib import Path
from typing import Annotated, Optional

import numpy as np
import typer
from rich.console import Console

from pierguard.errors import PierGuardError
from pierguard.fileio import require_file
from pierguard.mission.formats import FORMATS, export as write_mission
from pierguard.mission.geo import GeoOrigin
from pierguard.mission.mission import DEFAULT_ACCEPTANCE, DEFAULT_SPEED, Mission
from pierguard.problems.problem import DEFAULT_CLEARANCE

out = Console(soft_wrap=True)
err = Console(stderr=True, soft_wrap=True)
Format = Enum("Format", {name.replace("-", "_"): name for name in FORMATS}, type=str)


def read_plan(path: Path) -> dict:
    """A plan JSON written by ``pierguard plan -o PLAN.json``."""
    path = require_file(path, "plan file")
    try:
        plan = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise PierGuardError(f"{path}: not a plan JSON file ({exc})") from None
    if not isinstance(plan, dict) or "path" not in plan:
        raise PierGuardError(f"{path}: not a plan JSON file (no 'path')")
    return plan


def export(
    plan_path: Annotated[Path, typer.Argument(help="Plan JSON from 'pierguard plan -o PLAN.json'.")],
    fmt: Annotated[Format, typer.Option("--format", help="csv, json, wpl (QGC WPL 110), plan (QGroundControl), ros-yaml, rosbag (ROS 2 bag folder).")],
    output: Annotated[Path, typer.Option("-o", "--output", help="File (a folder for rosbag) to write.")],
    lat: Annotated[Optional[float], typer.Option(help="Latitude of the map origin (overrides the plan's geo origin).")] = None,
    lon: Annotated[Optional[float], typer.Option(help="Longitude of the map origin.")] = None,
    surface_z: Annotated[Optional[float], typer.Option("--surface-z", help="Map z of the water surface (default: the plan's, else the map top).")] = None,
    speed: Annotated[float, typer.Option(help="Cruise speed, m/s.")] = DEFAULT_SPEED,
    acceptance: Annotated[float, typer.Option(help="Waypoint acceptance radius, metres.")] = DEFAULT_ACCEPTANCE,
) -> None:
    """Export a planned path as a mission for ArduSub, QGroundControl or ROS."""
    plan = read_plan(plan_path)
    origin = None
    if (lat is None) != (lon is None):
        raise PierGuardError("give both --lat and --lon")
    if lat is not None:
        held = plan.get("geo_origin") or {}
        surface = surface_z if surface_z is not None else held.get("surface_z", plan.get("surface_z", plan.get("map_top_z", 0.0)))
        origin = GeoOrigin(lat, lon, surface)
    elif surface_z is not None:
        raise PierGuardError("--surface-z goes with --lat and --lon (a geo origin); without them the plan's own is used")
    mission = Mission.from_plan(plan, origin, speed=speed, acceptance_radius=acceptance)
    written = write_mission(mission, fmt.value, output)
    out.print(f"wrote {written} ({fmt.value}, {len(mission.waypoints)} waypoints)")


def georef(
    map_path: Annotated[Path, typer.Argument(help="Map file (.npz or .3dmap).")],
    lat: Annotated[float, typer.Option(help="Latitude of the map origin (x = y = 0), degrees.")],
    lon: Annotated[float, typer.Option(help="Longitude of the map origin, degrees.")],
    output: Annotated[Path, typer.Option("-o", "--output", help="Geo-referenced .npz map to write.")],
    surface_z: Annotated[Optional[float], typer.Option("--surface-z", help="Map z of the water surface (default: the map's, else its top); voxels above it are blocked.")] = None,
) -> None:
    """Attach a WGS84 origin and a surface datum to a map; plans on it carry them into missions."""
    from pierguard.world.grid import OccupancyGrid
    from pierguard.world.io import load_map, save_grid

    if output.suffix.lower() != ".npz":
        raise PierGuardError(f"{output}: a geo-referenced map is written as .npz")
    grid = load_map(map_path)
    if surface_z is not None:
        grid = grid.with_surface(surface_z)
    origin = GeoOrigin(lat, lon, grid.surface_z)
    tagged = OccupancyGrid(grid.occupancy, grid.resolution, grid.origin, {**grid.metadata, "geo_origin": origin.to_dict()})
    out.print(f"wrote {save_grid(tagged, output)} (origin {origin.latitude:.8f}, {origin.longitude:.8f}, "
              f"surface z {origin.surface_z:g} m; voxels above it blocked)")


def import_source(
    source: Annotated[Path, typer.Argument(help="Mesh (.stl .obj .ply .dae), point cloud (.ply .pcd .xyz .csv), OctoMap (.bt .ot) or .3dmap.")],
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
    from pierguard.world.io import save_grid

    if output.suffix.lower() != ".npz":
        raise PierGuardError(f"{output}: imported maps are written as .npz")
    water = WaterModel(seabed, surface_z, None if bounds is None else np.reshape(bounds, (2, 3)))
    grid = import_map(source, resolution, clearance, min_points=min_points, water=water, max_memory_mb=max_memory_mb,
                      unknown=unknown, warn=lambda line: err.print(f"warning: {line}", highlight=False))
    save_grid(grid, output)
    dims = " x ".join(map(str, grid.shape))
    out.print(f"wrote {output}: {dims} voxels at {grid.resolution:g} m, {100 * grid.occupied_fraction:.1f} % blocked, "
              f"clearance {clearance:g} m recorded")
