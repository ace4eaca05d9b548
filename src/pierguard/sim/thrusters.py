"""The BlueROV2 Heavy's eight T200 thrusters: geometry, limits, first-order lag and thrust allocation.

Geometry (body frame x forward, y starboard, z down, metres) as von Benzon et al.
(2022, J. Mar. Sci. Eng. 10:1898, Sec. 2.3) give it: four horizontal thrusters at
``(+-0.156, +-0.111, 0.085)`` vectored at 45 degrees, four vertical ones at
``(+-0.120, +-0.218, 0)`` pushing along -z. Limits are the T200's maximum static
thrust at the supply voltage (Blue Robotics' technical details: 3.71 kgf forward and
2.92 kgf reverse at 12 V, 5.25 and 4.1 kgf at 16 V; :func:`thrust_limits` is linear in
the voltage between and beyond them), so the limits fall as the pack drains and sags.
The datasheet gives static thrust only; the first-order lag's time constant is an assumption.
"""

from __future__ import annotations

import numpy as np
from numba import njit

KGF = 9.80665
FORWARD_LIMIT = 5.25 * KGF
"""N, T200 at 16 V."""
REVERSE_LIMIT = 4.1 * KGF
"""N, T200 at 16 V."""
LIMITS_12V = (3.71 * KGF, 2.92 * KGF)
"""N forward and reverse, T200 at 12 V."""
NOMINAL_VOLTS = 14.8
"""V: the 4-cell Li-ion pack's nominal voltage, at which :func:`~pierguard.sim.vehicle.holdable_current` is judged."""


def thrust_limits(volts: float) -> tuple[float, float]:
    """The T200's forward and reverse limits, N, at a supply of ``volts`` (linear through the 12 V and 16 V figures)."""
    share = (float(volts) - 12.0) / 4.0
    return (LIMITS_12V[0] + share * (FORWARD_LIMIT - LIMITS_12V[0]),
            LIMITS_12V[1] + share * (REVERSE_LIMIT - LIMITS_12V[1]))


FULL_THRUST_POWER = 390.0
"""W: a T200's electrical power at full thrust on 16 V (Blue Robotics datasheet, rounded)."""
THRUST_TIME_CONSTANT = 0.1
"""s: assumed first-order lag of delivered thrust (the datasheet publishes no dynamics)."""

_H = 1.0 / np.sqrt(2.0)
POSITIONS = np.array([
    [0.156, 0.111, 0.085], [0.156, -0.111, 0.085], [-0.156, 0.111, 0.085], [-0.156, -0.111, 0.085],
    [0.120, 0.218, 0.0], [0.120, -0.218, 0.0], [-0.120, 0.218, 0.0], [-0.120, -0.218, 0.0],
])
"""(8, 3) thruster positions: front-right, front-left, rear-right, rear-left horizontals, then the verticals."""
DIRECTIONS = np.array([
    [_H, -_H, 0.0], [_H, _H, 0.0], [-_H, -_H, 0.0], [-_H, _H, 0.0],
    [0.0, 0.0, -1.0], [0.0, 0.0, -1.0], [0.0, 0.0, -1.0], [0.0, 0.0, -1.0],
])
"""(8, 3) unit thrust directions for positive thrust."""


def allocation_matrix(positions: np.ndarray = POSITIONS, directions: np.ndarray = DIRECTIONS) -> np.ndarray:
    """B (6, 8): body wrench ``tau = B f`` of thrusts ``f`` (N); column i is ``[d_i; r_i x d_i]``."""
    return np.vstack([directions.T, np.cross(positions, directions).T]).astype(np.float64)


def allocation_inverse(allocation: np.ndarray) -> np.ndarray:
    """B+ (8, 6), the minimum-norm right inverse of a full-rank B."""
    return np.linalg.pinv(allocation)


@njit(cache=True)
def _fit(base, extra, forward_limit, reverse_limit):
    """The largest a in [0, 1] with every ``base + a * extra`` inside [-reverse_limit, forward_limit]."""
    a = 1.0
    for i in range(base.shape[0]):
        if extra[i] > 1e-12:
            a = min(a, (forward_limit - base[i]) / extra[i])
        elif extra[i] < -1e-12:
            a = min(a, (-reverse_limit - base[i]) / extra[i])
    return max(a, 0.0)


def thrust_share(thrusts: np.ndarray) -> np.ndarray:
    """Each thrust (..., 8) N as a share of its direction's limit (forward or reverse), 0 .. 1 inside the limits."""
    thrusts = np.asarray(thrusts, dtype=np.float64)
    return np.abs(thrusts) / np.where(thrusts >= 0, FORWARD_LIMIT, REVERSE_LIMIT)


def electrical_power(thrusts: np.ndarray) -> np.ndarray:
    """W drawn by the thrusters at thrusts (..., 8) N: full power times each share to the 1.5 (thrust grows as
    power to the 2/3 for a propeller in still water, momentum theory)."""
    return FULL_THRUST_POWER * np.sum(thrust_share(thrusts) ** 1.5, axis=-1)


@njit(cache=True)
def allocate(inverse, wrench, forward_limit, reverse_limit):
    """Thrusts (8,) N for a body wrench (6,), and the share (0, 1] of the surge, sway and yaw demand delivered.

    The minimum-norm solution ``B+ tau``, allocated with priorities: heave, roll and pitch
    (depth and attitude) first, then as much of surge, sway and yaw as fits in the
    limits, scaled together so the horizontal push keeps its direction. Should heave,
    roll and pitch alone exceed the limits, they are scaled down together and the
    horizontal demand is dropped.
    """
    vertical = wrench.copy()
    vertical[0] = 0.0
    vertical[1] = 0.0
    vertical[5] = 0.0
    base = inverse @ vertical
    extra = inverse @ (wrench - vertical)
    inside = _fit(np.zeros_like(base), base, forward_limit, reverse_limit)
    if inside < 1.0:
        return base * inside, 0.0
    share = _fit(base, extra, forward_limit, reverse_limit)
    return base + share * extra, share
