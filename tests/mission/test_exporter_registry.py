"""Every exporter in the registry writes a mission whose waypoints read back."""

import json

import numpy as np
import pytest
from ruamel.yaml import YAML

from pierguard.mission.formats import EXPORTERS, export, read_qgc_plan, read_wpl
from pierguard.mission.geo import GeoOrigin, from_geodetic
from pierguard.mission.mission import Mission, MissionError

POINTS = np.array([[10.0, 20.0, 5.0], [12.5, 20.0, 4.0], [12.5, 23.0, 4.0], [15.25, 26.5, 6.5]])
MISSION = Mission(POINTS, GeoOrigin(-33.8568, 151.2153, 8.0), speed=0.5)


def _geo(items):
    waypoints = [i for i in items if i.command == 16]
    return from_geodetic(np.array([[i.x, i.y, i.z] for i in waypoints]), MISSION.origin)


def _rosbag(path):
    from rosbags.rosbag2 import Reader
    from rosbags.typesys import Stores, get_typestore

    with Reader(path) as reader:
        raw = next(iter(reader.messages()))[2]
    message = get_typestore(Stores.ROS2_HUMBLE).deserialize_cdr(raw, "nav_msgs/msg/Path")
    return np.array([[p.pose.position.x, p.pose.position.y, p.pose.position.z] for p in message.poses])


READERS = {
    "csv": lambda path: np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)[:, :3],
    "json": lambda path: np.array(json.loads(path.read_text())["waypoints"]),
    "wpl": lambda path: _geo(read_wpl(path.read_text())[1]),
    "plan": lambda path: _geo(read_qgc_plan(json.loads(path.read_text()))[1]),
    "ros-yaml": lambda path: np.array([[p["pose"]["position"][a] for a in "xyz"]
                                       for p in YAML(typ="safe").load(path.read_text())["poses"]]),
    "rosbag": _rosbag,
}
"""How each exporter's output reads back as waypoints (n, 3) map metres (a new exporter adds its own)."""


def test_every_exporter_has_a_reader_here():
    assert set(READERS) == set(EXPORTERS)


@pytest.mark.parametrize("name", list(EXPORTERS))
def test_every_exporters_output_reads_back(tmp_path, name):
    spec = EXPORTERS[name]
    path = export(MISSION, name, tmp_path / ("m" + spec.suffixes[0] if spec.suffixes[0] else "bag"))
    np.testing.assert_allclose(READERS[name](path), POINTS, atol=2e-2)  # geodetic formats: 1e-7 degrees


@pytest.mark.parametrize("name", list(EXPORTERS))
def test_every_exporter_refuses_a_suffix_it_does_not_write(tmp_path, name):
    with pytest.raises(MissionError, match=f"a {name} mission is written as"):
        export(MISSION, name, tmp_path / "m.unknown")


def test_an_unknown_format_names_the_registered_ones(tmp_path):
    with pytest.raises(MissionError, match="unknown format 'kml'; choose one of csv, json"):
        export(MISSION, "kml", tmp_path / "m.kml")
