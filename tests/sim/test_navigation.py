"""The vehicle's navigation: the Kalman filter against a second implementation, the DVL's beams against geometry,
the USBL's shadow, and the estimate flying a route."""

import json

import numpy as np
import pytest
from sim.worlds import ROUTE, pier

from pierguard.errors import PierGuardError
from pierguard.sim import Current, Route, simulate
from pierguard.sim.aiding import BEAM_TILT, DVLS, USBLS, Dvl, Usbl, cast_beam, seabed_map
from pierguard.sim.frames import rotation
from pierguard.sim.navigation import Estimator, Navigation, ekf_update
from pierguard.sim.sensors import Reading
from pierguard.sim.vehicle import GRAVITY
from pierguard.world.grid import OccupancyGrid


def test_the_kalman_update_equals_the_textbook_form():
    rng = np.random.default_rng(4)
    A = rng.standard_normal((9, 9))
    P = A @ A.T + np.eye(9)
    s = rng.standard_normal(9)
    H = rng.standard_normal((3, 9))
    noise = np.array([0.1, 0.2, 0.3])
    innovation = rng.standard_normal(3)
    new_s, new_P, nis = ekf_update(s, P, innovation, H, noise)
    # Independent: K = P H^T S^-1, P' = (I - K H) P (the simple form equals Joseph's for the optimal gain).
    S = H @ P @ H.T + np.diag(noise)
    K = np.linalg.solve(S.T, (P @ H.T).T).T
    np.testing.assert_allclose(new_s, s + K @ innovation, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(new_P, (np.eye(9) - K @ H) @ P, rtol=1e-9, atol=1e-10)
    assert nis == pytest.approx(innovation @ np.linalg.inv(S) @ innovation, rel=1e-10)


def imu(force, rate, depth, heading, n):
    """A reading of ``force`` and ``rate`` dithered by 1e-12 (an IMU repeating itself exactly has failed)."""
    dither = 1e-12 * np.random.default_rng(n).standard_normal(6)
    return Reading(np.asarray(force) + dither[:3], np.asarray(rate) + dither[3:], 1013.25, depth, heading)


def test_a_still_vehicle_reading_a_perfect_imu_stays_where_it_is():
    x = np.zeros(20)
    x[:3] = [2.0, 3.0, -4.0]
    x[5] = 0.7
    estimator = Estimator(x, surface_z=8.0, rate=50.0)
    for n in range(500):
        estimator.predict(n * 0.02, imu([0.0, 0.0, -GRAVITY], np.zeros(3), 8.0 - 4.0, 0.7, n))
    assert estimator.healthy
    np.testing.assert_allclose(estimator.s[:6], [2.0, 3.0, -4.0, 0.0, 0.0, 0.0], atol=1e-9)
    np.testing.assert_allclose(estimator.attitude, [0.0, 0.0, 0.7], atol=1e-12)


def test_dvl_velocities_correct_a_wrong_velocity_on_a_turned_and_pitched_vehicle():
    # Constant 0.3 m/s through the body's x axis, heading 60 degrees, pitched 5 degrees: the true NED velocity is
    # R @ [0.3, 0, 0]; the filter starts believing it still, and the DVL's body velocities must bring it there.
    roll, pitch, yaw = 0.0, np.deg2rad(5.0), np.deg2rad(60.0)
    R = rotation(roll, pitch, yaw)
    x = np.zeros(20)
    x[3:6] = roll, pitch, yaw
    estimator = Estimator(x, surface_z=8.0, rate=50.0)
    force = -R.T @ np.array([0.0, 0.0, GRAVITY])  # still in attitude, no acceleration: gravity alone
    truth = R @ np.array([0.3, 0.0, 0.0])
    for n in range(1500):
        depth = 8.0 + truth[2] * n * 0.02  # the Bar30 follows the true descent
        estimator.predict(n * 0.02, imu(force, np.zeros(3), depth, yaw, n))
        if n % 10 == 0:
            estimator.fuse_dvl(np.array([0.3, 0.0, 0.0]), 0.003)
    np.testing.assert_allclose(estimator.s[3:6], truth, atol=2e-3)
    np.testing.assert_allclose(estimator.attitude, [roll, pitch, yaw], atol=1e-3)
    # the distance flown: short of the truth by what the first seconds, before the velocity converged, lost
    flown, true = np.linalg.norm(estimator.s[:2]), np.linalg.norm(truth[:2]) * 30.0
    assert true - 1.0 < flown < true


def test_the_attitude_filter_pulls_a_wrong_tilt_to_gravitys():
    x = np.zeros(20)
    estimator = Estimator(x, surface_z=8.0, rate=50.0)
    estimator.attitude[:] = [np.deg2rad(4.0), np.deg2rad(-3.0), 0.0]  # believed tilted, the vehicle level and still
    for n in range(50 * 30):  # six time constants of the tilt filter
        estimator.predict(n * 0.02, imu([0.0, 0.0, -GRAVITY], np.zeros(3), 8.0, 0.0, n))
        if n % 10 == 0:  # the DVL holds the velocity, so the tilt error cannot pass for an acceleration
            estimator.fuse_dvl(np.zeros(3), 0.003)
    assert np.max(np.abs(estimator.attitude[:2])) < np.deg2rad(4.0) * np.exp(-5.0)


def test_an_imu_repeating_itself_is_taken_as_failed_and_not_integrated():
    x = np.zeros(20)
    estimator = Estimator(x, surface_z=8.0, rate=50.0)
    tilted = Reading(np.array([1.0, 0.0, -GRAVITY]), np.zeros(3), 1013.25, 8.0, 0.0)  # a frozen, wrong reading
    for n in range(100):
        estimator.predict(n * 0.02, tilted)
    assert not estimator.healthy
    assert abs(estimator.s[3]) < 1.0 * 0.02 * 4 + 1e-9  # integrated for the first four samples only


def test_a_late_usbl_fix_is_compared_with_the_estimate_of_its_moment():
    x = np.zeros(20)
    x[6] = 0.5  # north at 0.5 m/s
    estimator = Estimator(x, surface_z=8.0, rate=50.0)
    for n in range(101):
        estimator.predict(n * 0.02, imu([0.0, 0.0, -GRAVITY], np.zeros(3), 8.0, 0.0, n))
    before = estimator.s.copy()
    # a fix taken at 1.0 s (the estimate then at y = 0.5 m north), true there: no correction is due
    estimator.fuse_fix(1.0, np.array([0.0, 0.5, -0.0]), 0.1)  # map (east, north, up)
    np.testing.assert_allclose(estimator.s[:3], before[:3], atol=1e-6)
    # the same position reported as taken now (2.0 s) would pull the estimate back by about half a metre
    estimator.fuse_fix(2.0, np.array([0.0, 0.5, 0.0]), 0.1)
    assert estimator.s[0] < before[0] - 0.1


def flat(depth_layers: int = 2, pile: bool = False) -> OccupancyGrid:
    occupancy = np.zeros((40, 40, 30), dtype=bool)
    occupancy[:, :, :depth_layers] = True
    if pile:
        occupancy[22:24, 19:21, :] = True
    return OccupancyGrid(occupancy, 0.25, np.zeros(3))


def test_a_beam_meets_a_flat_seabed_where_geometry_says():
    grid = flat()
    top, seabed = seabed_map(grid.occupancy, grid.resolution)
    assert np.all(top == 2) and np.all(seabed)
    start = np.array([5.0, 5.0, 4.0])  # 3.5 m above the seabed's top at z = 0.5
    direction = np.array([np.sin(BEAM_TILT), 0.0, -np.cos(BEAM_TILT)])
    distance, kind = cast_beam(grid.occupancy, grid.origin, grid.resolution, top, seabed, start, direction, 60.0)
    assert kind == 1
    assert 0.0 <= distance - 3.5 / np.cos(BEAM_TILT) <= 0.25 * grid.resolution + 1e-9  # marched in quarter voxels


def test_a_pile_is_clutter_and_a_pile_close_by_loses_the_lock():
    grid = flat(pile=True)
    top, seabed = seabed_map(grid.occupancy, grid.resolution)
    assert not seabed[22, 19] and seabed[10, 10]
    dvl = Dvl(DVLS["a50"], grid, np.random.default_rng(0))
    level = rotation(0.0, 0.0, 0.0)
    beside = np.array([5.75, 4.6, 4.0])  # 0.15 m south of the pile (x 5.5-6.0 m, y 4.75-5.25 m)
    hits = [cast_beam(grid.occupancy, grid.origin, grid.resolution, top, seabed, beside, d, 60.0)
            for d in dvl.beams(level)]
    assert sorted(k for _, k in hits) == [1, 1, 2, 2]  # the two northward beams meet the pile, 0.55 m along them
    assert all(d < 1.0 for d, k in hits if k == 2)
    assert dvl.sample(0.0, beside, level, np.array([0.2, 0.0, 0.0])) is None  # two beams of four: no lock
    far = dvl.sample(1.0, np.array([2.0, 2.0, 4.0]), level, np.array([0.2, 0.0, 0.0]))
    assert far is not None and far[0] == pytest.approx(0.2 * dvl.scale, abs=0.02)


def test_the_usbl_has_no_fix_through_a_pile():
    grid = pier()
    usbl = Usbl(USBLS["ugps"], grid, np.array([20.0, 2.5, 7.5]), np.random.default_rng(1))
    under = np.array([3.0, 2.5, 4.0])  # behind the pile at x 5-6 m, y 2-3 m, seen from the transceiver
    open_water = np.array([20.0, 9.0, 4.0])
    assert usbl.sample(0.0, under) is None and usbl.shadowed == 1
    assert usbl.sample(1.0, open_water) is None  # taken now, arrives after the latency
    taken, fix = usbl.sample(1.5, open_water)
    assert taken == 1.0 and np.linalg.norm(fix - open_water) < 5 * usbl.sigma(open_water)


@pytest.mark.parametrize(("args", "message"), [
    (("kalman",), "--navigation 'kalman'"),
    (("ekf", "none", None), "needs a position source"),
    (("ekf", "nortek", None), "--dvl 'nortek'"),
    (("ekf", "a50", "sonardyne"), "--usbl 'sonardyne'"),
])
def test_bad_navigation_is_refused(args, message):
    with pytest.raises(PierGuardError, match=message):
        Navigation.of(*args)


def test_the_estimate_flies_the_route_with_a_bounded_error_and_the_same_seed_repeats_it():
    world = pier()
    route = Route(ROUTE, clearance=0.5)
    nav = Navigation.of("ekf", "a50", None)
    runs = [simulate(world, route, rng=7, navigation=nav, current=Current((0.0, 0.2, 0.0))) for _ in range(2)]
    run = runs[0]
    assert run.outcome == "arrived" and run.contact is None
    assert np.array_equal(runs[0].state, runs[1].state)
    error = np.linalg.norm(run.estimate[:, :3] - run.position, axis=1)
    summary = run.summary()
    assert summary["position_error_max_m"] == pytest.approx(error.max(), abs=1e-4)
    assert 0.0 < error.max() < 0.3 and summary["navigation"] == "ekf" and summary["dvl"] == "a50"
    assert summary["dvl_pings"] > 0
    json.dumps(summary)
