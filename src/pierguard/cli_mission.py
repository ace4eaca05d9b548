"""The ``export`` command: a plan becomes a mission file."""

from __future__ import annotations

import json
from enum import Enum
from pathlib import Path
from typing import Annotated, Optional

import typer
from rich.console import Console

from pierguard.errors import PierGuardError
from pierguard.mission.formats import FORMATS, export as write_mission
from pierguard.mission.geo import GeoOrigin
from pierguard.mission.mission import DEFAULT_ACCEPTANCE, DEFAULT_SPEED, Mission

out = Console(soft_wrap=True)
Format = Enum("Format", {name.replace("-", "_"): name for name in FORMATS}, type=str)


def read_plan(path: Path) -> dict:
    """A plan JSON written by ``pierguard plan -o PLAN.json``."""
    try:
        plan = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise PierGuardError(f"plan file not found: {path}") from None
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
        surface = surface_z if surface_z is not None else held.get("surface_z", plan.get("map_top_z", 0.0))
        origin = GeoOrigin(lat, lon, surface)
    mission = Mission.from_plan(plan, origin, speed=speed, acceptance_radius=acceptance)
    written = write_mission(mission, fmt.value, output)
    out.print(f"wrote {written} ({fmt.value}, {len(mission.waypoints)} waypoints)")


def georef(
    map_path: Annotated[Path, typer.Argument(help="Map file (.npz or .3dmap).")],
    lat: Annotated[float, typer.Option(help="Latitude of the map origin (x = y = 0), degrees.")],
    lon: Annotated[float, typer.Option(help="Longitude of the map origin, degrees.")],
    output: Annotated[Path, typer.Option("-o", "--output", help="Geo-referenced .npz map to write.")],
    surface_z: Annotated[Optional[float], typer.Option("--surface-z", help="Map z of the water surface (default: the map top).")] = None,
) -> None:
    """Attach a WGS84 origin and a surface datum to a map; plans on it carry them into missions."""
    from pierguard.world.grid import OccupancyGrid
    from pierguard.world.io import load_map, save_grid

    grid = load_map(map_path)
    origin = GeoOrigin(lat, lon, float(grid.bounds[1][2]) if surface_z is None else surface_z)
    tagged = OccupancyGrid(grid.occupancy, grid.resolution, grid.origin, {**grid.metadata, "geo_origin": origin.to_dict()})
    out.print(f"wrote {save_grid(tagged, output)} (origin {origin.latitude:.8f}, {origin.longitude:.8f}, surface z {origin.surface_z} m)")


def import_source(
    source: Annotated[Path, typer.Argument(help="Mesh (.stl .obj .ply .dae), point cloud (.ply .pcd .xyz .csv), OctoMap (.bt .ot) or .3dmap.")],
    output: Annotated[Path, typer.Option("-o", "--output", help="PierGuard .npz map to write.")],
    resolution: Annotated[float, typer.Option(help="Voxel edge in metres.")] = 0.25,
    clearance: Annotated[float, typer.Option(help="Robot radius plus margin (m): pads the map and is recorded in it.")] = 0.5,
    min_points: Annotated[int, typer.Option("--min-points", help="Points a voxel needs to count as blocked (sonar noise filter).")] = 1,
    max_memory_mb: Annotated[float, typer.Option("--max-memory-mb", help="Refuse grids that would need more memory.")] = 4096,
    unknown: Annotated[str, typer.Option(help="OctoMap space no leaf covers: 'occupied' (safe) or 'free'.")] = "occupied",
) -> None:
    """Import a scan of a pier (mesh, point cloud, OctoMap or .3dmap) into a voxel map."""
    from pierguard.world.importers import import_map
    from pierguard.world.io import save_grid

    if output.suffix.lower() != ".npz":
        raise PierGuardError(f"{output}: imported maps are written as .npz")
    grid = import_map(source, resolution, clearance, min_points=min_points, max_memory_mb=max_memory_mb, unknown=unknown)
    save_grid(grid, output)
    out.print(f"wrote {output}: {grid.shape} voxels at {grid.resolution} m, {100 * grid.occupied_fraction:.1f} % blocked")
