"""The BlueROV2 Heavy as a 6-DOF rigid body in water, in Fossen's vectorial form.

``M_RB nu' + C_RB(nu) nu + M_A nu_r' + C_A(nu_r) nu_r + D(nu_r) nu_r + g(eta) = tau``
(Fossen 2021, *Handbook of Marine Craft Hydrodynamics and Motion Control*, 2nd ed.,
eq. 6.1 and Ch. 10), with ``nu_r = nu - nu_c`` the velocity relative to the water
current. Mass, inertia, added mass, damping, volume and the centre of buoyancy are the
BlueROV2 Heavy figures of von Benzon et al., "An Open-Source Benchmark Simulator:
Control of a BlueROV2 Underwater Robot", J. Mar. Sci. Eng. 10:1898 (2022), Table A1;
thrusters are in :mod:`pierguard.sim.thrusters`.

State ``x`` (20,): NED position (3), Euler angles roll/pitch/yaw (3), body linear and
angular velocity ``u v w p q r`` (6), the eight thrusters' delivered thrust in N (8); the
compiled kernels take it flat, the Python layer reads it by name through its record view
(:data:`STATE_FIELDS`, :func:`state_records`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np
from numba import njit

from pierguard.sim.frames import euler_rates, rotation
from pierguard.sim.thrusters import (
    NOMINAL_VOLTS,
    THRUST_TIME_CONSTANT,
    allocate,
    allocation_inverse,
    allocation_matrix,
    thrust_limits,
)

GRAVITY = 9.81
"""m/s^2."""
SEAWATER_DENSITY = 1025.0
"""kg/m^3: coastal sea water (von Benzon et al. use 1000 for their tank)."""

STATE_FIELDS = (("position", ("x", "y", "z")), ("attitude", ("roll", "pitch", "yaw")), ("velocity", ("u", "v", "w")),
                ("rates", ("p", "q", "r")), ("thrust", tuple(f"thrust{i + 1}" for i in range(8))))
"""The state's parts in order, each with its components' names (the columns of a run's ``state.csv``)."""
STATE_DTYPE = np.dtype([(name, np.float64, (len(parts),)) for name, parts in STATE_FIELDS])
"""One state as a record: NED position m, Euler angles rad, body velocity m/s, body rates rad/s, thrusts N."""
STATE_SIZE = STATE_DTYPE.itemsize // 8
POSITION, ATTITUDE, VELOCITY, RATES, THRUST = (
    slice(STATE_DTYPE.fields[name][1] // 8, STATE_DTYPE.fields[name][1] // 8 + len(parts)) for name, parts in STATE_FIELDS)
"""Each field's slice of a flat state (20,) (the compiled kernels read the state by these)."""
TWIST = slice(VELOCITY.start, RATES.stop)
"""The body velocity ``nu`` (6,) of Fossen's equations: linear then angular."""


def state_records(x: np.ndarray) -> np.ndarray:
    """States (..., 20) as records of :data:`STATE_DTYPE` (...,): a view where ``x`` is a contiguous float array."""
    return np.ascontiguousarray(x, dtype=np.float64).view(STATE_DTYPE)[..., 0]


def state_array(records: np.ndarray) -> np.ndarray:
    """Records of :data:`STATE_DTYPE` (...,) as states (..., 20): a view where ``records`` is contiguous."""
    records = np.ascontiguousarray(records)
    return records.view(np.float64).reshape(records.shape + (STATE_SIZE,))


@dataclass(frozen=True)
class VehicleParams:
    """Rigid-body and hydrodynamic parameters (SI units, body frame x forward, y starboard, z down).

    Defaults are the BlueROV2 Heavy of von Benzon et al. (2022), Table A1. Added mass and
    damping are given as positive magnitudes (``-X_udot``, ``-X_u``, ``-X_u|u|``, ...).
    """

    mass: float = 13.5
    volume: float = 0.0134
    inertia: tuple = (0.26, 0.23, 0.37)
    centre_of_gravity: tuple = (0.0, 0.0, 0.0)
    centre_of_buoyancy: tuple = (0.0, 0.0, -0.01)
    added_mass: tuple = (6.36, 7.12, 18.68, 0.189, 0.135, 0.222)
    linear_damping: tuple = (13.7, 0.0, 33.0, 0.0, 0.8, 0.0)
    quadratic_damping: tuple = (141.0, 217.0, 190.0, 1.19, 0.47, 1.5)
    water_density: float = SEAWATER_DENSITY
    thrust_time_constant: float = THRUST_TIME_CONSTANT
    allocation: np.ndarray = field(default_factory=allocation_matrix, compare=False, repr=False)

    @property
    def weight(self) -> float:
        """W = m g, N."""
        return self.mass * GRAVITY

    @property
    def buoyancy(self) -> float:
        """B = rho g V, N."""
        return self.water_density * GRAVITY * self.volume

    def mass_matrix(self) -> np.ndarray:
        """M = M_RB + M_A (6, 6) (diagonal added mass, Fossen 2021 eq. 6.23; CG at the origin of b)."""
        rigid = np.diag([self.mass] * 3 + list(self.inertia)).astype(np.float64)
        xg = np.asarray(self.centre_of_gravity, dtype=np.float64)
        skew = np.array([[0, -xg[2], xg[1]], [xg[2], 0, -xg[0]], [-xg[1], xg[0], 0]])
        rigid[:3, 3:] = -self.mass * skew
        rigid[3:, :3] = self.mass * skew
        return rigid + np.diag(self.added_mass)

    def model(self) -> Model:
        """The arrays the compiled dynamics take."""
        return Model(
            mass=float(self.mass),
            inertia=np.asarray(self.inertia, dtype=np.float64),
            r_g=np.asarray(self.centre_of_gravity, dtype=np.float64),
            r_b=np.asarray(self.centre_of_buoyancy, dtype=np.float64),
            added=np.asarray(self.added_mass, dtype=np.float64),
            linear=np.asarray(self.linear_damping, dtype=np.float64),
            quadratic=np.asarray(self.quadratic_damping, dtype=np.float64),
            weight=float(self.weight),
            buoyancy=float(self.buoyancy),
            inverse_mass=np.linalg.inv(self.mass_matrix()),
            allocation=np.ascontiguousarray(self.allocation, dtype=np.float64),
            thrust_tau=float(self.thrust_time_constant),
        )


class Model(NamedTuple):
    """The vehicle model as the compiled kernels take it (see :class:`VehicleParams`)."""

    mass: float
    inertia: np.ndarray
    r_g: np.ndarray
    r_b: np.ndarray
    added: np.ndarray
    linear: np.ndarray
    quadratic: np.ndarray
    weight: float
    buoyancy: float
    inverse_mass: np.ndarray
    allocation: np.ndarray
    thrust_tau: float


BLUEROV2_HEAVY = VehicleParams()


@njit(cache=True)
def _cross(a, b):
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


@njit(cache=True)
def coriolis_rigid(model, nu):
    """C_RB(nu) nu (6,) for a body whose CG is at ``model.r_g`` (Fossen 2021, eq. 3.56)."""
    v, w = nu[:3], nu[3:]
    m = model.mass
    inertia_w = model.inertia * w
    wr = _cross(w, model.r_g)
    out = np.empty(6)
    out[:3] = m * (_cross(w, v) + _cross(w, wr))
    out[3:] = m * _cross(model.r_g, _cross(w, v)) + _cross(w, inertia_w)
    return out


@njit(cache=True)
def coriolis_added(model, nu_r):
    """C_A(nu_r) nu_r (6,) for diagonal added mass (Fossen 2021, eq. 6.43)."""
    a = model.added * nu_r
    out = np.empty(6)
    out[:3] = _cross(nu_r[3:], a[:3])
    out[3:] = _cross(nu_r[:3], a[:3]) + _cross(nu_r[3:], a[3:])
    return out


@njit(cache=True)
def restoring(model, roll, pitch):
    """g(eta) (6,): weight at the CG and buoyancy at the CB (Fossen 2021, eq. 4.6)."""
    sr, cr, sp, cp = np.sin(roll), np.cos(roll), np.sin(pitch), np.cos(pitch)
    W, B = model.weight, model.buoyancy
    xg, yg, zg = model.r_g
    xb, yb, zb = model.r_b
    out = np.empty(6)
    out[0] = (W - B) * sp
    out[1] = -(W - B) * cp * sr
    out[2] = -(W - B) * cp * cr
    out[3] = -(yg * W - yb * B) * cp * cr + (zg * W - zb * B) * cp * sr
    out[4] = (zg * W - zb * B) * sp + (xg * W - xb * B) * cp * cr
    out[5] = -(xg * W - xb * B) * cp * sr - (yg * W - yb * B) * sp
    return out


@njit(cache=True)
def derivative(model, x, command, external, current, current_rate, damping_on):
    """dx/dt (20,) at state ``x`` (20,), thruster commands (8,) N, an external body wrench (6,), NED current and its
    rate (3,) m/s, m/s^2.

    ``damping_on`` 0 switches damping off (for the energy check).
    """
    roll, pitch, yaw = x[ATTITUDE]
    nu = x[TWIST]
    thrust = x[THRUST]
    R = rotation(roll, pitch, yaw)
    Rt = np.ascontiguousarray(R.T)
    w = nu[3:]
    c_body = Rt @ np.ascontiguousarray(current)
    nu_c = np.zeros(6)
    nu_c[:3] = c_body
    nu_r = nu - nu_c
    # d/dt of the current seen in the body frame: R^T c' - w x (R^T c).
    current_accel = np.zeros(6)
    current_accel[:3] = Rt @ np.ascontiguousarray(current_rate) - _cross(w, c_body)
    damping = (model.linear + model.quadratic * np.abs(nu_r)) * nu_r * damping_on
    tau = model.allocation @ thrust + external
    rhs = (tau - coriolis_rigid(model, nu) - coriolis_added(model, nu_r) - damping - restoring(model, roll, pitch)
           + model.added * current_accel)
    out = np.empty(STATE_SIZE)
    out[POSITION] = R @ nu[:3]
    out[ATTITUDE] = euler_rates(roll, pitch) @ w
    out[TWIST] = model.inverse_mass @ rhs
    out[THRUST] = (command - thrust) / model.thrust_tau
    return out


@njit(cache=True)
def rk4(model, x, command, external, current, current_rate, dt, steps, damping_on):
    """``steps`` classical Runge-Kutta steps of ``dt`` s with commands and current held; the new state (20,)."""
    for _ in range(steps):
        k1 = derivative(model, x, command, external, current, current_rate, damping_on)
        k2 = derivative(model, x + 0.5 * dt * k1, command, external, current, current_rate, damping_on)
        k3 = derivative(model, x + 0.5 * dt * k2, command, external, current, current_rate, damping_on)
        k4 = derivative(model, x + dt * k3, command, external, current, current_rate, damping_on)
        x = x + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        current = current + dt * current_rate
    return x




HOLD_HEADINGS = 360
"""Headings (every degree) at which :func:`holdable_current` asks the thrusters to hold station."""


@njit(cache=True)
def _held(model, inverse, direction, speed, yaws, gravity, forward_limit, reverse_limit):
    """Whether the thrusters hold station, level, in a current ``speed * direction`` (NED) at every heading in ``yaws``."""
    for yaw in yaws:
        nu_r = np.zeros(6)
        nu_r[:3] = -speed * (rotation(0.0, 0.0, yaw).T @ direction)
        tau = coriolis_added(model, nu_r) + (model.linear + model.quadratic * np.abs(nu_r)) * nu_r + gravity
        thrust, _ = allocate(inverse, tau, forward_limit, reverse_limit)
        if np.max(np.abs(model.allocation @ thrust - tau)) > 1e-6 * (1.0 + np.max(np.abs(tau))):
            return False
    return True


def holdable_current(direction: np.ndarray, params: VehicleParams = BLUEROV2_HEAVY, volts: float = NOMINAL_VOLTS) -> float:
    """m/s: the strongest steady current along NED ``direction`` (3,) the vehicle holds station against, level, at
    every heading (the mission sets the heading for the camera, not for the current), on thrusters supplied at
    ``volts`` (default: the pack's nominal voltage).

    Station keeping in a current ``c`` needs ``tau = C_A(nu_r) nu_r + D(nu_r) nu_r + g(0)`` with ``nu_r = -R^T c``
    (the model's equation with ``nu = 0``); the speed is where the allocation first saturates, by bisection.
    """
    model = params.model()
    inverse = allocation_inverse(params.allocation)
    direction = np.asarray(direction, dtype=np.float64)
    direction = direction / np.linalg.norm(direction)
    yaws = np.linspace(0.0, 2 * np.pi, HOLD_HEADINGS, endpoint=False)
    arguments = (yaws, restoring(model, 0.0, 0.0), *thrust_limits(volts))

    def held(speed: float) -> bool:
        return bool(_held(model, inverse, direction, speed, *arguments))

    low, high = 0.0, 1.0
    while held(high):  # no cap: grow the bracket until it fails
        low, high = high, 2.0 * high
    for _ in range(40):
        middle = 0.5 * (low + high)
        low, high = (middle, high) if held(middle) else (low, middle)
    return low
