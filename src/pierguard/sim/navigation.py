"""The vehicle's own estimate of where it is: an attitude filter and a Kalman filter over IMU, Bar30, DVL and USBL.

Attitude: a complementary filter (Mahony et al., "Nonlinear complementary filters on
the special orthogonal group", IEEE TAC 53(5), 2008, in its Euler-angle form): the
gyroscope integrated, roll and pitch pulled towards the accelerometer's gravity
direction with time constant :data:`TILT_TIME`, heading towards the compass with
:data:`HEADING_TIME`.

Position: an error-state Kalman filter of the navigation state ``s = [p (3), v (3),
b (3)]`` (NED position and velocity, accelerometer bias; Groves, *Principles of GNSS,
Inertial, and Multisensor Integrated Navigation Systems*, 2nd ed., 2013, Ch. 14):
propagated with the IMU's specific force turned into NED by the attitude estimate,
``v' = R (f - b) + g``; corrected by the Bar30 depth, the DVL's body velocity (``R^T v``)
when it has bottom lock, and USBL fixes, which arrive :attr:`UsblSpec.latency` s late
and are compared with the estimate of that moment (kept in a short history).

ArduSub's AUTO mode needs a horizontal position: without a DVL or a USBL nothing
bounds it, and the firmware refuses the mode (its ``position_ok`` check), so the
simulator refuses such a vehicle too.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numba import njit

from pierguard.errors import PierGuardError
from pierguard.sim.aiding import Dvl, DvlSpec, Usbl, UsblSpec, dvl_spec, usbl_spec
from pierguard.sim.frames import enu_to_ned, euler_rates, ned_to_enu, rotation
from pierguard.sim.sensors import ACCEL_NOISE_DENSITY, BIAS_WALK, PRESSURE_RANGE, Reading
from pierguard.sim.vehicle import ATTITUDE, GRAVITY, POSITION, RATES, VELOCITY

MODES = ("ekf", "ideal")
"""``--navigation``: the estimator (default) or the true state (the controller knows where it is)."""
TILT_TIME = 5.0
"""s: the complementary filter's time constant towards the accelerometer's tilt."""
HEADING_TIME = 2.0
"""s: its time constant towards the compass."""
DEPTH_NOISE = 0.02
"""m: Bar30 depth noise as fused (its 0.2 mbar resolution plus waves and density, assumed)."""
DEPTH_PERIOD = 0.1
"""s: depth fusion period (10 Hz)."""
ATTITUDE_ACCEL_NOISE = 0.03
"""m/s^2: process noise for the horizontal acceleration an attitude error of about 0.2 degrees makes."""
ACCELERATION_WINDOW = 0.5
"""s: time constant of the vehicle's acceleration estimate (the filter's velocity, differenced and smoothed), taken
out of the accelerometer's tilt."""
GATE_1, GATE_3 = 10.83, 16.27
"""The chi-square test's 99.9 % points for one and three degrees of freedom: a measurement whose innovation lies
beyond is rejected (a sensor fault, a false lock), not fused."""
REJECTIONS = {"depth": 10, "dvl": 10, "usbl": 5}
"""Measurements of each sensor rejected in a row before the gate opens to the next one."""
FROZEN_REPEATS = 4
"""An IMU repeating its reading exactly this many times has failed (real noise never repeats)."""
HISTORY = 5.0
"""s of past position estimates kept to fuse late USBL fixes."""


@dataclass(frozen=True)
class Navigation:
    """How the vehicle navigates: ``mode`` (:data:`MODES`), its DVL and USBL (None: not fitted)."""

    mode: str = "ekf"
    dvl: DvlSpec | None = None
    usbl: UsblSpec | None = None

    @classmethod
    def of(cls, mode: str = "ekf", dvl: str | None = "a50", usbl: str | None = None) -> Navigation:
        """A navigation from the CLI's names (``none`` for no sensor), checked."""
        if mode not in MODES:
            raise PierGuardError(f"--navigation {mode!r}: choose one of {', '.join(MODES)}")
        nav = cls(mode, dvl_spec(dvl), usbl_spec(usbl))
        if mode == "ekf" and nav.dvl is None and nav.usbl is None:
            raise PierGuardError("--navigation ekf needs a position source: fit a DVL (--dvl a50) or a USBL "
                                 "(--usbl ugps); ArduSub refuses AUTO without a position estimate")
        return nav

    def to_dict(self) -> dict:
        return {"navigation": self.mode, "dvl": self.dvl.name if self.dvl else None,
                "usbl": self.usbl.name if self.usbl else None}


IDEAL = Navigation("ideal")


class AttitudeFilter(NamedTuple):
    """What the attitude filter holds between samples (each updated in place by :func:`propagate`)."""

    attitude: np.ndarray
    """Euler angles (3,) rad."""
    rates: np.ndarray
    """Body rates (3,) rad/s, as the gyroscope last read them."""
    acceleration: np.ndarray
    """The vehicle's NED acceleration (3,) m/s^2, estimated from the filter's velocity."""
    last_velocity: np.ndarray
    """The filter's NED velocity (3,) a sample ago, with its corrections."""


class ProcessNoise(NamedTuple):
    """The prediction's step and process noise."""

    dt: float
    """s between IMU samples."""
    q_velocity: float
    """(m/s^2)^2 s: velocity random walk."""
    q_bias: float
    """(m/s^2)^2 / s: accelerometer bias walk."""


NOISE_DTYPE = np.dtype([(name, np.float64) for name in ProcessNoise._fields])
"""A :class:`ProcessNoise` as the compiled prediction takes it: a record array (1,) (an array argument is typed
faster than a tuple)."""


@njit(cache=True)
def ekf_predict(s, P, accel_ned, R, noise):
    """Propagate ``s`` (9,) and ``P`` (9, 9) by the step of ``noise`` (a :data:`NOISE_DTYPE` record array (1,)) with
    the bias-corrected NED acceleration ``accel_ned`` (3,)."""
    dt, q_velocity, q_bias = noise[0].dt, noise[0].q_velocity, noise[0].q_bias
    F = np.eye(9)
    for i in range(3):
        F[i, 3 + i] = dt
    F[3:6, 6:9] = -R * dt
    s = s.copy()
    s[0:3] += s[3:6] * dt + 0.5 * accel_ned * dt * dt
    s[3:6] += accel_ned * dt
    P = F @ P @ F.T
    for i in range(3):
        P[3 + i, 3 + i] += q_velocity * dt
        P[6 + i, 6 + i] += q_bias * dt
    return s, P


@njit(cache=True)
def ekf_update(s, P, innovation, H, noise, gate=np.inf):
    """The Kalman update for an ``innovation`` (m,) of a measurement ``H`` (m, 9) with noise variances (m,)
    (Joseph form); the new state, covariance and the innovation's normalised square. A measurement whose normalised
    square exceeds ``gate`` is rejected: state and covariance come back unchanged."""
    S = H @ P @ H.T + np.diag(noise)
    nis = float(innovation @ np.linalg.solve(S, innovation))
    if nis > gate:
        return s, P, nis
    gain = P @ H.T @ np.linalg.inv(S)
    s = s + gain @ innovation
    A = np.eye(9) - gain @ H
    P = A @ P @ A.T + gain @ np.diag(noise) @ gain.T
    return s, P, nis


@njit(cache=True)
def propagate(filt, s, P, accel, gyro, heading, noise):
    """One IMU sample (specific force, rates (3,), heading) through the attitude filter ``filt``
    (:class:`AttitudeFilter`, updated in place) and :func:`ekf_predict`; the new state (9,) and covariance (9, 9)."""
    attitude, rates, acceleration, last_velocity = filt
    dt = noise[0].dt
    acceleration += ((s[3:6] - last_velocity) / dt - acceleration) * (dt / ACCELERATION_WINDOW)
    last_velocity[:] = s[3:6]
    ok = np.all(np.isfinite(accel)) and np.all(np.isfinite(gyro))
    if ok:
        roll, pitch, yaw = attitude[0], attitude[1], attitude[2]
        attitude += euler_rates(roll, pitch) @ gyro * dt
        # gravity's direction: the specific force less the vehicle's own acceleration (from the filter's velocity);
        # not less the bias estimate, which would take up a tilt error as a bias and hold it
        f = accel - rotation(roll, pitch, yaw).T @ acceleration
        attitude[0] += (np.arctan2(-f[1], -f[2]) - attitude[0]) * (dt / TILT_TIME)
        attitude[1] += (np.arctan2(f[0], np.sqrt(f[1] * f[1] + f[2] * f[2])) - attitude[1]) * (dt / TILT_TIME)
        rates[:] = gyro
    else:
        rates[:] = 0.0
    if np.isfinite(heading):
        error = (heading - attitude[2] + np.pi) % (2 * np.pi) - np.pi
        attitude[2] += error * (dt / HEADING_TIME)
    attitude[2] = (attitude[2] + np.pi) % (2 * np.pi) - np.pi
    R = rotation(attitude[0], attitude[1], attitude[2])
    a = np.zeros(3)
    if ok:
        a = R @ (accel - s[6:9])
        a[2] += GRAVITY
    return ekf_predict(s, P, a, R, noise)


class Estimator:
    """The navigation filter, started at the true state ``x`` (20,) (the vehicle is launched at a known point)."""

    def __init__(self, x: np.ndarray, surface_z: float, rate: float) -> None:
        self.surface_z = float(surface_z)
        self.dt = 1.0 / rate
        self.attitude = np.array(x[ATTITUDE], dtype=np.float64)
        self.rates = np.zeros(3)
        R = rotation(*self.attitude)
        self.s = np.zeros(9)
        self.s[0:3] = x[POSITION]
        self.s[3:6] = R @ x[VELOCITY]
        self.P = np.diag([0.01] * 3 + [1e-4] * 3 + [1e-4] * 3)
        self.q_velocity = ACCEL_NOISE_DENSITY**2 + ATTITUDE_ACCEL_NOISE**2
        self.q_bias = (BIAS_WALK[0] ** 2) / 100.0
        self.history: deque[tuple[float, np.ndarray]] = deque(maxlen=int(HISTORY * rate) + 1)
        self.next_depth = 0.0
        self.healthy = True
        self.repeats = 0
        self.previous: tuple | None = None
        self.dvl_period = 0.2
        self.rejected = dict.fromkeys(REJECTIONS, 0)
        self.acceleration = np.zeros(3)
        self.last_velocity = self.s[3:6].copy()
        self.filter = AttitudeFilter(self.attitude, self.rates, self.acceleration, self.last_velocity)  # shared arrays
        self.noise = np.array([ProcessNoise(self.dt, self.q_velocity, self.q_bias)], dtype=NOISE_DTYPE)

    def predict(self, t: float, reading: Reading) -> None:
        """One IMU sample: attitude filter and state propagation (a non-finite IMU leaves both coasting)."""
        accel = np.asarray(reading.accel, dtype=np.float64)
        gyro = np.asarray(reading.gyro, dtype=np.float64)
        sample = (*accel, *gyro)
        self.repeats = self.repeats + 1 if sample == self.previous else 0
        self.previous = sample
        self.healthy = bool(np.all(np.isfinite(accel)) and np.all(np.isfinite(gyro))) and self.repeats < FROZEN_REPEATS
        if not self.healthy:  # a failed IMU is not integrated: the estimate coasts on its aiding
            accel, gyro = np.full(3, np.nan), np.full(3, np.nan)
        self.s, self.P = propagate(self.filter, self.s, self.P, accel, gyro, float(reading.heading), self.noise)
        self.history.append((t + self.dt, self.s[0:3].copy()))  # the state propagated to the next sample
        in_range = PRESSURE_RANGE[0] < reading.pressure < PRESSURE_RANGE[1]  # a reading at its limit is no depth
        if np.isfinite(reading.depth) and in_range and t + 1e-9 >= self.next_depth:
            self.next_depth = t + DEPTH_PERIOD
            H = np.zeros((1, 9))
            H[0, 2] = 1.0
            innovation = np.array([reading.depth - self.surface_z - self.s[2]])
            self._fuse("depth", innovation, H, np.array([DEPTH_NOISE**2]), GATE_1)

    def _fuse(self, sensor: str, innovation: np.ndarray, H: np.ndarray, noise: np.ndarray, gate: float) -> None:
        """Fuse one measurement through its gate; after :data:`REJECTIONS` in a row the gate opens (the estimate,
        not the sensor, has gone astray: refusing the sensor for good would lock the filter out)."""
        if self.rejected[sensor] >= REJECTIONS[sensor]:
            gate = np.inf
        before = self.s
        self.s, self.P, _ = ekf_update(self.s, self.P, innovation, H, noise, gate)
        self.rejected[sensor] = self.rejected[sensor] + 1 if self.s is before else 0

    def fuse_dvl(self, velocity_body: np.ndarray, noise: float, scale_sigma: float = 0.0) -> None:
        """A DVL velocity (3,) in the body frame, its per-ping noise (m/s) and scale error (1-sigma share).

        The scale error is the same all run; fused as white noise it would let the filter believe too well in the
        position it integrates, so the position's variance also grows by that share of the distance flown."""
        R = rotation(*self.attitude)
        H = np.zeros((3, 9))
        H[:, 3:6] = R.T
        innovation = np.asarray(velocity_body) - R.T @ self.s[3:6]
        variance = np.full(3, noise**2 + (scale_sigma * float(np.linalg.norm(velocity_body))) ** 2)
        self._fuse("dvl", innovation, H, variance, GATE_3)
        step = scale_sigma * float(np.linalg.norm(velocity_body)) * self.dvl_period
        self.P[0:3, 0:3] += np.eye(3) * step * step

    def fuse_fix(self, taken: float, fix_map: np.ndarray, sigma: float) -> None:
        """A USBL fix (map metres) of the position at time ``taken``: compared with the estimate of then."""
        then = next((p for when, p in reversed(self.history) if when <= taken + 1e-9), self.s[0:3])
        H = np.zeros((3, 9))
        H[:, 0:3] = np.eye(3)
        innovation = enu_to_ned(np.asarray(fix_map)) - then
        self._fuse("usbl", innovation, H, np.full(3, sigma**2), GATE_3)

    def state(self, x: np.ndarray) -> np.ndarray:
        """The state (20,) the controller sees: the estimate in the true state's layout (thrusts: as commanded)."""
        est = x.copy()
        est[POSITION] = self.s[0:3]
        est[ATTITUDE] = self.attitude
        est[VELOCITY] = rotation(*self.attitude).T @ self.s[3:6]
        est[RATES] = self.rates
        return est

    @property
    def position_map(self) -> np.ndarray:
        return ned_to_enu(self.s[0:3])

    @property
    def horizontal_sigma(self) -> float:
        """m: 1-sigma horizontal position uncertainty."""
        return float(np.sqrt(max(self.P[0, 0], self.P[1, 1])))


class NavigationSystem:
    """The sensors and the filter a navigation fits, stepped once per control period."""

    def __init__(self, nav: Navigation, grid, x: np.ndarray, topside: np.ndarray, rate: float,
                 rng: np.random.Generator) -> None:
        self.nav = nav
        self.estimator = Estimator(x, grid.surface_z, rate) if nav.mode == "ekf" else None
        self.dvl = Dvl(nav.dvl, grid, rng) if nav.dvl is not None and self.estimator is not None else None
        self.usbl = Usbl(nav.usbl, grid, topside, rng) if nav.usbl is not None and self.estimator is not None else None

    def step(self, t: float, x: np.ndarray, R: np.ndarray, reading: Reading) -> np.ndarray:
        """The state (20,) the controller and monitor see at ``t`` for the true state ``x`` (20,)."""
        estimator = self.estimator
        if estimator is None:
            return x
        estimator.predict(t, reading)
        if self.dvl is not None and (v := self.dvl.sample(t, ned_to_enu(x[POSITION]), R, x[VELOCITY])) is not None:
            estimator.dvl_period = 1.0 / self.dvl.spec.rate(self.dvl.altitude)
            estimator.fuse_dvl(v, self.dvl.spec.noise, self.dvl.spec.scale_sigma)
        if self.usbl is not None and (fix := self.usbl.sample(t, ned_to_enu(x[POSITION]))) is not None:
            estimator.fuse_fix(fix[0], fix[1], self.usbl.sigma(fix[1]))
        return estimator.state(x)

    def figures(self) -> dict:
        """JSON-ready counts of the aiding sensors."""
        out = {}
        if self.dvl is not None:
            out["dvl_pings"], out["dvl_lock_lost_share"] = self.dvl.pings, round(self.dvl.lost / max(self.dvl.pings, 1), 4)
        if self.usbl is not None:
            out["usbl_fixes"], out["usbl_shadowed"] = self.usbl.fixes, self.usbl.shadowed
        return out
