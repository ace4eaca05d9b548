"""Inspection missions written for ArduSub, read back with pymavlink and checked against AP_Mission's and
``Sub::start_command``'s rules as read from ArduPilot's source (held in this test, apart from the writer)."""

import numpy as np
import pytest
from pymavlink import mavwp

from pierguard.mission.ardusub import MAX_ITEMS, SETTLE_S, interpret, mission_items, split
from pierguard.mission.formats import export, written_files
from pierguard.mission.geo import GeoOrigin
from pierguard.mission.mission import Mission, MissionError

# What AP_Mission runs itself (never reaching Sub::start_command), and what ArduSub handles but refuses when its
# payload is read as a location (CONDITION_YAW, CONDITION_DELAY, DO_CHANGE_SPEED, DO_MOUNT_CONTROL, NAV_DELAY).
MISSION_HANDLED = {203, 1000, 2000, 2500, 2501}
REFUSED_BY_SUB = {115, 112, 178, 205, 93}
NAV = {16, 19}
ORIGIN = GeoOrigin(22.3, 114.2, 10.0)


def inspection_mission():
    """A still at waypoint 1, a vertical video pass 2 -> 3, a transit 4, a still at 5, back at 6."""
    points = np.array([[1.0, 1.0, 9.0], [3.0, 1.0, 6.0], [4.0, 2.0, 8.0], [4.0, 2.0, 2.0], [6.0, 4.0, 3.0],
                       [7.0, 4.0, 3.0], [1.0, 1.0, 9.0]])
    yaw = np.array([0.0, 1.0, 2.0, 2.0, 0.5, -1.0, 0.0])
    tilt = np.array([0.0, 0.3, 0.0, 0.0, 0.0, 1.2, 0.0])
    capture = np.array([False, True, False, False, False, True, False])
    video = np.array([False, False, True, False, False, False])
    return Mission(points, ORIGIN, speed=0.5, yaw=yaw, tilt=tilt, capture=capture, video=video)


def read_back(path):
    loader = mavwp.MAVWPLoader()
    count = loader.load(str(path))
    return [loader.wp(i) for i in range(count)]


def test_every_item_is_one_ardusub_accepts(tmp_path):
    items = read_back(export(inspection_mission(), "wpl", tmp_path / "m.waypoints"))[1:]
    assert len(items) <= MAX_ITEMS
    for w in items:
        assert w.command in NAV | MISSION_HANDLED | {201}
        assert w.command not in REFUSED_BY_SUB
        if w.command in NAV or (w.command == 201 and (w.x, w.y) != (0, 0)):
            assert w.frame == 3 and w.z < 0  # Sub::start_command refuses a positive altitude; 0 means "hold depth"
    assert items[-1].command in NAV  # a DO item after the last NAV item may never run


def test_stills_are_taken_while_held_at_the_viewpoint_facing_and_tilted_as_planned(tmp_path):
    mission = inspection_mission()
    items = read_back(export(mission, "wpl", tmp_path / "m.waypoints"))[1:]
    shots = [i for i, w in enumerate(items) if w.command == 203]
    assert len(shots) == 2
    for shot, k in zip(shots, (1, 5)):
        # AP_Mission starts a DO item when the NAV item before it completes, i.e. as the next NAV item starts: the
        # next NAV item must hold at the point the one before the shot held at, for a positive time.
        before = next(w for w in reversed(items[:shot]) if w.command in NAV)
        after = next(w for w in items[shot:] if w.command in NAV)
        assert before.command == 19 and before.param1 >= SETTLE_S and after.command == 19 and after.param1 > 0
        assert (after.x, after.y, after.z) == (before.x, before.y, before.z)
        # The region of interest (the heading) and the tilt were set before the settling hold began.
        setup = items[:items.index(before)]
        roi = next(w for w in reversed(setup) if w.command == 201)
        assert roi.frame == 3
        pitch = next(w for w in reversed(setup) if w.command == 1000)
        assert pitch.param1 == pytest.approx(np.degrees(mission.tilt[k]), abs=1e-6)
        bearing = np.arctan2(*(np.array(roi_on_map(roi)) - mission.waypoints[k, :2])[::-1])
        assert bearing == pytest.approx(mission.yaw[k], abs=1e-3)


def roi_on_map(item):
    from pierguard.mission.geo import from_geodetic

    return from_geodetic(np.array([[item.x, item.y, item.z]]), ORIGIN)[0, :2]


def test_video_records_along_the_pass_only(tmp_path):
    mission = inspection_mission()
    plan = interpret(mission_items(mission), ORIGIN)
    start = [i for i, kind, _ in plan.events if kind == "video-start"]
    stop = [i for i, kind, _ in plan.events if kind == "video-stop"]
    assert len(start) == len(stop) == 1
    # Recording runs while the vehicle flies to the targets from start to stop: exactly the pass 2 -> 3.
    flown = plan.targets[start[0]:stop[0]]
    np.testing.assert_allclose(flown[-1], mission.waypoints[3], atol=0.02)
    np.testing.assert_allclose(plan.targets[start[0] - 1], mission.waypoints[2], atol=0.02)
    assert plan.hold[start[0] - 1] >= SETTLE_S  # it settled on the heading before the pass


def test_a_long_mission_is_split_into_parts_that_each_fit(tmp_path):
    rng = np.random.default_rng(0)
    n = 700
    points = np.column_stack([np.cumsum(rng.uniform(0.6, 1.0, n)), rng.uniform(0, 5, n), rng.uniform(1, 8, n)])
    capture = np.zeros(n, bool)
    capture[1:-1:2] = True
    mission = Mission(points, ORIGIN, speed=0.5, yaw=np.zeros(n), tilt=np.zeros(n), capture=capture)
    items = mission_items(mission)
    parts = split(items)
    assert len(items) > MAX_ITEMS and len(parts) >= 2 and all(len(p) <= MAX_ITEMS for p in parts)
    for before, after in zip(parts[:-1], parts[1:]):
        last = next(w for w in reversed(before) if w.command in NAV)
        assert after[0].command == 16 and (after[0].x, after[0].y, after[0].z) == (last.x, last.y, last.z)
    written = export(mission, "wpl", tmp_path / "long.waypoints")
    assert written.name == "long-1.waypoints" and (tmp_path / "long.param").exists()
    assert len(list(tmp_path.glob("long-*.waypoints"))) == len(parts)
    assert sorted(written_files(mission, "wpl", tmp_path / "long.waypoints")) == sorted(tmp_path.iterdir())
    assert written_files(mission, "csv", tmp_path / "long.csv") == [tmp_path / "long.csv"]


def test_a_waypoint_at_the_surface_is_refused():
    points = np.array([[1.0, 1.0, 9.0], [3.0, 1.0, 10.0]])
    with pytest.raises(MissionError, match="above the surface"):
        mission_items(Mission(points, ORIGIN))
