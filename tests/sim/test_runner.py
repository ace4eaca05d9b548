"""ArduSub's AUTO semantics in the mission runner, flown by a vehicle that moves exactly as commanded."""

import numpy as np
import pytest

from pierguard.mission.ardusub import FlightPlan
from pierguard.sim.frames import enu_to_ned
from pierguard.sim.runner import ARRIVAL, MissionRunner


def fly(plan, speed=0.5, radius=0.5, dt=0.02, steps=20000):
    """Positions (map metres), headings and the runner, for a point that moves at the commanded velocity."""
    start = enu_to_ned(plan.targets[0])
    runner = MissionRunner(plan, start, speed, radius)
    position, track, headings, times = start.copy(), [], [], []
    for n in range(steps):
        velocity, heading, finished = runner.step(position, dt)
        if finished:
            break
        position = position + velocity * dt
        track.append(position.copy())
        headings.append(heading)
        times.append((n + 1) * dt)
    ned = np.array(track)
    return np.column_stack([ned[:, 1], ned[:, 0], -ned[:, 2]]), np.array(headings), np.array(times), runner


def test_the_vehicle_stops_at_each_target_holds_there_and_faces_the_region_of_interest():
    targets = np.array([[0.0, 0.0, -2.0], [4.0, 0.0, -2.0], [4.0, 0.0, -2.0], [4.0, 3.0, -2.0]])
    roi = np.array([4.0, -50.0])  # due south of the stop: heading 180 degrees
    plan = FlightPlan(targets, np.array([0.0, 0.0, 5.0, 0.0]), [None, None, roi, None], np.zeros(4),
                      [(2, "still", "start")])
    track, headings, times, runner = fly(plan)
    at_stop = np.linalg.norm(track - targets[2], axis=1) <= ARRIVAL + 0.02
    held = times[at_stop]
    assert held.max() - held.min() >= 5.0 - 0.05  # the hold's 5 s, at the stop
    # While the region of interest is set the heading faces it (south); before, the vehicle faced the next target.
    holding = at_stop & (times > held.min() + 0.5) & (times < held.min() + 4.5)
    assert holding.sum() > 150 and np.allclose(np.degrees(headings[holding]) % 360, 180.0, atol=1.0)
    assert np.allclose(np.degrees(headings[5]), 90.0, atol=1.0)  # flying east to the first stop
    # The still happened as target 2's item started, once target 1 was reached: at the stop, never on the way.
    (when, kind, index), = runner.log
    assert kind == "still" and index == 2
    reached = times[np.argmax(np.linalg.norm(track - targets[1], axis=1) <= ARRIVAL)]
    assert when == pytest.approx(reached, abs=0.05)
    np.testing.assert_allclose(track[-1], targets[3], atol=ARRIVAL)


def test_a_target_within_the_radius_of_the_vehicle_is_only_held():
    targets = np.array([[0.0, 0.0, -2.0], [0.02, 0.0, -2.0]])
    plan = FlightPlan(targets, np.array([0.0, 2.0]), [None, None], np.zeros(2), [])
    track, _, times, _ = fly(plan)
    assert np.all(np.linalg.norm(track - targets[0], axis=1) < 0.05) and times[-1] == pytest.approx(2.0, abs=0.05)
