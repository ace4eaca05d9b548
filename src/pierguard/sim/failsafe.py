"""What the vehicle does after a trigger: ArduSub's own failsafes, or the planned escape PierGuard's companion flies.

ArduSub's failsafes and their defaults, read from ``ArduSub/Parameters.cpp``,
``ArduSub/config.h`` and ``ArduSub/failsafe.cpp`` (ArduPilot master):

- ground station lost: ``FS_GCS_ENABLE`` (default 2, disarm; 1 warn, 3 depth hold,
  4 surface) after ``FS_GCS_TIMEOUT`` s (default 5) without a GCS heartbeat; pilot input
  lost: ``FS_PILOT_INPUT`` (default 2, disarm) after ``FS_PILOT_TIMEOUT`` (3 s) without a
  joystick message. A tether that parts stops both; the shorter timeout acts first.
- EKF bad for 2 s: ``FS_EKF_ACTION`` (default 0, disabled; 1 warn, 2 disarm).
- Depth sensor unhealthy: ``failsafe_sensors_check`` switches AUTO to MANUAL, always.
- Crash (attitude error beyond 30 degrees for 2 s): ``FS_CRASH_CHECK`` (default 0; 2 disarm).
- Leak: ``FS_LEAK_ENABLE`` (default 1, warn; 2 surface). Terrain data lost in AUTO:
  ``FS_TERRAIN_ENAB`` (default 0, disarm). Internal pressure and temperature
  (``FS_PRESS_ENABLE``, ``FS_TEMP_ENABLE``) only warn.
- No failsafe watches the distance to the route or to the structure: AUTO flies on.

A disarmed vehicle (and MANUAL with no pilot input) has zero thrust: the BlueROV2
Heavy, slightly buoyant, floats up. SURFACE climbs straight up at ``WPNAV_SPEED_UP``
holding attitude, with no horizontal thrust; depth hold (ALT_HOLD) keeps the depth with
no horizontal thrust, so a current carries the vehicle.

:data:`RESPONSES`: ``ardusub`` flies what the firmware does with the given parameters;
``pierguard`` flies what PierGuard's companion monitor commands on every trigger (the
planned collision-free escape to open water), which ArduSub does not do by itself.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from pierguard.errors import PierGuardError

ARDUSUB_DEFAULTS: dict[str, float] = {
    "FS_GCS_ENABLE": 2, "FS_GCS_TIMEOUT": 5.0, "FS_PILOT_INPUT": 2, "FS_PILOT_TIMEOUT": 3.0,
    "FS_EKF_ACTION": 0, "FS_EKF_THRESH": 0.8, "FS_CRASH_CHECK": 0, "FS_LEAK_ENABLE": 1, "FS_TERRAIN_ENAB": 0,
    "FS_PRESS_ENABLE": 0, "FS_TEMP_ENABLE": 0, "WPNAV_SPEED_UP": 250.0,
}
"""ArduSub's defaults of the parameters the simulator models (cm/s, s)."""
MISSION_PARAMETERS = ("WPNAV_RADIUS", "WPNAV_SPEED", "WPNAV_SPEED_DN", "WP_YAW_BEHAVIOR", "MIS_RESTART", "MNT1_TYPE",
                      "CAM1_TYPE")
"""Parameters a mission's ``.param`` file carries that the failsafes do not read."""
KNOWN = frozenset(ARDUSUB_DEFAULTS) | frozenset(MISSION_PARAMETERS)

CONTINUE, DISARM, SURFACE, DEPTH_HOLD, MANUAL, ESCAPE = "continue", "disarm", "surface", "depth-hold", "manual", "escape"
ACTIONS = (CONTINUE, DISARM, SURFACE, DEPTH_HOLD, MANUAL, ESCAPE)
FLOATING = (DISARM, MANUAL)
"""Actions that leave the thrusters at zero."""
RESPONSES = ("ardusub", "pierguard")

_GCS = {0: CONTINUE, 1: CONTINUE, 2: DISARM, 3: DEPTH_HOLD, 4: SURFACE}
_PILOT = {0: CONTINUE, 1: CONTINUE, 2: DISARM}
_DISARM_ON_2 = {0: CONTINUE, 1: CONTINUE, 2: DISARM}


@dataclass(frozen=True)
class Response:
    """What the vehicle does after a trigger: ``action`` (one of :data:`ACTIONS`), the parameter that chose it and its
    value (None for a fixed behaviour), and the delay, s, from the trigger's detection to the action."""

    action: str
    parameter: str | None
    value: float | None
    delay: float = 0.0

    def to_dict(self) -> dict:
        return {"action": self.action, "parameter": self.parameter, "value": self.value, "delay_s": self.delay}


def ardusub_response(trigger: str, reason: str, parameters: dict[str, float], heartbeat_timeout: float) -> Response:
    """ArduSub's response to the monitor's ``trigger`` (with its ``reason``: ``frozen``, ``nan``, ``range``,
    ``navigation``, ... for a sensor trigger) under ``parameters`` (ArduSub's defaults filled in).

    ``heartbeat_timeout`` is the monitor's own, s: the firmware's timeouts count from the same last heartbeat.
    """
    p = {**ARDUSUB_DEFAULTS, **parameters}
    if trigger == "comm-loss":
        pilot, gcs = int(p["FS_PILOT_INPUT"]), int(p["FS_GCS_ENABLE"])
        candidates = []
        if pilot == 2:
            candidates.append(Response(DISARM, "FS_PILOT_INPUT", pilot, float(p["FS_PILOT_TIMEOUT"])))
        if _GCS.get(gcs, CONTINUE) != CONTINUE:
            candidates.append(Response(_GCS[gcs], "FS_GCS_ENABLE", gcs, float(p["FS_GCS_TIMEOUT"])))
        if not candidates:
            return Response(CONTINUE, "FS_GCS_ENABLE", gcs)
        first = min(candidates, key=lambda r: r.delay)
        return Response(first.action, first.parameter, first.value, max(first.delay - heartbeat_timeout, 0.0))
    if trigger == "sensor" and reason in ("range", "depth"):
        return Response(MANUAL, None, None)  # failsafe_sensors_check: a bad depth sensor leaves AUTO for MANUAL
    if trigger == "sensor":  # the IMU or the estimate fails: the EKF's variances grow; 2 s of bad EKF trips FS_EKF
        action = int(p["FS_EKF_ACTION"])
        return Response(_DISARM_ON_2.get(action, CONTINUE), "FS_EKF_ACTION", action, 2.0)
    if trigger == "attitude":
        action = int(p["FS_CRASH_CHECK"])
        return Response(_DISARM_ON_2.get(action, CONTINUE), "FS_CRASH_CHECK", action, 2.0)
    return Response(CONTINUE, None, None)  # deviation: no ArduSub failsafe watches the route


def response_to(policy: str, trigger: str, reason: str, parameters: dict[str, float],
                heartbeat_timeout: float) -> Response:
    """The response ``policy`` (one of :data:`RESPONSES`) flies after ``trigger``."""
    if policy == "pierguard":
        return Response(ESCAPE, None, None)
    return ardusub_response(trigger, reason, parameters, heartbeat_timeout)


def check_policy(policy: str) -> str:
    if policy not in RESPONSES:
        raise PierGuardError(f"--response {policy!r}: choose one of {', '.join(RESPONSES)}")
    return policy


def check_parameters(parameters: dict[str, float], source: str | Path) -> dict[str, float]:
    """Refuse names the simulator does not model (a typo would silently fly ArduSub's default)."""
    unknown = sorted(set(parameters) - KNOWN)
    if unknown:
        raise PierGuardError(f"{source}: unknown ArduSub parameter {unknown[0]}; the simulator reads "
                             f"{', '.join(sorted(ARDUSUB_DEFAULTS))} (and a mission's {', '.join(MISSION_PARAMETERS)})")
    return dict(parameters)
