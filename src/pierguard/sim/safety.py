"""The safety protocol (PierGuard paper, Sec. V): watch the telemetry, refuse unsafe commands, trigger surfacing.

:class:`SafetyMonitor` takes one telemetry sample at a time, so it runs the same in
the simulation loop and on a live stream. It triggers on

- communication loss: no heartbeat for ``heartbeat_timeout`` s (3 s, this monitor's
  own; ArduSub's firmware acts on ``FS_PILOT_TIMEOUT`` and ``FS_GCS_TIMEOUT``, see
  :mod:`pierguard.sim.failsafe`);
- attitude instability: roll or pitch beyond ``max_tilt`` or a body rate beyond ``max_rate``;
- deviation: the vehicle farther than ``max_deviation`` from the planned route, so
  close to an obstacle that its hull may touch it, or closing on the structure so fast
  that it would reach it within ``contact_horizon`` s (the caller gives the distance and
  the time, from the vehicle's own estimate);
- sensor faults: a non-finite reading, an IMU reading repeated exactly for
  ``frozen_samples`` samples (real noise never repeats), a pressure outside the
  sensor's range, a depth outside the map, or a navigation estimate whose horizontal
  1-sigma uncertainty exceeds ``max_position_sigma`` (the estimate can no longer be trusted
  to keep the clearance).

Each trigger's detection bound, after the condition first holds at a sample: one
sample for attitude, deviation, non-finite and out-of-range readings;
``frozen_samples`` samples for a frozen IMU; ``heartbeat_timeout`` plus one sample
after the last heartbeat for communication loss. :class:`CommandLimiter` clamps
speed and thrust to the vehicle's limits and rejects targets outside the map, each
logged once per episode.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from pierguard.sim.sensors import PRESSURE_RANGE, Reading

COMM_LOSS, ATTITUDE, DEVIATION, SENSOR = "comm-loss", "attitude", "deviation", "sensor"
TRIGGERS = (COMM_LOSS, ATTITUDE, DEVIATION, SENSOR)


@dataclass(frozen=True)
class SafetyLimits:
    """Thresholds of the safety protocol."""

    heartbeat_timeout: float = 3.0
    max_tilt: float = np.deg2rad(35.0)
    max_rate: float = np.deg2rad(90.0)
    max_deviation: float = 1.0
    frozen_samples: int = 5
    contact_horizon: float = 1.0
    max_position_sigma: float = 0.3

    def __post_init__(self) -> None:
        if not (self.heartbeat_timeout > 0 and 0 < self.max_tilt < np.pi / 2 and self.max_rate > 0
                and self.max_deviation > 0 and self.frozen_samples >= 2 and self.contact_horizon >= 0
                and self.max_position_sigma > 0):
            raise ValueError("safety limits must be positive (tilt below 90 degrees, at least two frozen samples)")

    def bound(self, trigger: str, sample_period: float) -> float:
        """Seconds within which ``trigger`` is detected once its condition holds (see the module notes)."""
        if trigger == COMM_LOSS:
            return self.heartbeat_timeout + sample_period
        if trigger == "frozen":
            return self.frozen_samples * sample_period
        return sample_period


@dataclass(frozen=True)
class Event:
    """Something the protocol saw or did: time (s), kind, one-line message, map position (3,)."""

    time: float
    kind: str
    message: str
    position: tuple

    def to_dict(self) -> dict:
        return {"time": round(self.time, 4), "kind": self.kind, "message": self.message,
                "position": [round(float(v), 4) for v in self.position]}


@dataclass
class SafetyMonitor:
    """Watches telemetry samples; :meth:`update` returns the trigger event the first time one fires.

    Parameters
    ----------
    limits : SafetyLimits
    depth_range : (float, float)
        Depths (m below the surface) the map spans; a reading outside is a sensor fault.
    """

    limits: SafetyLimits = field(default_factory=SafetyLimits)
    depth_range: tuple = (-np.inf, np.inf)
    last_heartbeat: float = 0.0
    triggered: Event | None = None
    reason: str = ""
    passed: set = field(default_factory=set)
    _repeats: int = 0
    _previous: tuple | None = None

    def heartbeat(self, t: float) -> None:
        """A heartbeat from the ground station arrived at ``t``."""
        self.last_heartbeat = t

    def update(self, t: float, reading: Reading, attitude: np.ndarray, deviation: float, position,
               inside_clearance: bool = False, contact_in: float = np.inf, position_sigma: float = 0.0) -> Event | None:
        """Check one sample: IMU/depth ``reading``, (roll, pitch) radians, distance to the route (m), map
        position (3,), whether the vehicle is so close to an obstacle that its hull may touch it, the time (s) before
        it would reach the structure at its speed, and its estimate's horizontal 1-sigma uncertainty (m).

        :attr:`reason` names what tripped: ``heartbeat``, ``nan``, ``range``, ``depth``, ``frozen``, ``navigation``,
        ``tilt``, ``rate``, ``route``, ``hull`` or ``closing``."""
        if self.triggered is not None:
            return None
        for kind, message, reason in self._conditions(t, reading, attitude, deviation, inside_clearance, contact_in,
                                                      position_sigma):
            if reason not in self.passed:
                self.reason = reason
                self.triggered = Event(t, kind, message, tuple(np.asarray(position, dtype=float)))
                return self.triggered
        return None

    def resume(self) -> None:
        """Watch on after a trigger the vehicle flew through (its response was to continue): the same reason does
        not trip again, every other still does."""
        if self.triggered is not None:
            self.passed.add(self.reason)
            self.triggered = None

    def _conditions(self, t: float, reading: Reading, attitude: np.ndarray, deviation: float, inside_clearance: bool,
                    contact_in: float, position_sigma: float):
        """Every condition that holds at this sample, in the order of :attr:`reason`'s list."""
        limits = self.limits
        if t - self.last_heartbeat > limits.heartbeat_timeout:
            yield COMM_LOSS, f"no heartbeat for {t - self.last_heartbeat:.2f} s", "heartbeat"
        finite = (np.isfinite(reading.accel).all() and np.isfinite(reading.gyro).all()
                  and math.isfinite(reading.pressure) and math.isfinite(reading.depth) and math.isfinite(reading.heading))
        if not finite:
            yield SENSOR, "non-finite sensor reading", "nan"
        if not PRESSURE_RANGE[0] <= reading.pressure <= PRESSURE_RANGE[1]:
            yield SENSOR, f"pressure {reading.pressure:.1f} mbar outside the sensor's range", "range"
        if not self.depth_range[0] <= reading.depth <= self.depth_range[1]:
            yield SENSOR, f"depth {reading.depth:.2f} m outside the map", "depth"
        imu = (*reading.accel, *reading.gyro)
        self._repeats = self._repeats + 1 if imu == self._previous else 0
        self._previous = imu
        if self._repeats + 1 >= limits.frozen_samples:
            yield SENSOR, f"IMU frozen for {self._repeats + 1} samples", "frozen"
        if position_sigma > limits.max_position_sigma:
            yield SENSOR, (f"navigation: position uncertain by {position_sigma:.2f} m "
                           f"(limit {limits.max_position_sigma:g} m)"), "navigation"
        tilt = max(abs(float(attitude[0])), abs(float(attitude[1])))
        if tilt > limits.max_tilt:
            yield ATTITUDE, f"tilt {np.degrees(tilt):.1f} deg beyond {np.degrees(limits.max_tilt):.0f} deg", "tilt"
        rate = float(np.max(np.abs(reading.gyro)))
        if rate > limits.max_rate:
            yield ATTITUDE, f"body rate {np.degrees(rate):.1f} deg/s beyond {np.degrees(limits.max_rate):.0f} deg/s", "rate"
        if deviation > limits.max_deviation:
            yield DEVIATION, f"{deviation:.2f} m from the planned route (limit {limits.max_deviation:g} m)", "route"
        if inside_clearance:
            yield DEVIATION, f"the hull may touch an obstacle ({deviation:.2f} m off the route)", "hull"
        if contact_in < limits.contact_horizon:
            yield DEVIATION, (f"closing on the structure: contact in {contact_in:.2f} s at this speed "
                              f"({deviation:.2f} m off the route)"), "closing"


@dataclass
class CommandLimiter:
    """Clamps commanded speed and flags saturated thrust; each kind logged once until it clears."""

    max_speed: float
    active: set = field(default_factory=set)

    def speed(self, velocity: np.ndarray) -> tuple[np.ndarray, str | None]:
        """``velocity`` (3,) clamped to :attr:`max_speed`, and a message the first time it clamps."""
        speed = float(np.linalg.norm(velocity))
        if speed <= self.max_speed:
            self.active.discard("speed")
            return velocity, None
        return velocity * (self.max_speed / speed), self._once("speed", f"speed {speed:.2f} m/s clamped to {self.max_speed:g}")

    def thrust(self, scale: float) -> str | None:
        """A message the first time the allocation delivered only a share ``scale`` < 1 of the horizontal demand."""
        if scale >= 1.0:
            self.active.discard("thrust")
            return None
        return self._once("thrust", f"thrust saturated: {100 * scale:.0f} % of the horizontal demand delivered")

    def _once(self, kind: str, message: str) -> str | None:
        if kind in self.active:
            return None
        self.active.add(kind)
        return message
