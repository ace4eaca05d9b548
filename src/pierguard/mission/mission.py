"""A mission: the waypoints of a planned path with what a vehicle needs to fly them."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pierguard.errors import PierGuardError
from pierguard.mission.geo import GeoError, GeoOrigin, to_geodetic
from pierguard.planners.result import PlanResult
from pierguard.world.grid import OccupancyGrid

DEFAULT_SPEED = 0.5
"""Cruise speed in m/s: a cautious BlueROV2 speed among piles."""
DEFAULT_ACCEPTANCE = 0.5
"""Waypoint acceptance radius in metres (the default clearance)."""


class MissionError(PierGuardError):
    """A plan cannot become a mission."""


def check_waypoints(waypoints: np.ndarray, bounds=None, surface_z: float | None = None) -> None:
    """Refuse waypoints (k, 3) that are not finite, lie outside the map's ``bounds`` (2, 3) or above the surface.

    Raises
    ------
    MissionError
    """
    bad = np.flatnonzero(~np.isfinite(waypoints).all(axis=1))
    if len(bad):
        raise MissionError(f"waypoint {bad[0]} is not finite")
    if bounds is not None:
        lo, hi = np.asarray(bounds, dtype=np.float64).reshape(2, 3)
        out = np.flatnonzero(~np.all((waypoints >= lo) & (waypoints <= hi), axis=1))
        if len(out):
            point = ", ".join(f"{c:.3f}" for c in waypoints[out[0]])
            raise MissionError(f"waypoint {out[0]} ({point}) m lies outside the map it was planned on")
    if surface_z is not None:
        above = np.flatnonzero(waypoints[:, 2] > float(surface_z))
        if len(above):
            raise MissionError(f"waypoint {above[0]} lies {waypoints[above[0], 2] - float(surface_z):.3f} m above the "
                               f"water surface (z = {float(surface_z):g} m)")


@dataclass(frozen=True)
class Mission:
    """Waypoints in map metres, optionally geo-referenced.

    Parameters
    ----------
    waypoints : ndarray, shape (k, 3)
        Map frame (x east, y north, z up), metres; ``k >= 2``.
    origin : GeoOrigin, optional
        Needed by the formats that carry latitude and longitude.
    speed : float
        Cruise speed, m/s.
    acceptance_radius : float
        Metres within which a waypoint counts as reached.
    frame_id : str
        ROS frame of the waypoints.
    name : str
    yaw : ndarray, shape (k,), optional
        Heading to hold at each waypoint, map yaw in radians (from +x east, anticlockwise);
        by default towards the next waypoint.
    tilt : ndarray, shape (k,), optional
        Camera tilt at each waypoint, radians, up positive.
    capture : ndarray of bool, shape (k,), optional
        Where to take a picture.
    """

    waypoints: np.ndarray
    origin: GeoOrigin | None = None
    speed: float = DEFAULT_SPEED
    acceptance_radius: float = DEFAULT_ACCEPTANCE
    frame_id: str = "map"
    name: str = "pierguard"
    yaw: np.ndarray | None = None
    tilt: np.ndarray | None = None
    capture: np.ndarray | None = None

    def __post_init__(self) -> None:
        points = np.array(self.waypoints, dtype=np.float64)
        if points.ndim != 2 or points.shape[1] != 3 or len(points) < 2:
            raise MissionError(f"a mission needs at least two 3D waypoints, got shape {points.shape}")
        if not np.all(np.isfinite(points)):
            raise MissionError("mission waypoints must be finite")
        if not self.speed > 0 or not self.acceptance_radius > 0:
            raise MissionError("speed and acceptance radius must be positive")
        points.flags.writeable = False
        object.__setattr__(self, "waypoints", points)
        for name, dtype in (("yaw", np.float64), ("tilt", np.float64), ("capture", np.bool_)):
            value = getattr(self, name)
            if value is None:
                continue
            array = np.array(value, dtype=dtype).reshape(-1)
            if array.shape != (len(points),) or (dtype is np.float64 and not np.all(np.isfinite(array))):
                raise MissionError(f"the mission needs one finite {name} value per waypoint ({len(points)}), got {array.size}")
            array.flags.writeable = False
            object.__setattr__(self, name, array)

    @classmethod
    def from_plan(cls, plan: dict, origin: GeoOrigin | None = None, **options) -> Mission:
        """The mission of a plan written by ``pierguard plan -o PLAN.json``, or of an inspection mission written by
        ``pierguard inspect -o MISSION.json`` (waypoints with yaw, camera tilt and captures).

        ``origin`` overrides the plan's own ``geo_origin``.
        """
        inspection = plan.get("kind") == "inspection"
        if not inspection and (plan.get("status") != "solved" or not plan.get("path")):
            raise MissionError(f"the plan holds no solved path (status {plan.get('status')!r})")
        if origin is None and plan.get("geo_origin") is not None:
            origin = GeoOrigin.from_dict(plan["geo_origin"])
        try:
            waypoints = np.array(plan["waypoints" if inspection else "path"], dtype=np.float64).reshape(-1, 3)
        except (KeyError, TypeError, ValueError):
            raise MissionError("the plan's path is not a list of [x, y, z] points") from None
        surface = origin.surface_z if origin is not None else plan.get("surface_z")
        check_waypoints(waypoints, plan.get("map_bounds"), surface)
        extras = {k: plan.get(k) for k in ("yaw", "tilt", "capture")} if inspection else {}
        return cls(waypoints, origin, name=plan.get("planner", "inspection" if inspection else "pierguard"),
                   **extras, **options)

    @classmethod
    def from_result(cls, result: PlanResult, grid: OccupancyGrid | None = None, origin: GeoOrigin | None = None,
                    **options) -> Mission:
        """The mission of a solved :class:`~pierguard.planners.result.PlanResult`.

        With ``grid`` (the map it was planned on) the waypoints are checked to lie inside
        it and below its water surface, and ``origin`` defaults to the map's geo origin.
        """
        if not result.solved:
            raise MissionError(f"the plan holds no solved path (status {result.status.value!r})")
        if grid is not None:
            check_waypoints(result.path, grid.bounds, grid.surface_z)
            if origin is None and "geo_origin" in grid.metadata:
                origin = GeoOrigin.from_dict(grid.metadata["geo_origin"])
        return cls(result.path, origin, name=result.planner, **options)

    def geodetic(self) -> np.ndarray:
        """(k, 3) latitude, longitude (degrees) and altitude relative to the surface (metres)."""
        if self.origin is None:
            raise GeoError("this format needs a geo origin: pass --lat and --lon (and --surface-z), "
                           "or plan on a geo-referenced map")
        geodetic = to_geodetic(self.waypoints, self.origin)
        if not np.all(np.isfinite(geodetic)):
            raise MissionError("the waypoints lie too far from the geo origin to convert to latitude and longitude")
        return geodetic

    def headings(self) -> np.ndarray:
        """Yaw (k,) in radians from +x (east), anticlockwise: :attr:`yaw` where given, else towards the next waypoint
        (the last keeps the previous)."""
        if self.yaw is not None:
            return np.array(self.yaw)
        step = np.diff(self.waypoints, axis=0)
        yaw = np.arctan2(step[:, 1], step[:, 0])
        return np.append(yaw, yaw[-1])

    def times(self) -> np.ndarray:
        """Seconds (k,) at which each waypoint is reached at :attr:`speed`."""
        legs = np.linalg.norm(np.diff(self.waypoints, axis=0), axis=1)
        return np.concatenate([[0.0], np.cumsum(legs) / self.speed])
