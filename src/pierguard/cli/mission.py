"""The ``export`` command: a plan becomes a mission file."""

from __future__ import annotations

from enum import Enum
from pathlib import Path
from typing import Annotated, Optional

import typer

from pierguard.cli.common import out
from pierguard.errors import PierGuardError
from pierguard.mission.formats import EXPORTERS, FORMATS
from pierguard.mission.formats import export as write_mission
from pierguard.mission.geo import GeoOrigin
from pierguard.mission.mission import DEFAULT_ACCEPTANCE, DEFAULT_SPEED, Mission
from pierguard.mission.plan_io import read_plan

Format = Enum("Format", {name.replace("-", "_"): name for name in FORMATS}, type=str)


def export(
    plan_path: Annotated[Path, typer.Argument(help="Plan JSON from 'pierguard plan -o PLAN.json'.")],
    fmt: Annotated[Format, typer.Option("--format", help="; ".join(f"{e.name}: {e.description}" for e in EXPORTERS.values()) + ".")],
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


COMMANDS = {"export": export}
