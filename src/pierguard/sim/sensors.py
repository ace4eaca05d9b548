"""Seeded sensor models: IMU, pressure (depth) and magnetic heading, with injectable faults.

Figures, from the datasheets of the sensors on a BlueROV2 with Blue Robotics' Navigator
flight controller and a Bar30 depth sensor:

- IMU, TDK InvenSense ICM-20602 (datasheet DS-000176): accelerometer noise density
  100 ug/sqrt(Hz), range +-16 g; gyroscope noise density 0.004 dps/sqrt(Hz), range
  +-2000 dps. The datasheet gives no bias instability; the bias here is a random walk
  whose 1-sigma drift after 100 s is ``BIAS_WALK`` (an assumption, typical of consumer MEMS).
- Pressure, TE Connectivity MS5837-30BA (the Bar30): RMS resolution 0.2 mbar at
  OSR 8192, range 0-30 bar.
- Magnetometer, MEMSIC MMC5983MA: RMS noise 0.4 mG; as heading noise over an assumed
  horizontal field of 350 mG. Hard- and soft-iron errors near steel piles are not modelled.

White noise of density ``N`` sampled at ``fs`` has standard deviation ``N sqrt(fs)``
(the discrete-time convention of Kalibr's IMU noise model).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numba import njit

from pierguard.sim.vehicle import GRAVITY, SEAWATER_DENSITY

MICRO_G = 1e-6 * GRAVITY
ACCEL_NOISE_DENSITY = 100 * MICRO_G
"""m/s^2/sqrt(Hz), ICM-20602."""
GYRO_NOISE_DENSITY = np.deg2rad(0.004)
"""rad/s/sqrt(Hz), ICM-20602."""
ACCEL_RANGE = 16 * GRAVITY
GYRO_RANGE = np.deg2rad(2000.0)
BIAS_WALK = (0.5e-3 * GRAVITY, np.deg2rad(0.01))
"""(accelerometer m/s^2, gyroscope rad/s): assumed 1-sigma bias drift over 100 s."""
PRESSURE_NOISE = 0.2
"""mbar RMS, MS5837-30BA at OSR 8192."""
PRESSURE_RANGE = (0.0, 30000.0)
"""mbar, MS5837-30BA."""
ATMOSPHERE = 1013.25
"""mbar at the water surface."""
HEADING_NOISE = 0.4 / 350.0
"""rad: MMC5983MA RMS noise (0.4 mG) over a 350 mG horizontal field."""
FROZEN = "frozen"
NAN = "nan"
OUT_OF_RANGE = "range"


IMU_FIELDS = (("accel", ("xacc", "yacc", "zacc")), ("gyro", ("xgyro", "ygyro", "zgyro")), ("pressure", ("pressure_mbar",)),
              ("depth", ("depth_m",)), ("heading", ("heading_rad",)))
"""A reading's parts in order, each with its components' names (the columns of a run's ``imu.csv``)."""
IMU_DTYPE = np.dtype([(name, np.float64, (len(parts),)) if len(parts) > 1 else (name, np.float64)
                      for name, parts in IMU_FIELDS])
"""One reading as a record: specific force m/s^2, angular rate rad/s, pressure mbar, depth m, heading rad."""


@dataclass
class Reading:
    """One sample: specific force (3,) m/s^2 and angular rate (3,) rad/s in the body frame, pressure, depth, heading."""

    accel: np.ndarray
    gyro: np.ndarray
    pressure: float
    depth: float
    heading: float

    def record(self) -> tuple:
        """The reading as a row of an :data:`IMU_DTYPE` array."""
        return self.accel, self.gyro, self.pressure, self.depth, self.heading


class Sensors:
    """The vehicle's sensors at ``rate`` Hz, drawing noise from ``rng``.

    ``faults`` maps a sensor (``"imu"`` or ``"depth"``) to ``(kind, start_time)``; kinds are
    :data:`FROZEN` (the last reading repeats), :data:`NAN` and :data:`OUT_OF_RANGE`.
    """

    def __init__(self, rate: float, rng: np.random.Generator, water_density: float = SEAWATER_DENSITY) -> None:
        self.rate = float(rate)
        self.rng = rng
        self.density = water_density
        self.accel_std = ACCEL_NOISE_DENSITY * np.sqrt(self.rate)
        self.gyro_std = GYRO_NOISE_DENSITY * np.sqrt(self.rate)
        walk = np.sqrt(1.0 / (100.0 * self.rate))
        self.bias_step = (BIAS_WALK[0] * walk, BIAS_WALK[1] * walk)
        self.accel_bias = np.zeros(3)
        self.gyro_bias = np.zeros(3)
        self.faults: dict[str, tuple[str, float]] = {}
        self.last: Reading | None = None
        self.noise = np.empty((0, NOISE_WIDTH))
        self.row = 0
        self.scales = np.array([NoiseScales(self.bias_step[0], self.bias_step[1], self.accel_std, self.gyro_std,
                                            PRESSURE_NOISE, HEADING_NOISE, self.density)], dtype=NOISE_DTYPE)

    def sample(self, t: float, specific_force: np.ndarray, angular_rate: np.ndarray, depth: float,
               heading: float) -> Reading:
        """A reading at time ``t`` of the true specific force, body rates, depth (m) and heading (rad)."""
        if self.row >= len(self.noise):  # the noise is drawn in blocks: one call to the generator per block
            self.noise, self.row = self.rng.standard_normal((NOISE_BLOCK, NOISE_WIDTH)), 0
        out = read_sensors(np.asarray(specific_force, dtype=np.float64), np.asarray(angular_rate, dtype=np.float64),
                           float(depth), float(heading), self.accel_bias, self.gyro_bias, self.noise[self.row],
                           self.scales)
        self.row += 1
        reading = Reading(out[0:3], out[3:6], float(out[6]), float(out[7]), float(out[8]))
        if self.faults:
            reading = self._faulted(t, reading)
        self.last = reading
        return reading

    def depth_of(self, pressure: float) -> float:
        """Depth, m, of an absolute pressure in mbar."""
        return (pressure - ATMOSPHERE) * 100.0 / (self.density * GRAVITY)

    def _faulted(self, t: float, reading: Reading) -> Reading:
        last = self.last
        kind, start = self.faults.get("imu", ("", np.inf))
        if t >= start:
            if kind == NAN:
                reading.accel, reading.gyro = np.full(3, np.nan), np.full(3, np.nan)
            elif kind == FROZEN and last is not None:
                reading.accel, reading.gyro = last.accel.copy(), last.gyro.copy()
        kind, start = self.faults.get("depth", ("", np.inf))
        if t >= start:
            if kind == OUT_OF_RANGE:
                reading.pressure = PRESSURE_RANGE[1] + 1.0
                reading.depth = self.depth_of(reading.pressure)
            elif kind == FROZEN and last is not None:
                reading.pressure, reading.depth = last.pressure, last.depth
        return reading


class NoiseScales(NamedTuple):
    """What one standard normal of each kind is worth (see :class:`Sensors`), and the water's density."""

    accel_walk: float
    """m/s^2: the accelerometer bias's step per sample."""
    gyro_walk: float
    """rad/s: the gyroscope bias's step per sample."""
    accel_std: float
    """m/s^2: the accelerometer's white noise per sample."""
    gyro_std: float
    """rad/s: the gyroscope's white noise per sample."""
    pressure_std: float
    """mbar."""
    heading_std: float
    """rad."""
    density: float
    """kg/m^3: the water's, for the pressure at depth."""


NOISE_DTYPE = np.dtype([(name, np.float64) for name in NoiseScales._fields])
"""A :class:`NoiseScales` as the compiled reading takes it: a record array (1,) (an array argument is typed faster
than a tuple)."""


NOISE_BLOCK = 4096
NOISE_WIDTH = 14
"""Standard normals per sample: accelerometer and gyroscope bias steps (3 + 3), their white noise (3 + 3),
pressure (1) and heading (1)."""


@njit(cache=True)
def read_sensors(force, rate, depth, heading, accel_bias, gyro_bias, noise, scales):
    """A clean reading (9,) in the order of :data:`IMU_FIELDS`: specific force (3), rates (3), pressure mbar, depth m,
    heading rad; the biases (3,) walk in place. ``noise`` (14,) standard normals (see :data:`NOISE_WIDTH`),
    ``scales`` a :data:`NOISE_DTYPE` record array (1,)."""
    scale = scales[0]
    out = np.empty(9)
    for i in range(3):
        accel_bias[i] += scale.accel_walk * noise[i]
        gyro_bias[i] += scale.gyro_walk * noise[3 + i]
        out[i] = min(max(force[i] + accel_bias[i] + scale.accel_std * noise[6 + i], -ACCEL_RANGE), ACCEL_RANGE)
        out[3 + i] = min(max(rate[i] + gyro_bias[i] + scale.gyro_std * noise[9 + i], -GYRO_RANGE), GYRO_RANGE)
    pressure = ATMOSPHERE + scale.density * GRAVITY * depth / 100.0 + scale.pressure_std * noise[12]
    pressure = min(max(pressure, PRESSURE_RANGE[0]), PRESSURE_RANGE[1])
    out[6] = pressure
    out[7] = (pressure - ATMOSPHERE) * 100.0 / (scale.density * GRAVITY)
    out[8] = (heading + scale.heading_std * noise[13] + np.pi) % (2 * np.pi) - np.pi
    return out


@njit(cache=True)
def specific_force(acceleration_body, velocity_body, rates_body, rotation_body_to_ned):
    """What an accelerometer at the body origin measures (3,): ``v' + w x v - R^T [0, 0, g]`` (m/s^2, body frame)."""
    w, v = rates_body, velocity_body
    out = np.empty(3)
    out[0] = acceleration_body[0] + w[1] * v[2] - w[2] * v[1] - rotation_body_to_ned[2, 0] * GRAVITY
    out[1] = acceleration_body[1] + w[2] * v[0] - w[0] * v[2] - rotation_body_to_ned[2, 1] * GRAVITY
    out[2] = acceleration_body[2] + w[0] * v[1] - w[1] * v[0] - rotation_body_to_ned[2, 2] * GRAVITY
    return out
