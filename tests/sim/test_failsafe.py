"""ArduSub's own failsafes: each trigger answered as the firmware does, and what that means under a deck."""

import numpy as np
import pytest
from sim.worlds import ROUTE, pier

from pierguard.errors import PierGuardError
from pierguard.mission.ardusub import vehicle_parameters
from pierguard.mission.mission import Mission
from pierguard.sim import Fault, Route, simulate
from pierguard.sim.failsafe import (
    ARDUSUB_DEFAULTS,
    CONTINUE,
    DEPTH_HOLD,
    DISARM,
    MANUAL,
    SURFACE,
    ardusub_response,
    check_parameters,
    companion_parameters,
    link_loss_actions,
)
from pierguard.sim.navigation import Navigation


@pytest.mark.parametrize(("trigger", "reason", "parameters", "expected"), [
    ("comm-loss", "heartbeat", {}, (CONTINUE, None, None, 0.0)),  # the firmware's own timers act (below)
    ("sensor", "range", {}, (MANUAL, None, None, 0.0)),
    ("sensor", "depth", {"FS_EKF_ACTION": 2}, (MANUAL, None, None, 0.0)),
    ("sensor", "nan", {}, (CONTINUE, "FS_EKF_ACTION", 0, 2.0)),
    ("sensor", "frozen", {"FS_EKF_ACTION": 2}, (DISARM, "FS_EKF_ACTION", 2, 2.0)),
    ("sensor", "navigation", {"FS_EKF_ACTION": 1}, (CONTINUE, "FS_EKF_ACTION", 1, 2.0)),
    ("attitude", "tilt", {}, (CONTINUE, "FS_CRASH_CHECK", 0, 2.0)),
    ("attitude", "tilt", {"FS_CRASH_CHECK": 2}, (DISARM, "FS_CRASH_CHECK", 2, 2.0)),
    ("attitude", "rate", {"FS_CRASH_CHECK": 2}, (CONTINUE, None, None, 0.0)),  # the crash check ignores rates
    ("deviation", "closing", {"FS_GCS_ENABLE": 4}, (CONTINUE, None, None, 0.0)),
])
def test_each_trigger_gets_the_firmwares_response(trigger, reason, parameters, expected):
    response = ardusub_response(trigger, reason, parameters)
    assert (response.action, response.parameter, response.value, response.delay) == expected


@pytest.mark.parametrize(("parameters", "expected"), [
    ({}, [(7.0, DISARM, "FS_PILOT_INPUT"), (8.0, DISARM, "FS_GCS_ENABLE")]),
    ({"FS_PILOT_INPUT": 0}, [(8.0, DISARM, "FS_GCS_ENABLE")]),
    ({"FS_PILOT_INPUT": 0, "FS_GCS_ENABLE": 1}, []),
    ({"FS_PILOT_TIMEOUT": 0.5, "FS_GCS_ENABLE": 3}, [(4.5, DISARM, "FS_PILOT_INPUT"), (8.0, DEPTH_HOLD, "FS_GCS_ENABLE")]),
    ({"FS_PILOT_INPUT": 0, "FS_GCS_ENABLE": 4, "FS_GCS_TIMEOUT": 10}, [(13.0, SURFACE, "FS_GCS_ENABLE")]),
])
def test_a_lost_link_runs_both_firmware_timers(parameters, expected):
    # lost at 4.0 s, the last heartbeat at 3.0 s: the pilot timer counts from the loss, the GCS timer from the beat
    actions = link_loss_actions(4.0, 3.0, parameters)
    assert [(when, r.action, r.parameter) for when, r in actions] == expected


def test_the_defaults_are_ardusubs():
    # ArduSub/Parameters.cpp and config.h: GCS disarm after 5 s, pilot input disarm after 3 s, EKF and crash off.
    assert {k: ARDUSUB_DEFAULTS[k] for k in ("FS_GCS_ENABLE", "FS_GCS_TIMEOUT", "FS_PILOT_INPUT", "FS_PILOT_TIMEOUT",
                                             "FS_EKF_ACTION", "FS_CRASH_CHECK", "FS_LEAK_ENABLE")} == {
        "FS_GCS_ENABLE": 2, "FS_GCS_TIMEOUT": 5.0, "FS_PILOT_INPUT": 2, "FS_PILOT_TIMEOUT": 3.0, "FS_EKF_ACTION": 0,
        "FS_CRASH_CHECK": 0, "FS_LEAK_ENABLE": 1}


def test_unknown_parameter_names_are_refused():
    with pytest.raises(PierGuardError, match="unknown ArduSub parameter FS_GCS_ENABEL"):
        check_parameters({"FS_GCS_ENABEL": 1}, "x.param")
    assert check_parameters({"FS_GCS_ENABLE": 1, "WPNAV_RADIUS": 50}, "x.param") == {"FS_GCS_ENABLE": 1,
                                                                                     "WPNAV_RADIUS": 50}


@pytest.fixture(scope="module")
def world():
    return pier()


def fly(world, parameters, current=None, faults=(Fault("comm-loss", 4.0),)):
    from pierguard.sim import Current

    return simulate(world, Route(ROUTE, clearance=0.5), faults=faults, rng=5,
                    navigation=Navigation.of(), response="ardusub", parameters=parameters,
                    current=None if current is None else Current(current, gust_std=0.0))


def test_a_lost_tether_under_the_deck_with_ardusubs_defaults_floats_the_vehicle_into_the_deck(world):
    run = fly(world, {})
    assert run.failsafe["action"] == DISARM and run.failsafe["parameter"] == "FS_PILOT_INPUT"
    assert run.outcome == "contact" and run.failsafe["outcome"] == "contact"
    # The monitor sees the loss at 6.02 s (last heartbeat at 3 s, its 3 s timeout); the firmware disarms at 7.0 s
    # (FS_PILOT_TIMEOUT after the last joystick message). Thrust off: the hull meets the deck (z >= 7 m) from below,
    # having drifted sideways by no more than its float.
    trigger = next(e for e in run.events if e.kind == "trigger:comm-loss")
    assert trigger.time == pytest.approx(6.02) and run.failsafe["time"] == pytest.approx(7.0)
    off = np.searchsorted(run.time, 7.0 - 1e-9)
    assert run.contact.voxel[2] == 14 and run.contact.time > 7.0
    moved = run.position[-1] - run.position[off]
    assert moved[2] > 2.0 and np.hypot(moved[0], moved[1]) < 0.5 * moved[2]
    assert np.all(run.state[off + 100:, 12:20] == pytest.approx(0.0, abs=1e-6))  # 20 lags of the thrusters
    assert np.any(np.abs(run.state[off - 5, 12:20]) > 1.0)  # flying until then


def test_surface_mode_climbs_straight_into_the_deck_and_warn_only_flies_the_mission_on(world):
    up = fly(world, {"FS_PILOT_INPUT": 0, "FS_GCS_ENABLE": 4})
    assert up.failsafe["action"] == SURFACE and up.outcome == "contact" and up.contact.voxel[2] == 14
    on = fly(world, {"FS_PILOT_INPUT": 0, "FS_GCS_ENABLE": 1})
    assert on.failsafe["action"] == CONTINUE and on.outcome == "arrived" and on.contact is None


def test_depth_hold_keeps_the_depth_and_drifts_with_the_current(world):
    run = fly(world, {"FS_PILOT_INPUT": 0, "FS_GCS_ENABLE": 3}, current=(0.0, 0.2, 0.0))
    start = np.searchsorted(run.time, run.failsafe["time"])
    held = run.position[start:]
    assert run.failsafe["action"] == DEPTH_HOLD
    assert np.max(np.abs(held[:, 2] - held[0, 2])) < 0.1  # depth kept within 10 cm
    assert held[-1, 1] - held[0, 1] > 1.0  # carried north by the 0.2 m/s current, nothing holds it


def test_pierguards_recommended_parameters_keep_the_mission_flying_when_the_tether_parts():
    mission = Mission(ROUTE, speed=0.5)
    parameters = vehicle_parameters(mission, 0.5)
    assert link_loss_actions(4.0, 3.0, parameters) == []  # the mission flies on when the tether parts
    assert companion_parameters({}) == {"FS_GCS_ENABLE": 1, "FS_PILOT_INPUT": 0, "FS_EKF_ACTION": 1}
    with pytest.raises(PierGuardError, match="FS_GCS_ENABLE 0 or 1"):
        companion_parameters({"FS_GCS_ENABLE": 2})


def test_a_trigger_flown_through_leaves_every_other_failsafe_armed(world):
    # A push off the route (no ArduSub failsafe: AUTO flies on), then the tether parts: the firmware still disarms.
    run = fly(world, {}, faults=(Fault("deviation", 3.0), Fault("comm-loss", 8.0)))
    kinds = [f["trigger"] for f in run.failsafes]
    assert kinds[0] == "deviation" and "link" in kinds
    assert run.failsafe["trigger"] == "link" and run.failsafe["action"] == DISARM
    assert run.outcome == "contact"  # floated into the deck


def test_a_failsafe_due_after_the_mission_ends_still_happens(world):
    # The link lost at 29 s with the pilot-input failsafe off: the GCS failsafe is due at 28 + 5 = 33 s, after the
    # mission's end (about 32 s): AUTO holds the last waypoint, under the deck, until the firmware disarms.
    run = fly(world, {"FS_PILOT_INPUT": 0}, faults=(Fault("comm-loss", 29.0),))
    assert run.failsafe["time"] == pytest.approx(33.0) and run.failsafe["action"] == DISARM
    assert run.outcome == "contact" and run.contact.time > 33.0


def test_the_crash_check_disarms_only_after_two_unbroken_seconds(world):
    run = fly(world, {"FS_CRASH_CHECK": 2}, faults=(Fault("attitude", 5.0),))
    tilt = np.max(np.abs(run.estimate[:, 3:5]), axis=1)
    cleared = [e for e in run.events if e.kind == "failsafe-cleared"]
    if run.failsafe["action"] == DISARM:
        start = np.searchsorted(run.time, run.failsafe["time"] - 2.0)
        end = np.searchsorted(run.time, run.failsafe["time"])
        assert np.all(tilt[start:end] > np.deg2rad(30.0))
    else:
        assert cleared and run.outcome == "arrived"
        bad = tilt > np.deg2rad(30.0)  # never two seconds in a row
        runs = np.diff(np.flatnonzero(np.diff(np.r_[0, bad.astype(int), 0])))[::2]
        assert runs.max() < 2.0 * 50
