"""What the vehicle does after a trigger: ArduSub's own failsafes, or the planned escape PierGuard's companion flies.

ArduSub's failsafes and their defaults, read from ``ArduSub/Parameters.cpp``,
``ArduSub/config.h`` and ``ArduSub/failsafe.cpp`` (ArduPilot master):

- ground station lost: ``FS_GCS_ENABLE`` (default 2, disarm; 1 warn, 3 depth hold,
  4 surface) after ``FS_GCS_TIMEOUT`` s (default 5) without a GCS heartbeat; pilot input
  lost: ``FS_PILOT_INPUT`` (default 2, disarm) after ``FS_PILOT_TIMEOUT`` (3 s) without a
  joystick message. A tether that parts stops both; the shorter timeout acts first.
- EKF bad for 2 s without a break: ``FS_EKF_ACTION`` (default 0, disabled; 1 warn, 2 disarm).
- Depth sensor unhealthy: ``failsafe_sensors_check`` switches AUTO to MANUAL, always.
- Crash (attitude error beyond 30 degrees for 2 s without a break): ``FS_CRASH_CHECK``
  (default 0; 2 disarm). Nothing watches the body rates.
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
planned collision-free escape to open water), which ArduSub does not do by itself; it
needs a firmware that leaves a lost link to it (:func:`companion_parameters`).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pierguard.errors import PierGuardError
from pierguard.mission.ardusub import FAILSAFE_PARAMETERS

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
RESPONSES = ("ardusub", "pierguard")

_GCS = {0: CONTINUE, 1: CONTINUE, 2: DISARM, 3: DEPTH_HOLD, 4: SURFACE}
_PILOT = {0: CONTINUE, 1: CONTINUE, 2: DISARM}
_DISARM_ON_2 = {0: CONTINUE, 1: CONTINUE, 2: DISARM}


@dataclass(frozen=True)
class Response:
    """What the vehicle does after a trigger: ``action`` (one of :data:`ACTIONS`), the parameter that chose it and its
    value (None for a fixed behaviour), the delay, s, from the trigger's detection to the action, and the firmware's
    condition that must hold throughout that delay for the action to happen (``crash``: an attitude error beyond 30
    degrees; ``ekf``: a failed IMU or an estimate beyond its limit; None: none)."""

    action: str
    parameter: str | None
    value: float | None
    delay: float = 0.0
    persist: str | None = None

    def to_dict(self) -> dict:
        return {"action": self.action, "parameter": self.parameter, "value": self.value, "delay_s": self.delay}


CRASH_ANGLE = np.deg2rad(30.0)
"""rad: ArduSub's crash check fires on an attitude error beyond this for :data:`PERSIST` s."""
PERSIST = 2.0
"""s: how long the crash check's and the EKF check's condition must hold (``failsafe.cpp``)."""


def ardusub_response(trigger: str, reason: str, parameters: dict[str, float]) -> Response:
    """ArduSub's response to the monitor's ``trigger`` (with its ``reason``: ``frozen``, ``nan``, ``range``,
    ``navigation``, ``tilt``, ... as :meth:`~pierguard.sim.safety.SafetyMonitor.update` names them) under
    ``parameters`` (ArduSub's defaults filled in).

    A lost link is the firmware's own timers' business (:func:`link_loss_actions`), not the monitor's: its response
    here is to fly on.
    """
    p = {**ARDUSUB_DEFAULTS, **parameters}
    if trigger == "sensor" and reason in ("range", "depth"):
        return Response(MANUAL, None, None)  # failsafe_sensors_check: a bad depth sensor leaves AUTO for MANUAL
    if trigger == "sensor":  # the IMU or the estimate fails: the EKF's variances grow; 2 s of bad EKF trips FS_EKF
        action = int(p["FS_EKF_ACTION"])
        return Response(_DISARM_ON_2.get(action, CONTINUE), "FS_EKF_ACTION", action, PERSIST, "ekf")
    if trigger == "attitude" and reason == "tilt":  # the crash check watches the attitude error, never the rates
        action = int(p["FS_CRASH_CHECK"])
        return Response(_DISARM_ON_2.get(action, CONTINUE), "FS_CRASH_CHECK", action, PERSIST, "crash")
    return Response(CONTINUE, None, None)  # a lost link (see above), body rates, deviation: no failsafe of ArduSub's


def link_loss_actions(lost: float, last_heartbeat: float, parameters: dict[str, float]) -> list[tuple[float, Response]]:
    """The firmware's actions, in time order, when the tether's link is lost at ``lost`` s (the last GCS heartbeat
    having come at ``last_heartbeat`` s): the pilot-input failsafe ``FS_PILOT_TIMEOUT`` after the last joystick
    message (sent until the loss), the GCS failsafe ``FS_GCS_TIMEOUT`` after the last heartbeat."""
    p = {**ARDUSUB_DEFAULTS, **parameters}
    out = []
    pilot, gcs = int(p["FS_PILOT_INPUT"]), int(p["FS_GCS_ENABLE"])
    if _PILOT.get(pilot, CONTINUE) != CONTINUE:
        out.append((lost + float(p["FS_PILOT_TIMEOUT"]), Response(_PILOT[pilot], "FS_PILOT_INPUT", pilot)))
    if _GCS.get(gcs, CONTINUE) != CONTINUE:
        out.append((last_heartbeat + float(p["FS_GCS_TIMEOUT"]), Response(_GCS[gcs], "FS_GCS_ENABLE", gcs)))
    return sorted(out, key=lambda item: item[0])


def response_to(policy: str, trigger: str, reason: str, parameters: dict[str, float]) -> Response:
    """The response ``policy`` (one of :data:`RESPONSES`) flies after ``trigger``."""
    if policy == "pierguard":
        return Response(ESCAPE, None, None)
    return ardusub_response(trigger, reason, parameters)


def companion_parameters(parameters: dict[str, float]) -> dict[str, float]:
    """The parameters a vehicle flown by PierGuard's companion needs (:data:`FAILSAFE_PARAMETERS`) under ``parameters``:
    a firmware that disarms, holds or surfaces on a lost link would take the vehicle from the companion.

    Raises
    ------
    PierGuardError
        Where ``parameters`` set the link failsafes to act.
    """
    merged = {**FAILSAFE_PARAMETERS, **parameters}
    if _GCS.get(int(merged["FS_GCS_ENABLE"]), CONTINUE) != CONTINUE or int(merged["FS_PILOT_INPUT"]) == 2:
        raise PierGuardError("--response pierguard: the companion flies the escape only on a firmware that does not act "
                             "on a lost link itself: set FS_GCS_ENABLE 0 or 1 and FS_PILOT_INPUT 0 or 1")
    return merged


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
