import json

import numpy as np
import pytest
from ruamel.yaml import YAML

from pierguard.mission.formats import FORMATS, ROS_TOPIC, ardusub_parts, export, read_qgc_plan, read_wpl, wpl_text
from pierguard.mission.geo import GeoError, GeoOrigin, from_geodetic
from pierguard.mission.mission import Mission, MissionError

POINTS = np.array([[10.0, 20.0, 5.0], [12.5, 20.0, 4.0], [12.5, 23.0, 4.0], [15.25, 26.5, 6.5]])
MISSION = Mission(POINTS, GeoOrigin(-33.8568, 151.2153, 8.0), speed=0.5, acceptance_radius=0.4)


def test_wpl_reads_back_with_pymavlink(tmp_path):
    from pymavlink import mavwp

    path = export(MISSION, "wpl", tmp_path / "m.waypoints")
    assert path.read_text().splitlines()[0] == "QGC WPL 110"
    loader = mavwp.MAVWPLoader()
    assert loader.load(str(path)) == 5
    home = loader.wp(0)
    assert (home.current, home.frame, home.command, home.z) == (1, 0, 16, 0.0)
    items = [loader.wp(i) for i in range(1, 5)]
    assert all((w.frame, w.command, w.autocontinue) == (3, 16, 1) for w in items)
    assert [w.z for w in items] == pytest.approx([-3.0, -4.0, -4.0, -1.5])
    geo = np.array([[w.x, w.y, w.z] for w in items])
    np.testing.assert_allclose(from_geodetic(geo, MISSION.origin), POINTS, atol=2e-2)  # 1e-7 degrees, 1 cm
    params = (tmp_path / "m.param").read_text().splitlines()
    assert "WPNAV_RADIUS,50" in params and "WPNAV_SPEED,50" in params and "FS_PILOT_INPUT,0" in params


def test_wpl_coordinates_are_what_ardupilot_stores():
    home, items = read_wpl(wpl_text(*ardusub_parts(MISSION)[:1], ardusub_parts(MISSION)[1][0]))
    line = wpl_text(home, items).splitlines()[2].split("\t")
    assert len(line[8].split(".")[1]) == 7 and len(line[10].split(".")[1]) == 2


def test_qgc_plan_reads_back_as_json(tmp_path):
    data = json.loads(export(MISSION, "plan", tmp_path / "m.plan").read_text())
    mission = data["mission"]
    assert (data["fileType"], mission["vehicleType"], mission["firmwareType"]) == ("Plan", 12, 3)
    assert len(mission["items"]) == 4 and all(i["command"] == 16 and i["frame"] == 3 for i in mission["items"])
    assert all(None not in i["params"] for i in mission["items"])  # ArduPilot refuses NaN parameters
    geo = np.array([i["params"][4:7] for i in mission["items"]])
    np.testing.assert_allclose(from_geodetic(geo, MISSION.origin), POINTS, atol=2e-2)
    home, items = read_qgc_plan(data)
    assert [i.command for i in items] == [16] * 4 and (home.x, home.y) == tuple(mission["plannedHomePosition"][:2])


def _check_poses(poses, get):
    assert len(poses) == 4
    np.testing.assert_allclose([get(p, "position") for p in poses], POINTS)
    yaw = [2 * np.arctan2(get(p, "orientation")[2], get(p, "orientation")[3]) for p in poses]
    np.testing.assert_allclose(yaw, [0.0, np.pi / 2, np.arctan2(3.5, 2.75), np.arctan2(3.5, 2.75)], atol=1e-12)


def test_ros_yaml_reads_back(tmp_path):
    data = YAML(typ="safe").load(export(MISSION, "ros-yaml", tmp_path / "path.yaml").read_text())
    assert data["header"]["frame_id"] == "map"
    _check_poses(data["poses"], lambda p, k: [p["pose"][k][a] for a in ("xyzw" if k == "orientation" else "xyz")])
    assert data["poses"][1]["header"]["stamp"] == {"sec": 5, "nanosec": 385164807}


def test_rosbag_reads_back_with_rosbags(tmp_path):
    from rosbags.rosbag2 import Reader
    from rosbags.typesys import Stores, get_typestore

    bag = export(MISSION, "rosbag", tmp_path / "bag")
    store = get_typestore(Stores.ROS2_HUMBLE)
    with Reader(bag) as reader:
        records = list(reader.messages())
        assert [c.topic for c in reader.connections] == [ROS_TOPIC]
    assert len(records) == 1
    message = store.deserialize_cdr(records[0][2], "nav_msgs/msg/Path")
    get = lambda p, k: ([p.pose.position.x, p.pose.position.y, p.pose.position.z] if k == "position" else
                        [p.pose.orientation.x, p.pose.orientation.y, p.pose.orientation.z, p.pose.orientation.w])
    _check_poses(message.poses, get)
    with pytest.raises(MissionError, match="never overwritten"):
        export(MISSION, "rosbag", bag)
    assert [p.name for p in tmp_path.iterdir()] == ["bag"]


def test_csv_and_json(tmp_path):
    table = np.loadtxt(export(MISSION, "csv", tmp_path / "m.csv"), delimiter=",", skiprows=1)
    np.testing.assert_allclose(table, POINTS)
    data = json.loads(export(MISSION, "json", tmp_path / "m.json").read_text())
    legs = [0.0, np.sqrt(2.5**2 + 1.0), 3.0, np.sqrt(2.75**2 + 3.5**2 + 2.5**2)]
    assert data["waypoints"] == POINTS.tolist()
    np.testing.assert_allclose(data["times_s"], np.cumsum(legs) / 0.5, rtol=1e-12)
    assert data["geo_origin"] == MISSION.origin.to_dict()


def test_geo_formats_need_an_origin(tmp_path):
    local = Mission(POINTS)
    for fmt in ("wpl", "plan"):
        with pytest.raises(GeoError, match="needs a geo origin"):
            export(local, fmt, tmp_path / f"m.{fmt}")
    assert not list(tmp_path.iterdir())
    assert sorted(FORMATS) == sorted(["csv", "json", "wpl", "plan", "ros-yaml", "rosbag"])


@pytest.mark.parametrize("points", [np.zeros((1, 3)), np.zeros((3, 2)), np.array([[0, 0, 0], [1, np.nan, 0]])])
def test_bad_missions(points):
    with pytest.raises(MissionError):
        Mission(points)


def test_from_plan_needs_a_solved_path():
    with pytest.raises(MissionError, match="no solved path"):
        Mission.from_plan({"status": "no_solution", "path": []})
    plan = {"status": "solved", "path": POINTS.tolist(), "planner": "pierguard", "geo_origin": MISSION.origin.to_dict()}
    assert Mission.from_plan(plan).origin == MISSION.origin


def test_a_mission_from_a_plan_result_is_checked_against_its_map():
    from pierguard.errors import PierGuardError
    from pierguard.planners.api import plan
    from pierguard.planners.result import Budget
    from pierguard.problems.problem import Problem
    from pierguard.world.grid import OccupancyGrid

    grid = OccupancyGrid(np.zeros((8, 8, 8), bool), 1.0, metadata={"geo_origin": {"latitude": 10.0, "longitude": 20.0,
                                                                                    "surface_z": 8.0}})
    result = plan(Problem(grid, (1.5, 1.5, 1.5), (6.5, 6.5, 6.5), 0.5), "rrt_star_connect", budget=Budget(), rng=0)
    mission = Mission.from_result(result, grid)
    assert np.array_equal(mission.waypoints, result.path) and mission.origin.latitude == 10.0
    assert mission.name == "rrt_star_connect"
    with pytest.raises(PierGuardError, match="lies 0.500 m above the water surface"):
        Mission.from_result(result, grid.with_surface(6.0))


def test_ros_yaml_quotes_a_frame_id_yaml_would_misread(tmp_path):
    import dataclasses

    for frame in ("yes", "123", "map: odom", "#frame"):
        odd = dataclasses.replace(MISSION, frame_id=frame)
        data = YAML(typ="safe").load(export(odd, "ros-yaml", tmp_path / "odd.yaml").read_text())
        assert data["header"]["frame_id"] == frame and data["poses"][0]["header"]["frame_id"] == frame
