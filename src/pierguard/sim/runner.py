"""ArduSub's AUTO mode flying a mission's items: one NAV item after another, stopping at each, holding, aiming.

The runner flies a :class:`~pierguard.mission.ardusub.FlightPlan` (what ArduSub makes of
the items, :func:`~pierguard.mission.ardusub.interpret`) the way ArduSub's AUTO mode
does: to each target in turn along its own leg (the line-of-sight law of
:mod:`~pierguard.sim.guidance`, slowing to a stop), counted reached once the vehicle
has arrived (:data:`ARRIVAL`, within the acceptance radius: ArduSub's leg target flies
the whole leg before the item completes), then held there (position kept) for the target's hold time. The
heading faces the region of interest while one is set, else the next target
(``WP_YAW_BEHAVIOR`` 1). Camera actions happen as the NAV item after them starts;
:attr:`MissionRunner.log` records each with its time and target.
"""

from __future__ import annotations

import numpy as np

from pierguard.mission.ardusub import FlightPlan
from pierguard.sim.frames import enu_to_ned
from pierguard.sim.guidance import LineOfSight

HOLD_GAIN = 1.0
"""1/s: the station-keeping velocity per metre of position error while holding."""
ARRIVAL = 0.1
"""m: how close the vehicle is when ArduSub's leg target has arrived at the waypoint (the target flies the whole leg
and stops there, the vehicle a short lag behind; the item completes only then and within ``WPNAV_RADIUS``)."""


class MissionRunner:
    """Guidance through a flight plan (map metres), with the interface of :class:`~pierguard.sim.guidance.LineOfSight`.

    Parameters
    ----------
    plan : FlightPlan
    start : ndarray (3,)
        The vehicle's NED position when the mission starts.
    speed : float
        m/s along legs (``WPNAV_SPEED``).
    radius : float
        m: acceptance radius (``WPNAV_RADIUS``).
    """

    def __init__(self, plan: FlightPlan, start: np.ndarray, speed: float, radius: float) -> None:
        self.targets = enu_to_ned(plan.targets)
        self.hold = plan.hold
        self.roi = [None if r is None else enu_to_ned(np.r_[r, 0.0])[:2] for r in plan.heading]
        self.tilt = plan.tilt
        self.events: dict[int, list[str]] = {}
        for index, kind, _ in plan.events:
            self.events.setdefault(index, []).append(kind)
        self.speed, self.radius = float(speed), float(radius)
        self.route = LineOfSight(np.vstack([start, self.targets]), speed)  # the whole route, for cross-track
        self.time = 0.0
        self.log: list[tuple[float, str, int]] = []
        self.command = np.zeros(3)
        self.yaw = self.route.yaw
        self.k = -1
        self._advance(np.asarray(start, dtype=np.float64))

    def _advance(self, position: np.ndarray) -> None:
        """Start the next target's NAV item: its camera actions happen now."""
        self.k += 1
        if self.k >= len(self.targets):
            return
        for kind in self.events.get(self.k, []):
            self.log.append((self.time, kind, self.k))
        target = self.targets[self.k]
        if np.linalg.norm(target - position) <= max(self.radius, 1e-6):
            self.leg, self.left = None, float(self.hold[self.k])
        else:
            self.leg = LineOfSight(np.array([position, target]), self.speed, acceptance=min(self.radius, ARRIVAL))
            self.left = None
            self.leg.command = self.command.copy()

    @property
    def current_tilt(self) -> float:
        """Camera tilt (radians) set for the current target."""
        return float(self.tilt[min(max(self.k, 0), len(self.tilt) - 1)])

    def cross_track(self, position: np.ndarray) -> float:
        """Distance (m) from ``position`` (3,) NED to the planned route."""
        return self.route.cross_track(position)

    def _heading(self, position: np.ndarray) -> float:
        roi = self.roi[self.k]
        if roi is not None:
            offset = roi - position[:2]
            return float(np.arctan2(offset[1], offset[0])) if np.hypot(*offset) > 0.2 else self.yaw
        offset = self.targets[self.k] - position
        return float(np.arctan2(offset[1], offset[0])) if np.hypot(offset[0], offset[1]) > 0.2 else self.yaw

    def step(self, position: np.ndarray, dt: float) -> tuple[np.ndarray, float, bool]:
        """Desired NED velocity (3,), heading and whether the mission is finished."""
        self.time += dt
        while self.k < len(self.targets):
            if self.leg is not None:
                desired, _, reached = self.leg.step(position, dt)
                if not reached:
                    self.command = desired
                    self.yaw = self._heading(position)
                    return desired.copy(), self.yaw, False
                self.leg, self.left = None, float(self.hold[self.k])
            if self.left is not None and self.left > 0:
                error = self.targets[self.k] - position
                desired = HOLD_GAIN * error
                norm = np.linalg.norm(desired)
                self.command = desired if norm <= self.speed else desired * (self.speed / norm)
                self.left -= dt
                self.yaw = self._heading(position)
                return self.command.copy(), self.yaw, False
            self._advance(position)
        self.command = np.zeros(3)
        return self.command, self.yaw, True
