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
)
from pierguard.sim.navigation import Navigation


@pytest.mark.parametrize(("trigger", "reason", "parameters", "expected"), [
    ("comm-loss", "heartbeat", {}, (DISARM, "FS_PILOT_INPUT", 2, 0.0)),  # the 3 s pilot timeout acts first
    ("comm-loss", "heartbeat", {"FS_PILOT_INPUT": 0}, (DISARM, "FS_GCS_ENABLE", 2, 2.0)),  # 5 s less the monitor's 3
    ("comm-loss", "heartbeat", {"FS_PILOT_INPUT": 0, "FS_GCS_ENABLE": 1}, (CONTINUE, "FS_GCS_ENABLE", 1, 0.0)),
    ("comm-loss", "heartbeat", {"FS_PILOT_INPUT": 0, "FS_GCS_ENABLE": 3}, (DEPTH_HOLD, "FS_GCS_ENABLE", 3, 2.0)),
    ("comm-loss", "heartbeat", {"FS_PILOT_INPUT": 0, "FS_GCS_ENABLE": 4, "FS_GCS_TIMEOUT": 10},
     (SURFACE, "FS_GCS_ENABLE", 4, 7.0)),
    ("sensor", "range", {}, (MANUAL, None, None, 0.0)),
    ("sensor", "nan", {}, (CONTINUE, "FS_EKF_ACTION", 0, 2.0)),
    ("sensor", "frozen", {"FS_EKF_ACTION": 2}, (DISARM, "FS_EKF_ACTION", 2, 2.0)),
    ("attitude", "tilt", {}, (CONTINUE, "FS_CRASH_CHECK", 0, 2.0)),
    ("attitude", "tilt", {"FS_CRASH_CHECK": 2}, (DISARM, "FS_CRASH_CHECK", 2, 2.0)),
    ("deviation", "closing", {"FS_GCS_ENABLE": 4}, (CONTINUE, None, None, 0.0)),
])
def test_each_trigger_gets_the_firmwares_response(trigger, reason, parameters, expected):
    response = ardusub_response(trigger, reason, parameters, heartbeat_timeout=3.0)
    assert (response.action, response.parameter, response.value, response.delay) == expected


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


def fly(world, parameters, current=None):
    from pierguard.sim import Current

    return simulate(world, Route(ROUTE, clearance=0.5), faults=(Fault("comm-loss", 4.0),), rng=5,
                    navigation=Navigation.of(), response="ardusub", parameters=parameters,
                    current=None if current is None else Current(current, gust_std=0.0))


def test_a_lost_tether_under_the_deck_with_ardusubs_defaults_floats_the_vehicle_into_the_deck(world):
    run = fly(world, {})
    assert run.failsafe["action"] == DISARM and run.failsafe["parameter"] == "FS_PILOT_INPUT"
    assert run.outcome == "contact" and run.failsafe["outcome"] == "contact"
    # Thrust off from the trigger (6.02 s): the hull meets the deck (z >= 7 m) from below, having drifted sideways
    # by no more than its float.
    trigger = next(e for e in run.events if e.kind == "trigger:comm-loss")
    assert trigger.time == pytest.approx(6.02)  # last heartbeat at 3 s, the 3 s timeout
    assert run.contact.voxel[2] == 14 and run.contact.time > trigger.time
    moved = run.position[-1] - run.position[np.searchsorted(run.time, trigger.time)]
    assert moved[2] > 2.0 and np.hypot(moved[0], moved[1]) < 0.5 * moved[2]
    assert np.all(run.state[np.searchsorted(run.time, trigger.time) + 100:, 12:20] == pytest.approx(0.0, abs=1e-6))  # 20 lags


def test_surface_mode_climbs_straight_into_the_deck_and_warn_only_flies_the_mission_on(world):
    up = fly(world, {"FS_PILOT_INPUT": 0, "FS_GCS_ENABLE": 4})
    assert up.failsafe["action"] == SURFACE and up.outcome == "contact" and up.contact.voxel[2] == 14
    on = fly(world, {"FS_PILOT_INPUT": 0, "FS_GCS_ENABLE": 1})
    assert on.failsafe["action"] == CONTINUE and on.outcome == "arrived" and on.contact is None


def test_depth_hold_keeps_the_depth_and_drifts_with_the_current(world):
    run = fly(world, {"FS_PILOT_INPUT": 0, "FS_GCS_ENABLE": 3}, current=(0.0, 0.2, 0.0))
    start = np.searchsorted(run.time, run.failsafe["delay_s"] + 6.02)
    held = run.position[start:]
    assert run.failsafe["action"] == DEPTH_HOLD
    assert np.max(np.abs(held[:, 2] - held[0, 2])) < 0.1  # depth kept within 10 cm
    assert held[-1, 1] - held[0, 1] > 1.0  # carried north by the 0.2 m/s current, nothing holds it


def test_pierguards_recommended_parameters_keep_the_mission_flying_when_the_tether_parts():
    mission = Mission(ROUTE, speed=0.5)
    parameters = vehicle_parameters(mission, 0.5)
    response = ardusub_response("comm-loss", "heartbeat", parameters, 3.0)
    assert response.action == CONTINUE and response.parameter == "FS_GCS_ENABLE"
    assert parameters["FS_EKF_ACTION"] == 1
