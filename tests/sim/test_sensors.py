"""Sensor statistics over long seeded runs match the datasheet figures the models cite."""

import numpy as np
import pytest

from pierguard.sim.sensors import (
    ACCEL_NOISE_DENSITY,
    ATMOSPHERE,
    FROZEN,
    GYRO_NOISE_DENSITY,
    HEADING_NOISE,
    NAN,
    PRESSURE_NOISE,
    Sensors,
    specific_force,
)
from pierguard.sim.vehicle import GRAVITY, SEAWATER_DENSITY

RATE = 50.0
N = 20000


def readings(seed: int, depth: float = 3.0, faults=None):
    sensors = Sensors(RATE, np.random.default_rng(seed))
    sensors.faults.update(faults or {})
    truth = specific_force(np.zeros(3), np.zeros(3), np.zeros(3), np.eye(3))
    rates = np.array([0.01, -0.02, 0.03])
    rows = [sensors.sample(k / RATE, truth, rates, depth, 0.5) for k in range(N)]
    return truth, rates, rows


def test_level_and_still_the_accelerometer_reads_minus_g_on_z():
    np.testing.assert_allclose(specific_force(np.zeros(3), np.zeros(3), np.zeros(3), np.eye(3)), [0, 0, -GRAVITY])


def test_noise_matches_the_datasheet_densities_and_bias_stays_small():
    truth, rates, rows = readings(0)
    accel = np.array([r.accel for r in rows])
    gyro = np.array([r.gyro for r in rows])
    # First differences cancel the slowly walking bias: their deviation is sqrt(2) times the white noise.
    for values, density in ((accel, ACCEL_NOISE_DENSITY), (gyro, GYRO_NOISE_DENSITY)):
        white = np.std(np.diff(values, axis=0), axis=0) / np.sqrt(2)
        np.testing.assert_allclose(white, density * np.sqrt(RATE), rtol=0.03)
    np.testing.assert_allclose(accel.mean(axis=0), truth, atol=5e-3 * GRAVITY)
    np.testing.assert_allclose(gyro.mean(axis=0), rates, atol=np.deg2rad(0.1))
    pressure = np.array([r.pressure for r in rows])
    expected = ATMOSPHERE + SEAWATER_DENSITY * GRAVITY * 3.0 / 100
    assert pressure.mean() == pytest.approx(expected, abs=0.01)
    assert pressure.std() == pytest.approx(PRESSURE_NOISE, rel=0.03)
    assert np.mean([r.depth for r in rows]) == pytest.approx(3.0, abs=1e-4)
    assert np.std([r.heading for r in rows]) == pytest.approx(HEADING_NOISE, rel=0.03)


def test_the_same_seed_gives_the_same_readings_and_another_does_not():
    a, b, c = (np.array([r.accel for r in readings(s)[2][:100]]) for s in (4, 4, 5))
    np.testing.assert_array_equal(a, b)
    assert not np.allclose(a, c)


def test_faults_freeze_or_blank_the_imu_from_their_start():
    _, _, rows = readings(1, faults={"imu": (FROZEN, 10.0)})
    start = int(10.0 * RATE)
    assert all(np.array_equal(rows[k].accel, rows[start - 1].accel) for k in range(start, start + 50))
    assert not np.array_equal(rows[start - 1].accel, rows[start - 2].accel)
    _, _, rows = readings(1, faults={"imu": (NAN, 1.0)})
    assert np.all(np.isfinite(rows[49].gyro)) and np.all(np.isnan(rows[50].gyro))
