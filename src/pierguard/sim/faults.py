"""Injected faults: ``KIND@T`` strings, and what each does to the simulated vehicle.

Each kind is one :data:`FAULTS` entry whose effect fills in a run's :class:`Effects`
(:func:`fault_effects`); the simulator reads those, never a kind's name. Kinds (each
trips one trigger of :mod:`pierguard.sim.safety`):

- ``comm-loss``: the ground station's heartbeats stop at ``T``;
- ``attitude``: an external roll moment of ``SNAG_MOMENT`` N m for ``SNAG_TIME`` s (a snagged tether);
- ``deviation``: an external sideways force of ``PUSH_FORCE`` N for ``PUSH_TIME`` s (a propeller wash or a gust);
- ``imu-nan``: the IMU reads NaN from ``T``;
- ``imu-frozen``: the IMU repeats its last reading from ``T``;
- ``depth-range``: the pressure sensor reads beyond its 30 bar range from ``T``.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from pierguard.errors import PierGuardError
from pierguard.registry import Registry
from pierguard.sim.safety import ATTITUDE, COMM_LOSS, DEVIATION, SENSOR
from pierguard.sim.sensors import FROZEN, NAN, OUT_OF_RANGE

SNAG_MOMENT = 25.0
SNAG_TIME = 2.0
PUSH_FORCE = 120.0
PUSH_TIME = 3.0


@dataclass
class Effects:
    """What a run's injected faults do, filled in by each kind's :attr:`FaultKind.effect`.

    Attributes
    ----------
    sensors : dict
        Sensor (``"imu"`` or ``"depth"``) -> ``(failure mode, start time)``, as :class:`~pierguard.sim.sensors.Sensors`
        takes them.
    comm_loss : float
        When the ground station's heartbeats stop, s (``inf``: never).
    pushes : list of (float, float, ndarray)
        ``(start, end, wrench (6,))``: an external body wrench over ``start <= t < end``.
    """

    sensors: dict[str, tuple[str, float]] = field(default_factory=dict)
    comm_loss: float = np.inf
    pushes: list[tuple[float, float, np.ndarray]] = field(default_factory=list)

    def wrench(self, t: float) -> np.ndarray:
        """Body wrench (6,) the pushes apply at time ``t``."""
        total = np.zeros(6)
        for start, end, wrench in self.pushes:
            if start <= t < end:
                total += wrench
        return total


@dataclass(frozen=True)
class FaultKind:
    """A fault kind: the safety trigger it must trip and its effect, ``effect(effects, start)``."""

    name: str
    description: str
    trigger: str
    effect: Callable[[Effects, float], None]


def _push(axis: int, size: float, duration: float) -> Callable[[Effects, float], None]:
    wrench = np.zeros(6)
    wrench[axis] = size
    return lambda effects, start: effects.pushes.append((start, start + duration, wrench))


def _sensor(sensor: str, mode: str) -> Callable[[Effects, float], None]:
    return lambda effects, start: effects.sensors.__setitem__(sensor, (mode, start))


def _link_lost(effects: Effects, start: float) -> None:
    effects.comm_loss = min(effects.comm_loss, start)


FAULTS: Registry[FaultKind] = Registry("fault kind", (
    FaultKind("comm-loss", "the ground station's heartbeats stop", COMM_LOSS, _link_lost),
    FaultKind("attitude", f"an external roll moment of {SNAG_MOMENT:g} N m for {SNAG_TIME:g} s (a snagged tether)",
              ATTITUDE, _push(3, SNAG_MOMENT, SNAG_TIME)),
    FaultKind("deviation", f"an external sideways force of {PUSH_FORCE:g} N for {PUSH_TIME:g} s (a propeller wash)",
              DEVIATION, _push(1, PUSH_FORCE, PUSH_TIME)),
    FaultKind("imu-nan", "the IMU reads NaN", SENSOR, _sensor("imu", NAN)),
    FaultKind("imu-frozen", "the IMU repeats its last reading", SENSOR, _sensor("imu", FROZEN)),
    FaultKind("depth-range", "the pressure sensor reads beyond its 30 bar range", SENSOR, _sensor("depth", OUT_OF_RANGE)),
))
"""The fault-kind registry: name -> :class:`FaultKind` (``--fault KIND@T``, ``pierguard list faults``)."""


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
        return FAULTS[self.kind].trigger

    def __str__(self) -> str:
        return f"{self.kind}@{self.time:g}"


def fault_effects(faults: tuple[Fault, ...]) -> Effects:
    """What ``faults`` do to a run, each kind's effect applied from its start time (shared: read, never modify)."""
    return _effects(tuple(faults), tuple(FAULTS[fault.kind] for fault in faults))


@functools.lru_cache(maxsize=64)
def _effects(faults: tuple[Fault, ...], kinds: tuple) -> Effects:
    """:func:`fault_effects`, kept per faults and the registered kinds they name (a kind registered anew is read
    anew)."""
    effects = Effects()
    for fault, kind in zip(faults, kinds):
        kind.effect(effects, fault.time)
    return effects


def external_wrench(faults: tuple[Fault, ...], t: float) -> np.ndarray:
    """Body wrench (6,) the mechanical faults apply at time ``t``."""
    return fault_effects(tuple(faults)).wrench(t)
