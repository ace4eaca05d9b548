"""The ``export`` command: a plan becomes a mission file."""

from __future__ import annotations

from enum import Enum
from pathlib import Path
from typing import Annotated, Optional

import typer

from pierguard.cli.common import out, output_file
from pierguard.collision.safemap import SafeMap
from pierguard.errors import PierGuardError
from pierguard.mission.ardusub import MAX_ITEMS
from pierguard.mission.formats import EXPORTERS, FORMATS, written_files
from pierguard.mission.formats import export as write_mission
from pierguard.mission.geo import GeoOrigin
from pierguard.mission.mission import DEFAULT_ACCEPTANCE, DEFAULT_SPEED, MAX_SPEED, MIN_LEG, Mission
from pierguard.mission.plan_io import check_plan_fits, read_plan, recorded_clearance
from pierguard.problems.problem import DEFAULT_CLEARANCE
from pierguard.world.io import load_map

Format = Enum("Format", {name.replace("-", "_"): name for name in FORMATS}, type=str)


def export(
    plan_path: Annotated[Path, typer.Argument(help="Plan JSON from 'pierguard plan -o PLAN.json' or mission JSON from 'pierguard inspect'.")],
    fmt: Annotated[Format, typer.Option("--format", help="; ".join(f"{e.name}: {e.description}" for e in EXPORTERS.values()) + ".")],
    output: Annotated[Path, typer.Option("-o", "--output", help="File (a folder for rosbag) to write.")],
    map_path: Annotated[Optional[Path], typer.Option("--map", help="The map the plan was made on (default: the one it records); the route is re-checked on it.")] = None,
    lat: Annotated[Optional[float], typer.Option(help="Latitude of the map origin (overrides the plan's geo origin).")] = None,
    lon: Annotated[Optional[float], typer.Option(help="Longitude of the map origin.")] = None,
    surface_z: Annotated[Optional[float], typer.Option("--surface-z", help="Map z of the water surface (default: the plan's, else the map top).")] = None,
    speed: Annotated[Optional[float], typer.Option(help=f"Cruise speed, m/s, at most {MAX_SPEED:g} (default: the mission's, else {DEFAULT_SPEED:g}).")] = None,
    acceptance: Annotated[float, typer.Option(help="Waypoint acceptance radius, metres (CSV, JSON and ROS formats).")] = DEFAULT_ACCEPTANCE,
) -> None:
    """Export a planned path or inspection as a mission for ArduSub, QGroundControl or ROS, re-checked on its map."""
    plan = read_plan(plan_path)
    grid = load_map(_map_of(plan, map_path))
    if "start" in plan:
        check_plan_fits(grid, plan, str(plan_path))
    origin = None
    if (lat is None) != (lon is None):
        raise PierGuardError("give both --lat and --lon")
    if lat is not None:
        held = plan.get("geo_origin") or {}
        surface = surface_z if surface_z is not None else held.get("surface_z", plan.get("surface_z", grid.surface_z))
        lo, hi = grid.bounds
        if not lo[2] < float(surface) <= hi[2]:
            raise PierGuardError(f"--surface-z {surface:g} m lies outside the map's height range {lo[2]:g} .. {hi[2]:g} m")
        origin = GeoOrigin(lat, lon, surface)
    elif surface_z is not None:
        raise PierGuardError("--surface-z goes with --lat and --lon (a geo origin); without them the plan's own is used")
    options = {"acceptance_radius": acceptance} | ({"speed": speed} if speed is not None else {})
    mission = Mission.from_plan(plan, origin, **options)
    safe = SafeMap(grid, recorded_clearance(plan, str(plan_path), DEFAULT_CLEARANCE))
    checked = mission.checked(safe)
    files = written_files(checked, fmt.value, output)
    if fmt.value != "rosbag":  # a bag is a new folder, made by its writer
        for file in files:
            output_file(file, plan_path, _map_of(plan, map_path))
    write_mission(checked, fmt.value, output)
    merged = len(mission.waypoints) - len(checked.waypoints)
    detail = (f"{fmt.value}, {len(checked.waypoints)} waypoints"
              + (f", {merged} within {MIN_LEG:g} m of the one before merged" if merged else ""))
    if len(files) > 2:  # parts and the .param file
        out.print(f"wrote {files[0]} .. {files[-2].name} ({len(files) - 1} parts of at most {MAX_ITEMS} items, each "
                  f"starting where the last ended; {detail}) and {files[-1].name}: load the .param file first")
    else:
        out.print(f"wrote {' and '.join(str(f) for f in files)} ({detail})")


def _map_of(plan: dict, given: Path | None) -> Path:
    """The map to re-check on: ``--map``, else the one the plan records where it still exists."""
    if given is not None:
        return given
    recorded = plan.get("map")
    if recorded and Path(recorded).is_file():
        return Path(recorded)
    raise PierGuardError("give --map MAP, the map the plan was made on: export re-checks the route on it"
                         + (f" (the plan's {recorded} is not there)" if recorded else ""))


COMMANDS = {"export": export}
