"""Water current: a constant mean plus a seeded first-order Gauss-Markov disturbance (Fossen 2021, Sec. 8.3)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pierguard.errors import InputError
from pierguard.sim.frames import enu_to_ned

DEFAULT_GUST_STD = 0.05
"""m/s: stationary standard deviation of the disturbance per horizontal axis (a third of it vertically)."""
DEFAULT_GUST_TIME = 20.0
"""s: correlation time of the disturbance."""


@dataclass(frozen=True)
class Current:
    """A current ``mean + b(t)`` with ``b' = -b / T + w`` per axis, in map metres per second (east, north, up).

    Parameters
    ----------
    mean : tuple of float, shape (3,)
        Constant part, m/s, map frame.
    gust_std : float
        Stationary standard deviation of ``b`` per horizontal axis, m/s (vertical: a third).
    time_constant : float
        Correlation time ``T`` of ``b``, s.
    """

    mean: tuple = (0.0, 0.0, 0.0)
    gust_std: float = DEFAULT_GUST_STD
    time_constant: float = DEFAULT_GUST_TIME

    def __post_init__(self) -> None:
        mean = np.asarray(self.mean, dtype=np.float64).reshape(-1)
        if mean.shape != (3,) or not np.all(np.isfinite(mean)):
            raise InputError(f"--current must be three finite numbers of m/s, got {self.mean}")
        if not (np.isfinite(self.gust_std) and self.gust_std >= 0 and self.time_constant > 0):
            raise InputError("the current's disturbance needs a non-negative deviation and a positive time constant")
        object.__setattr__(self, "mean", tuple(float(v) for v in mean))

    def series(self, steps: int, dt: float, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
        """NED current (steps, 3) m/s at ``t = k dt`` and its rate (steps, 3) m/s^2 over each step.

        The exact discretisation ``b[k+1] = a b[k] + s sqrt(1 - a^2) n[k]``, ``a = exp(-dt / T)``,
        started in its stationary distribution.
        """
        scale = self.gust_std * np.array([1.0, 1.0, 1.0 / 3.0])
        a = np.exp(-dt / self.time_constant)
        noise = rng.standard_normal((steps, 3)) * scale
        kick = np.sqrt(1.0 - a * a)
        drive = kick * noise
        drive[0] = noise[0]
        from scipy import signal  # here, not at the top: slow to import, and only this uses it

        gust = signal.lfilter([1.0], [1.0, -a], drive, axis=0)
        velocity = enu_to_ned(np.asarray(self.mean) + gust)
        rate = np.zeros_like(velocity)
        rate[:-1] = np.diff(velocity, axis=0) / dt
        return velocity, rate
