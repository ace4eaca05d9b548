"""The safety protocol: every fault detected within its bound, a collision-free escape, surfacing in open water."""

import numpy as np
import pytest
from sim.worlds import ROUTE, pier

from pierguard.collision.safemap import SafeMap
from pierguard.sim import Current, Fault, Route, SafetyLimits, SafetyMonitor, simulate
from pierguard.sim.escape import EscapeError, escape_route
from pierguard.sim.faults import FAULTS
from pierguard.sim.frames import rotation
from pierguard.sim.hull import hull_touches
from pierguard.sim.run import CONTROL_RATE, GUARD_MARGIN, SimError, escape_is_safe
from pierguard.sim.sensors import Reading

PERIOD = 1.0 / CONTROL_RATE


def reading(value=0.0) -> Reading:
    return Reading(np.full(3, value), np.full(3, value), 1013.25, 0.0, 0.0)


def test_monitor_detects_a_frozen_imu_on_the_last_allowed_repeat():
    monitor = SafetyMonitor(SafetyLimits(frozen_samples=5))
    for k in range(4):
        monitor.heartbeat(k)
        assert monitor.update(k * PERIOD, reading(1.0), np.zeros(2), 0.0, np.zeros(3)) is None
    event = monitor.update(4 * PERIOD, reading(1.0), np.zeros(2), 0.0, np.zeros(3))
    assert event is not None and event.kind == "sensor"


def test_monitor_waits_the_heartbeat_timeout_then_triggers():
    monitor = SafetyMonitor(SafetyLimits(heartbeat_timeout=3.0))
    monitor.heartbeat(1.0)
    values = iter(0.01 * np.random.default_rng(0).normal(size=1000))  # small, never repeating
    for k in range(50, 201):  # t = k / 50 s up to 4.0 s exactly
        assert monitor.update(k / 50, reading(next(values)), np.zeros(2), 0.0, np.zeros(3)) is None
    assert monitor.update(201 / 50, reading(next(values)), np.zeros(2), 0.0, np.zeros(3)).kind == "comm-loss"


@pytest.fixture(scope="module")
def world():
    return pier()


def truth_crossing(run, grid, fault: Fault, limits: SafetyLimits) -> float:
    """When the fault's condition first held in the true state (the fault time for sensor faults and comm loss)."""
    if fault.kind == "attitude":
        tilt = np.max(np.abs(run.state[:, 3:5]), axis=1) > limits.max_tilt
        rate = np.max(np.abs(run.state[:, 9:12]), axis=1) > limits.max_rate
        return float(run.time[np.argmax(tilt | rate)])
    if fault.kind == "deviation":
        inside = np.array([hull_touches(grid, p, rotation(*s[3:6]), GUARD_MARGIN) for p, s in zip(run.position, run.state)])
        return float(run.time[np.argmax((np.nan_to_num(run.cross_track) > limits.max_deviation) | inside)])
    return fault.time


@pytest.mark.parametrize("kind", list(FAULTS))
def test_every_fault_is_detected_within_its_bound_and_the_vehicle_surfaces_in_open_water(world, kind):
    limits = SafetyLimits()
    fault = Fault(kind, 6.0)
    run = simulate(world, Route(ROUTE, clearance=0.5), faults=(fault,), rng=3, limits=limits)
    trigger = next(e for e in run.events if e.kind.startswith("trigger:"))
    assert trigger.kind == f"trigger:{fault.trigger}"
    bound = limits.bound("frozen" if kind == "imu-frozen" else fault.trigger, PERIOD)
    latency = trigger.time - truth_crossing(run, world, fault, limits)
    assert -1e-9 <= latency <= bound + 1e-9
    assert run.outcome == "surfaced"
    assert run.contact is None
    assert escape_is_safe(run, world)
    # Open water: nothing blocked above the final position; ended at the top of the water column.
    end = world.voxel_of(run.position[-1])
    assert not world.occupancy[end[0], end[1], end[2]:].any()
    assert world.surface_z - run.position[-1][2] < 0.5 + world.resolution + 0.2


def test_the_escape_from_under_the_deck_goes_sideways_before_it_rises(world):
    route, stepped = escape_route(world, np.array([6.25, 6.25, 4.25]), 0.5)
    assert not stepped
    assert route[-1][0] > 14.0 + 0.5  # the deck covers x < 14 m
    rises = np.flatnonzero(np.diff(route[:, 2]) > 0.5)
    assert len(rises) and np.all(route[rises, 0] > 14.0)
    assert SafeMap(world, 0.5).path_free(route)


def test_a_vehicle_pushed_within_the_clearance_steps_out_first(world):
    position = np.array([4.75, 2.75, 4.25])  # 0.25 m from the pile at x 5-6 m, y 2-3 m
    checker = SafeMap(world, 0.5)
    assert not checker.point_free(position)
    route, stepped = escape_route(world, position, 0.5)
    assert stepped and np.array_equal(route[0], position)
    assert np.linalg.norm(route[1] - position) <= 1.0
    assert SafeMap(world, 0.0).segment_free(route[0], route[1]) and checker.path_free(route[1:])


def test_no_escape_from_a_closed_cave():
    occupancy = np.ones((12, 12, 12), dtype=bool)
    occupancy[4:8, 4:8, 2:6] = False
    from pierguard.world.grid import OccupancyGrid

    with pytest.raises(EscapeError, match="no open water"):
        escape_route(OccupancyGrid(occupancy, 1.0), np.array([6.0, 6.0, 4.0]), 0.0)


def test_the_route_is_flown_closely_and_the_same_seed_repeats_it(world):
    route = Route(ROUTE, clearance=0.5)
    run = simulate(world, route, rng=1)
    assert run.outcome == "arrived" and run.contact is None
    assert np.linalg.norm(run.position[-1] - ROUTE[-1]) < 0.2 + 1e-9
    summary = run.summary()
    assert summary["cross_track_max_m"] < 0.1
    assert run.duration > np.sum(np.linalg.norm(np.diff(ROUTE, axis=0), axis=1)) / route.speed
    again = simulate(world, route, rng=1)
    np.testing.assert_array_equal(run.state, again.state)
    np.testing.assert_array_equal(run.imu, again.imu)


def test_a_current_pushes_the_track_off_but_the_vehicle_arrives(world):
    calm = simulate(world, Route(ROUTE, clearance=0.5), rng=2).summary()
    windy = simulate(world, Route(ROUTE, clearance=0.5), current=Current((0.0, 0.3, 0.0)), rng=2).summary()
    assert windy["outcome"] == "arrived"
    assert windy["cross_track_rms_m"] > calm["cross_track_rms_m"]


def test_a_route_through_a_pile_is_refused(world):
    with pytest.raises(SimError, match="re-check"):
        simulate(world, Route(np.array([[1.25, 2.25, 4.25], [8.25, 2.5, 4.25]]), clearance=0.5))


@pytest.mark.parametrize("text, message", [("gust@3", "KIND@SECONDS"), ("comm-loss@x", "not a number"),
                                           ("comm-loss@-1", "non-negative"), ("comm-loss", "KIND@SECONDS")])
def test_bad_fault_specs_are_refused(text, message):
    from pierguard.errors import PierGuardError

    with pytest.raises(PierGuardError, match=message):
        Fault.parse(text)


def test_a_mission_with_headings_is_flown_facing_them(world):
    yaw = np.array([0.0, np.pi / 2, np.pi / 2])  # map frame: face east, then north on the last leg
    route = Route.from_document({"waypoints": ROUTE.tolist(), "yaw": yaw.tolist(), "clearance": 0.5})
    run = simulate(world, route, rng=0)
    assert run.outcome == "arrived"
    heading = run.state[-1, 5]  # NED: map yaw 90 degrees (north) is heading 0
    assert abs(heading) < np.deg2rad(2.0)
    middle = np.searchsorted(run.time, 10.0)
    assert abs(run.state[middle, 5] - 0.0) < np.deg2rad(2.0)  # first leg faces the yaw of waypoint 1: north
