"""What the vehicle is to fly: a route of waypoints, its speed and clearance, checked against the map."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pierguard.collision.safemap import SafeMap
from pierguard.errors import PierGuardError
from pierguard.mission.geo import GeoOrigin
from pierguard.mission.mission import DEFAULT_SPEED
from pierguard.mission.plan_io import recorded_clearance
from pierguard.problems.problem import DEFAULT_CLEARANCE
from pierguard.sim.guidance import MAX_SPEED
from pierguard.world.grid import OccupancyGrid


class SimError(PierGuardError):
    """A route that cannot be flown as given."""


@dataclass(frozen=True)
class Route:
    """What the vehicle is to fly: waypoints (k, 3) in map metres, optional map yaw (k,), speed and clearance."""

    waypoints: np.ndarray
    yaw: np.ndarray | None = None
    speed: float = DEFAULT_SPEED
    clearance: float = DEFAULT_CLEARANCE
    name: str = "route"
    origin: GeoOrigin | None = None

    def __post_init__(self) -> None:
        points = np.array(self.waypoints, dtype=np.float64)
        if points.ndim != 2 or points.shape[1] != 3 or len(points) < 2:
            raise SimError(f"a route needs at least two 3D waypoints, got shape {points.shape}")
        if not np.all(np.isfinite(points)):
            raise SimError("the route's waypoints must be finite")
        if np.sum(np.linalg.norm(np.diff(points, axis=0), axis=1)) <= 1e-9:
            raise SimError("the route has zero length")
        if not (np.isfinite(self.speed) and 0 < self.speed <= MAX_SPEED):
            raise SimError(f"speed must lie in (0, {MAX_SPEED:g}] m/s, got {self.speed:g}")
        if self.yaw is not None:
            yaw = np.asarray(self.yaw, dtype=np.float64).reshape(-1)
            if yaw.shape != (len(points),) or not np.all(np.isfinite(yaw)):
                raise SimError(f"the route needs one finite yaw per waypoint ({len(points)}), got {yaw.size}")
            object.__setattr__(self, "yaw", yaw)
        object.__setattr__(self, "waypoints", points)

    @classmethod
    def from_document(cls, document: dict, speed: float = DEFAULT_SPEED) -> Route:
        """A route from a plan JSON (``path``) or a mission JSON (``waypoints`` and optional ``yaw``, radians).

        The clearance and geo origin come from the document where it records them.
        """
        if "waypoints" in document:
            points, yaw = document["waypoints"], document.get("yaw")
        elif document.get("status", "solved") == "solved" and document.get("path"):
            points, yaw = document["path"], None
        else:
            raise SimError(f"the plan holds no solved path (status {document.get('status')!r})")
        try:
            points = np.array(points, dtype=np.float64).reshape(-1, 3)
        except (TypeError, ValueError):
            raise SimError("the route's waypoints are not a list of [x, y, z] points") from None
        origin = GeoOrigin.from_dict(document["geo_origin"]) if document.get("geo_origin") else None
        clearance = recorded_clearance(document, "the plan", DEFAULT_CLEARANCE)
        return cls(points, yaw, speed, clearance, str(document.get("planner", document.get("name", "route"))), origin)

    def check(self, grid: OccupancyGrid) -> None:
        """Refuse a route outside the map, above its surface, or failing the exact re-check at its clearance."""
        if not grid.contains(self.waypoints).all():
            raise SimError("the route reaches outside the map: it was made on another one")
        if np.any(self.waypoints[:, 2] > grid.surface_z):
            raise SimError(f"the route rises above the water surface (z = {grid.surface_z:g} m)")
        if not SafeMap(grid, self.clearance).path_free(self.waypoints):
            raise SimError(f"the route fails the exact collision re-check at its {self.clearance:g} m clearance; "
                           "it will not be flown")
