"""What the simulator flies: a plan, an inspection mission or an exported mission file, read the way the vehicle
will run it, and the coverage its flown camera poses achieve.

- A plan JSON (``pierguard plan``) is flown through as a path-following guidance would.
- An inspection mission JSON and an exported mission (QGC WPL 110 or ``.plan``, with
  its ``.param`` file) become ArduSub's items (:func:`pierguard.mission.ardusub.mission_items`)
  and are flown as :func:`pierguard.mission.ardusub.interpret` reads them: the JSON
  through the same items its export would carry, so both fly alike.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from pierguard.collision.safemap import SafeMap
from pierguard.errors import PierGuardError
from pierguard.inspection.camera import Camera
from pierguard.inspection.report import coverage_report
from pierguard.inspection.structure import find_structure
from pierguard.inspection.survey import seen_from_poses
from pierguard.inspection.targets import default_targets
from pierguard.mission.ardusub import FlightPlan, acceptance_radius, interpret, mission_items, vehicle_parameters
from pierguard.mission.formats import MISSION_SUFFIXES, read_mission_file
from pierguard.mission.geo import GeoOrigin
from pierguard.mission.mission import DEFAULT_SPEED, Mission
from pierguard.mission.plan_io import check_plan_fits, read_plan, recorded_clearance
from pierguard.problems.problem import DEFAULT_CLEARANCE
from pierguard.sim.navigation import Navigation
from pierguard.sim.run import Route, simulate
from pierguard.world.grid import OccupancyGrid


@dataclass(frozen=True)
class Flight:
    """A route to check and fly, with the flight plan the runner follows (None: fly the route through)."""

    route: Route
    plan: FlightPlan | None
    radius: float
    camera: Camera
    parameters: dict = field(default_factory=dict)


def origin_of(grid: OccupancyGrid, lat: float | None, lon: float | None, surface_z: float | None) -> GeoOrigin:
    """The geo origin an exported mission's latitudes and longitudes were written with: the options, else the
    map's; a made-up one (0, 0) for missions with none (a JSON mission's items only need to come back)."""
    if (lat is None) != (lon is None):
        raise PierGuardError("give both --lat and --lon")
    surface = grid.surface_z if surface_z is None else float(surface_z)
    lo, hi = grid.bounds
    if not lo[2] < surface <= hi[2]:
        raise PierGuardError(f"--surface-z {surface:g} m lies outside the map's height range {lo[2]:g} .. {hi[2]:g} m")
    if lat is not None:
        return GeoOrigin(lat, lon, surface)
    if "geo_origin" in grid.metadata:
        return GeoOrigin.from_dict({**grid.metadata["geo_origin"], "surface_z": surface})
    return GeoOrigin(0.0, 0.0, surface)


def load_flight(path: Path, grid: OccupancyGrid, origin: GeoOrigin, speed: float | None, clearance: float) -> Flight:
    """The flight in ``path`` (see the module notes), checked against ``grid``.

    Raises
    ------
    PierGuardError
        For a file of another kind, a mission made on another map, or one that fails the exact re-check.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".json":
        document = read_plan(path)
        if "start" in document:
            check_plan_fits(grid, document, str(path))
        return flight_of(document, grid, origin, speed, clearance, path.stem)
    if suffix in MISSION_SUFFIXES:
        _, items, parameters = read_mission_file(path)
        radius = parameters.get("WPNAV_RADIUS", 200.0) / 100.0
        speed_ms = speed if speed is not None else parameters.get("WPNAV_SPEED", 100.0 * DEFAULT_SPEED) / 100.0
        return _items_flight(items, origin, radius, speed_ms, clearance, path.stem, Camera(), parameters)
    raise PierGuardError(f"{path}: fly a plan or mission .json, or an exported mission ({', '.join(MISSION_SUFFIXES)})")


def flight_of(document: dict, grid: OccupancyGrid, origin: GeoOrigin, speed: float | None, clearance: float,
              name: str = "mission") -> Flight:
    """The flight of a plan or inspection mission document (the JSON ``plan`` and ``inspect`` write), checked against
    ``grid``: an inspection through the ArduSub items its export would carry."""
    if document.get("kind") != "inspection":
        route = Route.from_document(document, speed if speed is not None else DEFAULT_SPEED)
        return Flight(route, None, 0.2, Camera())
    mission = Mission.from_plan(document, origin, **({"speed": speed} if speed is not None else {}))
    mission = mission.checked(SafeMap(grid, recorded_clearance(document, "the mission", clearance)))
    camera = Camera(**document["camera"]) if isinstance(document.get("camera"), dict) else Camera()
    radius = acceptance_radius(mission)
    return _items_flight(mission_items(mission), origin, radius, mission.speed,
                         recorded_clearance(document, "the mission", clearance), name, camera, vehicle_parameters(mission, radius))


def _items_flight(items, origin: GeoOrigin, radius: float, speed: float, clearance: float, name: str,
                  camera: Camera, parameters: dict) -> Flight:
    plan = interpret(items, origin)
    first = plan.targets[0]
    route = Route(np.vstack([first, plan.targets]) if len(plan.targets) == 1 else plan.targets, None, speed,
                  clearance, name, origin)
    return Flight(route, plan, radius, camera, dict(parameters))


def fly_mission(grid: OccupancyGrid, document: dict, progress=None) -> dict:
    """An inspection mission document flown once in still water as ArduSub runs its items (seed 0), navigating on
    its own estimate (IMU, Bar30, compass and a DVL): the figures a mission reports of its flight (JSON-ready)."""
    flight = flight_of(document, grid, origin_of(grid, None, None, None), None,
                       recorded_clearance(document, "the mission", DEFAULT_CLEARANCE))
    run = simulate(grid, flight.route, plan=flight.plan, radius=flight.radius, rng=0, progress=progress,
                   navigation=Navigation.of(), response="ardusub", parameters=flight.parameters)
    summary = run.summary()
    flown = flown_coverage(grid, run, flight.camera, flight.route.clearance)
    keep = ("outcome", "duration_s", "position_error_max_m", "min_hull_clearance_m", "energy_wh", "hotel_energy_wh", "battery_energy_wh", "battery_charge_end",
            "battery_exceeded", "hull_contact", "stills", "video_s")
    return {**{k: summary[k] for k in keep}, "flight_min": round(run.duration / 60.0, 2),
            "flown_seen": {k: round(float(flown[k]["seen"]), 5) for k in ("all", "pile_surface", "deck_underside")}}


def flown_coverage(grid: OccupancyGrid, run, camera: Camera, clearance: float) -> dict:
    """Coverage (:func:`~pierguard.inspection.report.coverage_report`) of the map's structure from the camera poses a
    run recorded (its stills and video)."""
    structure = find_structure(grid)
    surface = default_targets(grid, structure)
    poses = run.camera
    seen = seen_from_poses(SafeMap(grid, 0.0), surface, camera, poses.get("position", np.empty((0, 3))),
                           poses.get("yaw", []), poses.get("tilt", []))
    return coverage_report(surface, structure, seen, seen)
