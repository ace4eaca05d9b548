"""A mission: the waypoints of a planned path with what a vehicle needs to fly them."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pierguard.collision.safemap import SafeMap
from pierguard.errors import PierGuardError
from pierguard.mission.geo import GeoError, GeoOrigin, to_geodetic
from pierguard.planners.result import PlanResult
from pierguard.world.grid import OccupancyGrid

DEFAULT_SPEED = 0.5
"""Cruise speed in m/s: a cautious BlueROV2 speed among piles."""
DEFAULT_ACCEPTANCE = 0.5
"""Waypoint acceptance radius in metres (the default clearance)."""
MIN_LEG = 0.5
"""m: the shortest leg :meth:`Mission.checked` keeps where it may merge (the acceptance radius ArduSub is given)."""
MAX_SPEED = 1.0
"""m/s: the fastest cruise speed a mission is written for (a BlueROV2 Heavy tops out near 1.5 m/s in still water;
this leaves thrust for a current and for holding the heading)."""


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
        Where to take a picture (held there).
    video : ndarray of bool, shape (k - 1,), optional
        Legs flown recording video: leg ``i`` runs from waypoint ``i`` to ``i + 1``.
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
    video: np.ndarray | None = None

    def __post_init__(self) -> None:
        points = np.array(self.waypoints, dtype=np.float64)
        if points.ndim != 2 or points.shape[1] != 3 or len(points) < 2:
            raise MissionError(f"a mission needs at least two 3D waypoints, got shape {points.shape}")
        if not np.all(np.isfinite(points)):
            raise MissionError("mission waypoints must be finite")
        if not (np.isfinite(self.speed) and 0 < self.speed <= MAX_SPEED):
            raise MissionError(f"speed must lie in (0, {MAX_SPEED:g}] m/s (what a BlueROV2 flies with thrust to spare), "
                               f"got {self.speed:g}")
        if not self.acceptance_radius > 0:
            raise MissionError("the acceptance radius must be positive")
        points.flags.writeable = False
        object.__setattr__(self, "waypoints", points)
        for name, dtype, size, what in (("yaw", np.float64, len(points), "waypoint"),
                                        ("tilt", np.float64, len(points), "waypoint"),
                                        ("capture", np.bool_, len(points), "waypoint"),
                                        ("video", np.bool_, len(points) - 1, "leg")):
            value = getattr(self, name)
            if value is None:
                continue
            try:
                array = np.array(value, dtype=dtype).reshape(-1)
            except (TypeError, ValueError):
                raise MissionError(f"the mission's {name} is not a list of numbers") from None
            if array.shape != (size,) or (dtype is np.float64 and not np.all(np.isfinite(array))):
                raise MissionError(f"the mission needs one finite {name} value per {what} ({size}), got {array.size}")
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
        extras = {k: plan.get(k) for k in ("yaw", "tilt", "capture", "video")} if inspection else {}
        if inspection and "speed" in plan and "speed" not in options:
            options = {**options, "speed": float(plan["speed"])}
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

    def checked(self, safe: SafeMap) -> Mission:
        """This mission re-checked on the map it was planned on, legs shorter than the acceptance radius merged.

        A waypoint that is neither a still, nor the end of a video leg, is dropped when it lies within
        :data:`~pierguard.mission.ardusub.MIN_LEG` of the waypoint kept before it and the straight segment past it
        keeps the clearance.

        With a geo origin the waypoints are re-checked where ArduPilot will hold them too
        (:func:`~pierguard.mission.ardusub.stored_waypoints`).

        Raises
        ------
        MissionError
            When the mission leaves the map, rises above its surface or fails the exact re-check at ``safe``'s clearance.
        """
        grid = safe.grid
        check_waypoints(self.waypoints, np.array(grid.bounds), grid.surface_z)
        if not safe.path_free(self.waypoints):
            bad = int(np.flatnonzero(~safe.segments_free(self.waypoints[:-1], self.waypoints[1:]))[0])
            raise MissionError(f"leg {bad} of the mission fails the exact collision re-check at {safe.clearance:g} m on "
                               "this map; it is not exported")
        n = len(self.waypoints)
        video = np.zeros(n - 1, dtype=bool) if self.video is None else self.video
        fixed = np.zeros(n, dtype=bool)
        fixed[[0, -1]] = True
        if self.capture is not None:
            fixed |= self.capture
        fixed[:-1] |= video
        fixed[1:] |= video
        keep = [0]
        for j in range(1, n - 1):
            short = np.linalg.norm(self.waypoints[j] - self.waypoints[keep[-1]]) < MIN_LEG
            if fixed[j] or not short or not safe.segment_free(self.waypoints[keep[-1]], self.waypoints[j + 1]):
                keep.append(j)
        keep.append(n - 1)
        keep = np.array(keep)
        mission = self
        if len(keep) < n:
            pick = (lambda a: None if a is None else np.asarray(a)[keep])
            legs = None if self.video is None else np.array([video[a:b].all() for a, b in zip(keep[:-1], keep[1:])])
            mission = Mission(self.waypoints[keep], self.origin, self.speed, self.acceptance_radius, self.frame_id,
                              self.name, pick(self.yaw), pick(self.tilt), pick(self.capture), legs)
        if mission.origin is not None:
            mission = mission._held(safe)
        return mission

    def _held(self, safe: SafeMap) -> Mission:
        """This mission with each waypoint where ArduPilot will hold it (1e-7 degrees, 1 cm), rounded up or down per
        coordinate where the nearest rounding would break the clearance of a leg.

        Raises
        ------
        MissionError
            When no rounding of a leg's ends keeps it free.
        """
        from pierguard.mission.ardusub import stored
        from pierguard.mission.geo import from_geodetic

        geo = self.geodetic()
        held = from_geodetic(stored(geo), self.origin)
        step = np.array([1e-7, 1e-7, 0.01])
        floor = np.floor(geo / step) * step
        options = [floor + step * np.array(c) for c in np.indices((2, 2, 2)).reshape(3, -1).T]
        for leg in range(len(held) - 1):
            if safe.segment_free(held[leg], held[leg + 1]):
                continue
            for end in (leg + 1, leg):
                tries = [from_geodetic(np.round(o[end:end + 1], 7), self.origin)[0] for o in options]
                fine = [t for t in tries if safe.segment_free(held[max(end - 1, 0)], t) and
                        safe.segment_free(t, held[min(end + 1, len(held) - 1)]) and safe.point_free(t)]
                if fine:
                    held[end] = fine[0]
                    break
            else:
                raise MissionError(f"leg {leg} fails the exact collision re-check at {safe.clearance:g} m however its ends "
                                   "are rounded as ArduPilot stores them (1e-7 degrees, 1 cm); it is not exported")
        return Mission(held, self.origin, self.speed, self.acceptance_radius, self.frame_id, self.name, self.yaw,
                       self.tilt, self.capture, self.video)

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
