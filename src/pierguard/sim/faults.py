"""Injected faults: ``KIND@T`` strings, and what each does to the simulated vehicle.

Kinds (each trips one trigger of :mod:`pierguard.sim.safety`):

- ``comm-loss``: the ground station's heartbeats stop at ``T``;
- ``attitude``: an external roll moment of ``SNAG_MOMENT`` N m for ``SNAG_TIME`` s (a snagged tether);
- ``deviation``: an external sideways force of ``PUSH_FORCE`` N for ``PUSH_TIME`` s (a propeller wash or a gust);
- ``imu-nan``: the IMU reads NaN from ``T``;
- ``imu-frozen``: the IMU repeats its last reading from ``T``;
- ``depth-range``: the pressure sensor reads beyond its 30 bar range from ``T``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pierguard.errors import PierGuardError
from pierguard.sim.safety import ATTITUDE, COMM_LOSS, DEVIATION, SENSOR
from pierguard.sim.sensors import FROZEN, NAN, OUT_OF_RANGE

SNAG_MOMENT = 25.0
SNAG_TIME = 2.0
PUSH_FORCE = 120.0
PUSH_TIME = 3.0

FAULTS = {
    "comm-loss": COMM_LOSS,
    "attitude": ATTITUDE,
    "deviation": DEVIATION,
    "imu-nan": SENSOR,
    "imu-frozen": SENSOR,
    "depth-range": SENSOR,
}
"""Fault kind -> the safety trigger it must trip."""
SENSOR_FAULTS = {"imu-nan": ("imu", NAN), "imu-frozen": ("imu", FROZEN), "depth-range": ("depth", OUT_OF_RANGE)}


@dataclass(frozen=True)
class Fault:
    """A fault ``kind`` (a key of :data:`FAULTS`) starting at ``time`` seconds."""

    kind: str
    time: float

    @classmethod
    def parse(cls, text: str) -> Fault:
        """``KIND@T``, e.g. ``comm-loss@12.5``.

        Raises
        ------
        PierGuardError
            For an unknown kind or a time that is not a non-negative number.
        """
        kind, sep, when = text.partition("@")
        if kind not in FAULTS or not sep:
            raise PierGuardError(f"--fault {text!r}: write KIND@SECONDS with KIND one of {', '.join(FAULTS)}")
        try:
            time = float(when)
        except ValueError:
            raise PierGuardError(f"--fault {text!r}: {when!r} is not a number of seconds") from None
        if not np.isfinite(time) or time < 0:
            raise PierGuardError(f"--fault {text!r}: the time must be a non-negative number of seconds")
        return cls(kind, time)

    @property
    def trigger(self) -> str:
        """The safety trigger this fault must trip."""
        return FAULTS[self.kind]

    def __str__(self) -> str:
        return f"{self.kind}@{self.time:g}"


def external_wrench(faults: tuple[Fault, ...], t: float) -> np.ndarray:
    """Body wrench (6,) the mechanical faults apply at time ``t``."""
    wrench = np.zeros(6)
    for fault in faults:
        if fault.kind == "attitude" and fault.time <= t < fault.time + SNAG_TIME:
            wrench[3] += SNAG_MOMENT
        elif fault.kind == "deviation" and fault.time <= t < fault.time + PUSH_TIME:
            wrench[1] += PUSH_FORCE
    return wrench
