"""Mission formats: CSV, JSON, QGC WPL 110, QGroundControl ``.plan``, ROS ``nav_msgs/Path``.

QGC WPL 110 (plain-text missions, read by ArduSub and QGroundControl)
    Tab-separated items ``index current frame command p1 p2 p3 p4 lat lon alt
    autocontinue``. Item 0 is home at the first waypoint's position on the surface
    (frame 0, altitude 0); every waypoint is MAV_CMD_NAV_WAYPOINT (16) in frame 3
    (global, altitude relative to home) with ``alt = -depth``, ``p2`` the acceptance
    radius; latitude and longitude carry 8 decimals (about 1 mm).
QGroundControl ``.plan``
    JSON with ``fileType`` "Plan", a mission of version 2 with ``vehicleType`` 12
    (MAV_TYPE_SUBMARINE), ``firmwareType`` 3 (ArduPilot), the home position and one
    ``SimpleItem`` per waypoint (command 16, frame 3, ``params`` [hold, acceptance, pass,
    yaw, lat, lon, alt]; yaw ``null`` keeps the vehicle's heading logic).
Headings and camera actions (missions with ``yaw``, ``tilt`` and ``capture``, as
``pierguard inspect`` writes them): every waypoint carries its heading in the
NAV_WAYPOINT yaw parameter (degrees clockwise from north), and at each capture point
the waypoint is followed by MAV_CMD_CONDITION_YAW (115, absolute heading),
MAV_CMD_DO_MOUNT_CONTROL (205, the camera tilt as pitch in degrees, mode 2 MAVLink
targeting) and MAV_CMD_DO_DIGICAM_CONTROL (203, shoot). ArduSub acts on all three
(its mission and camera libraries are ArduPilot's; CONDITION_YAW is how ArduSub turns
to a heading, as ArduCopter ignores the waypoint's yaw parameter); the newer
MAV_CMD_IMAGE_START_CAPTURE (2000) needs a MAVLink camera component and is not written.
ROS ``nav_msgs/Path``
    As YAML in the layout ``ros2 topic echo`` prints, and as a ROS 2 bag (rosbags, no
    ROS install) with one message on :data:`ROS_TOPIC`. Poses face the next waypoint;
    pose stamps advance at the mission's speed from 0.
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pierguard.fileio import atomic_write_text
from pierguard.mission.mission import Mission, MissionError
from pierguard.mission.plan_io import path_csv

MAV_CMD_NAV_WAYPOINT = 16
MAV_CMD_CONDITION_YAW = 115
MAV_CMD_DO_DIGICAM_CONTROL = 203
MAV_CMD_DO_MOUNT_CONTROL = 205
MAV_MOUNT_MODE_MAVLINK_TARGETING = 2
MAV_FRAME_MISSION = 2
MAV_FRAME_GLOBAL = 0
MAV_FRAME_GLOBAL_RELATIVE_ALT = 3
MAV_TYPE_SUBMARINE = 12
MAV_AUTOPILOT_ARDUPILOTMEGA = 3
ROS_TOPIC = "/pierguard/path"


def to_csv(mission: Mission) -> str:
    """The waypoints as ``x,y,z`` CSV; missions with headings add ``yaw_deg`` (compass), ``tilt_deg`` and ``capture``."""
    if mission.yaw is None:
        return path_csv(mission.waypoints)
    tilt = np.degrees(mission.tilt) if mission.tilt is not None else np.zeros(len(mission.waypoints))
    capture = mission.capture if mission.capture is not None else np.zeros(len(mission.waypoints), dtype=bool)
    lines = ["x,y,z,yaw_deg,tilt_deg,capture"]
    for (x, y, z), yaw, t, c in zip(mission.waypoints, compass_degrees(mission.yaw), tilt, capture):
        lines.append(f"{x:.6f},{y:.6f},{z:.6f},{yaw:.6f},{t:.6f},{int(c)}")
    return "\n".join(lines) + "\n"


def to_json(mission: Mission) -> str:
    """The mission as JSON: waypoints in metres, yaw, tilt and captures where it has them, and geodetic points when
    it has an origin."""
    data = {"name": mission.name, "frame_id": mission.frame_id, "speed": mission.speed,
            "acceptance_radius": mission.acceptance_radius, "waypoints": mission.waypoints.tolist(),
            "times_s": mission.times().tolist()}
    for name in ("yaw", "tilt", "capture"):
        if getattr(mission, name) is not None:
            data[name] = getattr(mission, name).tolist()
    if mission.origin is not None:
        data["geo_origin"] = mission.origin.to_dict()
        data["geodetic"] = mission.geodetic().tolist()
    return json.dumps(data, indent=1) + "\n"


def compass_degrees(yaw: np.ndarray) -> np.ndarray:
    """Map yaw (radians from east, anticlockwise) as a compass heading in degrees [0, 360), clockwise from north."""
    return np.round((90.0 - np.degrees(yaw)) % 360.0, 6) % 360.0


def mission_items(mission: Mission) -> list[tuple[int, int, tuple, tuple]]:
    """The mission as MAVLink items ``(command, frame, (p1, p2, p3, p4), (x, y, z))`` after home (see the notes).

    ``x, y, z`` are latitude, longitude and altitude for waypoints, parameters 5-7 for DO and CONDITION items.
    """
    geo = mission.geodetic()
    headed = mission.yaw is not None
    heading = compass_degrees(mission.headings()) if headed else [None] * len(geo)
    items = []
    for i, (lat, lon, alt) in enumerate(geo):
        items.append((MAV_CMD_NAV_WAYPOINT, MAV_FRAME_GLOBAL_RELATIVE_ALT,
                      (0, mission.acceptance_radius, 0, None if heading[i] is None else float(heading[i])),
                      (float(lat), float(lon), float(alt))))
        if mission.capture is not None and mission.capture[i]:
            tilt = float(np.round(np.degrees(mission.tilt[i]), 6)) if mission.tilt is not None else 0.0
            items.append((MAV_CMD_CONDITION_YAW, MAV_FRAME_MISSION, (float(heading[i] or 0.0), 0, 0, 0), (0, 0, 0)))
            items.append((MAV_CMD_DO_MOUNT_CONTROL, MAV_FRAME_MISSION, (tilt, 0, 0, 0),
                          (0, 0, MAV_MOUNT_MODE_MAVLINK_TARGETING)))
            items.append((MAV_CMD_DO_DIGICAM_CONTROL, MAV_FRAME_MISSION, (0, 0, 0, 0), (1, 0, 0)))
    return items


def to_wpl(mission: Mission) -> str:
    """The mission as QGC WPL 110 text (see the module notes)."""
    geo = mission.geodetic()
    rows = [(0, 1, MAV_FRAME_GLOBAL, MAV_CMD_NAV_WAYPOINT, 0, 0, 0, 0, geo[0, 0], geo[0, 1], 0.0, 1)]
    for i, (command, frame, params, xyz) in enumerate(mission_items(mission), start=1):
        rows.append((i, 0, frame, command, *(0 if p is None else p for p in params), *xyz, 1))
    lines = ["QGC WPL 110"]
    for r in rows:
        lines.append("\t".join([*(str(v) for v in r[:4]), *(f"{v:.6f}" for v in r[4:8]), f"{r[8]:.8f}", f"{r[9]:.8f}",
                                f"{r[10]:.6f}", str(r[11])]))
    return "\n".join(lines) + "\n"


def _plan_item(index: int, command: int, frame: int, params: tuple, xyz: tuple) -> dict:
    item = {"type": "SimpleItem", "autoContinue": True, "command": command, "doJumpId": index, "frame": frame,
            "params": [*params, *(round(float(v), 9) for v in xyz[:2]), round(float(xyz[2]), 6)]}
    if command == MAV_CMD_NAV_WAYPOINT:
        item.update({"AMSLAltAboveTerrain": None, "Altitude": round(float(xyz[2]), 6), "AltitudeMode": 1})
    return item


def to_qgc_plan(mission: Mission) -> dict:
    """The mission as a QGroundControl ``.plan`` object (see the module notes)."""
    geo = mission.geodetic()
    items = [_plan_item(i, *item) for i, item in enumerate(mission_items(mission), start=1)]
    return {
        "fileType": "Plan", "version": 1, "groundStation": "QGroundControl",
        "geoFence": {"circles": [], "polygons": [], "version": 2},
        "rallyPoints": {"points": [], "version": 2},
        "mission": {"version": 2, "firmwareType": MAV_AUTOPILOT_ARDUPILOTMEGA, "vehicleType": MAV_TYPE_SUBMARINE,
                    "cruiseSpeed": mission.speed, "hoverSpeed": mission.speed, "globalPlanAltitudeMode": 1,
                    "plannedHomePosition": [round(float(geo[0, 0]), 9), round(float(geo[0, 1]), 9), 0],
                    "items": items},
    }


def _quaternions(mission: Mission) -> np.ndarray:
    half = mission.headings() / 2.0
    return np.column_stack([np.zeros_like(half), np.zeros_like(half), np.sin(half), np.cos(half)])


def _stamp(seconds: float) -> tuple[int, int]:
    whole = int(np.floor(seconds))
    return whole, int(round((seconds - whole) * 1e9))


def to_ros_yaml(mission: Mission) -> str:
    """The mission as a ``nav_msgs/Path`` message in YAML."""
    frame = json.dumps(mission.frame_id)
    lines = ["header:", "  stamp:", "    sec: 0", "    nanosec: 0", f"  frame_id: {frame}", "poses:"]
    for (x, y, z), (qx, qy, qz, qw), t in zip(mission.waypoints.tolist(), _quaternions(mission).tolist(), mission.times()):
        sec, nanosec = _stamp(t)
        lines += ["- header:", "    stamp:", f"      sec: {sec}", f"      nanosec: {nanosec}", f"    frame_id: {frame}",
                  "  pose:", "    position:", f"      x: {x!r}", f"      y: {y!r}", f"      z: {z!r}",
                  "    orientation:", f"      x: {qx!r}", f"      y: {qy!r}", f"      z: {qz!r}", f"      w: {qw!r}"]
    return "\n".join(lines) + "\n"


def ros_path_message(mission: Mission, typestore):
    """The mission as a ``nav_msgs/msg/Path`` object of a rosbags ``typestore``."""
    types = typestore.types
    Header, Time = types["std_msgs/msg/Header"], types["builtin_interfaces/msg/Time"]
    Pose, PoseStamped = types["geometry_msgs/msg/Pose"], types["geometry_msgs/msg/PoseStamped"]
    Point, Quaternion = types["geometry_msgs/msg/Point"], types["geometry_msgs/msg/Quaternion"]
    poses = [PoseStamped(header=Header(stamp=Time(*_stamp(t)), frame_id=mission.frame_id),
                         pose=Pose(position=Point(*map(float, p)), orientation=Quaternion(*map(float, q))))
             for p, q, t in zip(mission.waypoints, _quaternions(mission), mission.times())]
    return types["nav_msgs/msg/Path"](header=Header(stamp=Time(0, 0), frame_id=mission.frame_id), poses=poses)


def write_rosbag(mission: Mission, destination: str | os.PathLike) -> Path:
    """Write a ROS 2 bag folder holding the mission's ``nav_msgs/Path`` on :data:`ROS_TOPIC`.

    The bag is built in a temporary sibling folder and renamed into place, so a
    failure leaves no half-written bag.
    """
    from rosbags.rosbag2 import Writer
    from rosbags.typesys import Stores, get_typestore

    destination = Path(destination)
    if destination.exists():
        raise MissionError(f"{destination} exists; a bag is a folder and is never overwritten")
    destination.parent.mkdir(parents=True, exist_ok=True)
    typestore = get_typestore(Stores.ROS2_HUMBLE)
    message = ros_path_message(mission, typestore)
    staging = Path(tempfile.mkdtemp(prefix=f".{destination.name}.", dir=destination.parent))
    try:
        bag = staging / destination.name
        with Writer(bag, version=8) as writer:
            connection = writer.add_connection(ROS_TOPIC, "nav_msgs/msg/Path", typestore=typestore)
            writer.write(connection, 0, typestore.serialize_cdr(message, "nav_msgs/msg/Path"))
        os.replace(bag, destination)
    finally:
        shutil.rmtree(staging, ignore_errors=True)
    return destination


@dataclass(frozen=True)
class Exporter:
    """A registered mission format.

    Attributes
    ----------
    name : str
    description : str
    suffixes : tuple of str
        Extensions it may be written under (``""``: a folder without one).
    write : callable
        ``write(mission, destination) -> Path``, atomic.
    """

    name: str
    description: str
    suffixes: tuple[str, ...]
    write: Callable[[Mission, Path], Path]


def _text(render: Callable[[Mission], str]) -> Callable[[Mission, Path], Path]:
    return lambda mission, destination: atomic_write_text(destination, render(mission))


EXPORTERS: dict[str, Exporter] = {e.name: e for e in (
    Exporter("csv", "x,y,z waypoints in map metres (with heading, tilt and captures for inspections)", (".csv",),
             _text(to_csv)),
    Exporter("json", "waypoints, times and geodetic points", (".json",), _text(to_json)),
    Exporter("wpl", "QGC WPL 110 for ArduSub", (".waypoints", ".wpl", ".txt"), _text(to_wpl)),
    Exporter("plan", "QGroundControl .plan (submarine)", (".plan",),
             _text(lambda m: json.dumps(to_qgc_plan(m), indent=2) + "\n")),
    Exporter("ros-yaml", "nav_msgs/Path as YAML", (".yaml", ".yml"), _text(to_ros_yaml)),
    Exporter("rosbag", "ROS 2 bag folder", ("",), write_rosbag),
)}
"""The exporter registry: name -> :class:`Exporter`, listed by ``pierguard export --help``."""
FORMATS = tuple(EXPORTERS)


def export(mission: Mission, fmt: str, destination: str | os.PathLike) -> Path:
    """Write ``mission`` as ``fmt`` (a name of :data:`EXPORTERS`) to ``destination`` atomically."""
    exporter = EXPORTERS.get(fmt)
    if exporter is None:
        raise MissionError(f"unknown format {fmt!r}; choose one of {', '.join(FORMATS)}")
    suffix = Path(destination).suffix.lower()
    if suffix not in exporter.suffixes:
        wanted = " or ".join(s or "a folder name without one" for s in exporter.suffixes)
        raise MissionError(f"{destination}: a {fmt} mission is written as {wanted}, not {suffix or 'a name without extension'}")
    return exporter.write(mission, Path(destination))
