"""Mission formats: CSV, JSON, QGC WPL 110, QGroundControl ``.plan``, ROS ``nav_msgs/Path``.

QGC WPL 110 (plain-text missions, read by ArduSub and QGroundControl)
    Tab-separated items ``index current frame command p1 p2 p3 p4 lat lon alt
    autocontinue``. Item 0 is home at the first waypoint's position on the surface
    (frame 0, altitude 0); the rest are :func:`pierguard.mission.ardusub.mission_items`:
    waypoints in frame 3 (altitude relative to home, negative under water), the holds,
    headings (regions of interest), camera tilts, stills and video passes written as
    ArduSub runs them; latitude and longitude carry 7 decimals and altitude 2, what
    ArduPilot stores (``MISSION_ITEM_INT``: 1e-7 degrees, about 1.1 cm), so the file
    and the vehicle hold the same points and the route is re-checked on those.
QGroundControl ``.plan``
    JSON with ``fileType`` "Plan", a mission of version 2 with ``vehicleType`` 12
    (MAV_TYPE_SUBMARINE), ``firmwareType`` 3 (ArduPilot), the home position and one
    ``SimpleItem`` per item (``params`` p1..p7, 0 where unused: ArduPilot refuses NaN).
ArduSub parameters
    Beside a WPL or ``.plan`` mission, a ``.param`` file (``NAME,VALUE`` lines, as
    ArduPilot's ground stations load them) with every vehicle parameter the mission
    assumes (:func:`pierguard.mission.ardusub.vehicle_parameters`). A mission over
    :data:`~pierguard.mission.ardusub.MAX_ITEMS` items is written as parts
    ``NAME-1.waypoints``, ``NAME-2.waypoints``, ..., each starting where the last ended.
ROS ``nav_msgs/Path``.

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
from pierguard.mission.ardusub import (
    NAV_COMMANDS,
    Item,
    acceptance_radius,
    mission_items,
    split,
    vehicle_parameters,
)
from pierguard.mission.mission import Mission, MissionError
from pierguard.mission.plan_io import path_csv
from pierguard.registry import Registry

MAV_CMD_NAV_WAYPOINT = 16
MAV_FRAME_GLOBAL = 0
MAV_TYPE_SUBMARINE = 12
MAV_AUTOPILOT_ARDUPILOTMEGA = 3
ROS_TOPIC = "/pierguard/path"


def to_csv(mission: Mission) -> str:
    """The waypoints as ``x,y,z`` CSV; missions with headings add ``yaw_deg`` (compass), ``tilt_deg``, ``capture`` and
    ``video_to_next`` (recording on the leg to the next waypoint)."""
    if mission.yaw is None:
        return path_csv(mission.waypoints)
    tilt = np.degrees(mission.tilt) if mission.tilt is not None else np.zeros(len(mission.waypoints))
    capture = mission.capture if mission.capture is not None else np.zeros(len(mission.waypoints), dtype=bool)
    video = np.r_[mission.video if mission.video is not None else np.zeros(len(mission.waypoints) - 1, bool), False]
    lines = ["x,y,z,yaw_deg,tilt_deg,capture,video_to_next"]
    for (x, y, z), yaw, t, c, v in zip(mission.waypoints, compass_degrees(mission.yaw), tilt, capture, video):
        lines.append(f"{x:.6f},{y:.6f},{z:.6f},{yaw:.6f},{t:.6f},{int(c)},{int(v)}")
    return "\n".join(lines) + "\n"


def to_json(mission: Mission) -> str:
    """The mission as JSON: waypoints in metres, yaw, tilt and captures where it has them, and geodetic points when
    it has an origin."""
    data = {"name": mission.name, "frame_id": mission.frame_id, "speed": mission.speed,
            "acceptance_radius": mission.acceptance_radius, "waypoints": mission.waypoints.tolist(),
            "times_s": mission.times().tolist()}
    for name in ("yaw", "tilt", "capture", "video"):
        if getattr(mission, name) is not None:
            data[name] = getattr(mission, name).tolist()
    if mission.origin is not None:
        data["geo_origin"] = mission.origin.to_dict()
        data["geodetic"] = mission.geodetic().tolist()
    return json.dumps(data, indent=1) + "\n"


def compass_degrees(yaw: np.ndarray) -> np.ndarray:
    """Map yaw (radians from east, anticlockwise) as a compass heading in degrees [0, 360), clockwise from north."""
    return np.round((90.0 - np.degrees(yaw)) % 360.0, 6) % 360.0


def _home(mission: Mission) -> Item:
    geo = mission.geodetic()
    return Item(MAV_CMD_NAV_WAYPOINT, MAV_FRAME_GLOBAL, (0.0, 0.0, 0.0, 0.0), float(geo[0, 0]), float(geo[0, 1]), 0.0)


def wpl_text(home: Item, items: list[Item]) -> str:
    """Items after ``home`` as QGC WPL 110 text."""
    lines = ["QGC WPL 110"]
    for i, item in enumerate([home, *items]):
        lines.append("\t".join([str(i), "1" if i == 0 else "0", str(item.frame), str(item.command),
                                 *(f"{v:.6f}" for v in item.params), f"{item.x:.7f}", f"{item.y:.7f}",
                                 f"{item.z:.2f}", "1"]))
    return "\n".join(lines) + "\n"


def read_wpl(text: str) -> tuple[Item, list[Item]]:
    """Home and the items of QGC WPL 110 text.

    Raises
    ------
    MissionError
        When the text is not QGC WPL 110.
    """
    lines = [line for line in text.splitlines() if line.strip()]
    if not lines or not lines[0].startswith("QGC WPL 110"):
        raise MissionError("not a QGC WPL 110 mission (its first line must be 'QGC WPL 110')")
    items = []
    for number, line in enumerate(lines[1:]):
        fields = line.split("\t")
        try:
            if len(fields) != 12 or int(fields[0]) != number:
                raise ValueError
            values = [float(v) for v in fields[4:11]]
            items.append(Item(int(fields[3]), int(fields[2]), tuple(values[:4]), *values[4:]))
        except ValueError:
            raise MissionError(f"mission line {number + 2}: not 12 tab-separated fields numbered {number}") from None
    if not items:
        raise MissionError("the mission has no items")
    return items[0], items[1:]


def _plan_item(index: int, item: Item) -> dict:
    entry = {"type": "SimpleItem", "autoContinue": True, "command": item.command, "doJumpId": index,
             "frame": item.frame, "params": [*item.params, round(item.x, 9), round(item.y, 9), round(item.z, 6)]}
    if item.command in NAV_COMMANDS:
        entry.update({"AMSLAltAboveTerrain": None, "Altitude": round(item.z, 6), "AltitudeMode": 1})
    return entry


def plan_document(mission: Mission, home: Item, items: list[Item]) -> dict:
    """Items after ``home`` as a QGroundControl ``.plan`` object."""
    return {
        "fileType": "Plan", "version": 1, "groundStation": "QGroundControl",
        "geoFence": {"circles": [], "polygons": [], "version": 2},
        "rallyPoints": {"points": [], "version": 2},
        "mission": {"version": 2, "firmwareType": MAV_AUTOPILOT_ARDUPILOTMEGA, "vehicleType": MAV_TYPE_SUBMARINE,
                    "cruiseSpeed": mission.speed, "hoverSpeed": mission.speed, "globalPlanAltitudeMode": 1,
                    "plannedHomePosition": [round(home.x, 9), round(home.y, 9), 0],
                    "items": [_plan_item(i, item) for i, item in enumerate(items, start=1)]},
    }


def read_qgc_plan(document: dict) -> tuple[Item, list[Item]]:
    """Home and the items of a QGroundControl ``.plan`` object.

    Raises
    ------
    MissionError
        When it is not a plan of simple items.
    """
    try:
        mission = document["mission"]
        lat, lon = mission["plannedHomePosition"][:2]
        home = Item(MAV_CMD_NAV_WAYPOINT, MAV_FRAME_GLOBAL, (0.0, 0.0, 0.0, 0.0), float(lat), float(lon), 0.0)
        items = []
        for number, entry in enumerate(mission["items"], start=1):
            if entry.get("type") != "SimpleItem":
                raise MissionError(f"plan item {number} is a {entry.get('type')!r}; only simple items are flown")
            p = [0.0 if v is None else float(v) for v in entry["params"]]
            items.append(Item(int(entry["command"]), int(entry["frame"]), tuple(p[:4]), p[4], p[5], p[6]))
    except (KeyError, TypeError, ValueError, IndexError):
        raise MissionError("not a QGroundControl .plan mission (fileType Plan with mission items)") from None
    return home, items


MISSION_SUFFIXES = (".waypoints", ".wpl", ".txt", ".plan")
"""Suffixes of the mission files ArduSub flies (QGC WPL 110 and QGroundControl plans)."""


def read_mission_file(path: Path) -> tuple[Item, list[Item], dict[str, float]]:
    """Home, the items and the parameters of an exported mission (the ``.param`` file beside it, if any).

    Raises
    ------
    MissionError
        When the file is not a mission of a known kind.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in MISSION_SUFFIXES:
        raise MissionError(f"{path}: a mission file is one of {', '.join(MISSION_SUFFIXES)}")
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise MissionError(f"{path}: cannot be read ({exc.__class__.__name__})") from None
    if suffix == ".plan":
        try:
            home, items = read_qgc_plan(json.loads(text))
        except json.JSONDecodeError:
            raise MissionError(f"{path}: not a QGroundControl .plan (not JSON)") from None
    else:
        home, items = read_wpl(text)
    beside = path.with_suffix(".param")
    stem, _, part = path.stem.rpartition("-")
    if not beside.is_file() and stem and part.isdigit():  # a part of a split mission: the parameters are the whole's
        beside = path.with_name(f"{stem}.param")
    return home, items, read_params(beside)


def read_params(path: Path) -> dict[str, float]:
    """``NAME,VALUE`` parameters of a ``.param`` file (an empty dict where there is none)."""
    if not path.is_file():
        return {}
    values = {}
    for line in path.read_text(encoding="utf-8").splitlines():
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        name, _, value = line.replace("\t", ",").replace(" ", ",").partition(",")
        try:
            values[name] = float(value.split(",")[-1])
        except ValueError:
            raise MissionError(f"{path}: bad parameter line {line!r}") from None
    return values


def param_text(parameters: dict[str, float]) -> str:
    """ArduPilot parameters as ``NAME,VALUE`` lines."""
    lines = ["# ArduSub parameters this mission assumes (load them before flying it)"]
    lines += [f"{name},{value:g}" for name, value in parameters.items()]
    return "\n".join(lines) + "\n"


def ardusub_parts(mission: Mission) -> tuple[Item, list[list[Item]], dict[str, float]]:
    """Home, the items in parts of at most :data:`~pierguard.mission.ardusub.MAX_ITEMS`, and the parameters."""
    items = mission_items(mission)
    return _home(mission), split(items), vehicle_parameters(mission, acceptance_radius(mission))


def part_names(destination: Path, count: int) -> list[Path]:
    """``destination`` for one part, else ``NAME-1.ext`` .. ``NAME-count.ext`` beside it."""
    if count == 1:
        return [destination]
    return [destination.with_name(f"{destination.stem}-{k}{destination.suffix}") for k in range(1, count + 1)]


def write_ardusub(render: Callable[[Mission, Item, list[Item]], str]) -> Callable[[Mission, Path], Path]:
    """A writer of ArduSub missions: the mission (or its parts, ``NAME-1.ext``, ...) and ``NAME.param`` beside it."""

    def write(mission: Mission, destination: Path) -> Path:
        home, parts, parameters = ardusub_parts(mission)
        names = part_names(destination, len(parts))
        for name, part in zip(names, parts):
            atomic_write_text(name, render(mission, home, part))
        atomic_write_text(destination.with_suffix(".param"), param_text(parameters))
        return names[0]

    return write


def _quaternions(mission: Mission) -> np.ndarray:
    half = mission.headings() / 2.0
    return np.column_stack([np.zeros_like(half), np.zeros_like(half), np.sin(half), np.cos(half)])


def _stamp(seconds: float) -> tuple[int, int]:
    whole = int(np.floor(seconds))
    return whole, int(round((seconds - whole) * 1e9))


def to_ros_yaml(mission: Mission) -> str:
    """The mission as a ``nav_msgs/Path`` message in YAML, written by ruamel.yaml (``io`` extra) in the layout
    ``ros2 topic echo`` prints; floats keep their shortest exact form, and a frame id is quoted where YAML needs it."""
    import io

    from ruamel.yaml import YAML

    poses = []
    for (x, y, z), (qx, qy, qz, qw), t in zip(mission.waypoints.tolist(), _quaternions(mission).tolist(), mission.times()):
        sec, nanosec = _stamp(t)
        poses.append({"header": {"stamp": {"sec": sec, "nanosec": nanosec}, "frame_id": mission.frame_id},
                      "pose": {"position": {"x": x, "y": y, "z": z},
                               "orientation": {"x": qx, "y": qy, "z": qz, "w": qw}}})
    message = {"header": {"stamp": {"sec": 0, "nanosec": 0}, "frame_id": mission.frame_id}, "poses": poses}
    writer = YAML(typ="rt")
    writer.default_flow_style = False
    writer.indent(mapping=2, sequence=2, offset=0)
    text = io.StringIO()
    writer.dump(message, text)
    return text.getvalue()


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
    ardusub : bool
        Whether it writes ArduSub items, in parts of at most ``MAX_ITEMS`` and with the ``.param`` file.
    """

    name: str
    description: str
    suffixes: tuple[str, ...]
    write: Callable[[Mission, Path], Path]
    ardusub: bool = False


def _text(render: Callable[[Mission], str]) -> Callable[[Mission, Path], Path]:
    return lambda mission, destination: atomic_write_text(destination, render(mission))


EXPORTERS: Registry[Exporter] = Registry("exporter", (
    Exporter("csv", "x,y,z waypoints in map metres (with heading, tilt and captures for inspections)", (".csv",),
             _text(to_csv)),
    Exporter("json", "waypoints, times and geodetic points", (".json",), _text(to_json)),
    Exporter("wpl", "QGC WPL 110 for ArduSub, with its .param file", (".waypoints", ".wpl", ".txt"),
             write_ardusub(lambda m, home, items: wpl_text(home, items)), ardusub=True),
    Exporter("plan", "QGroundControl .plan (submarine), with its .param file", (".plan",),
             write_ardusub(lambda m, home, items: json.dumps(plan_document(m, home, items), indent=2) + "\n"),
             ardusub=True),
    Exporter("ros-yaml", "nav_msgs/Path as YAML", (".yaml", ".yml"), _text(to_ros_yaml)),
    Exporter("rosbag", "ROS 2 bag folder", ("",), write_rosbag),
))
"""The exporter registry: name -> :class:`Exporter`, listed by ``pierguard export --help`` and ``pierguard list``."""
FORMATS = tuple(EXPORTERS)


def export(mission: Mission, fmt: str, destination: str | os.PathLike) -> Path:
    """Write ``mission`` as ``fmt`` (a name of :data:`EXPORTERS`) to ``destination`` atomically."""
    exporter = EXPORTERS.get(fmt, None)
    if exporter is None:
        raise MissionError(f"unknown format {fmt!r}; choose one of {', '.join(EXPORTERS)}")
    suffix = Path(destination).suffix.lower()
    if suffix not in exporter.suffixes:
        wanted = " or ".join(s or "a folder name without one" for s in exporter.suffixes)
        raise MissionError(f"{destination}: a {fmt} mission is written as {wanted}, not {suffix or 'a name without extension'}")
    return exporter.write(mission, Path(destination))


def written_files(mission: Mission, fmt: str, destination: str | os.PathLike) -> list[Path]:
    """The files :func:`export` writes for ``mission`` as ``fmt`` at ``destination``: the parts of an ArduSub mission
    (``NAME-1.ext``, ...) and its ``NAME.param``, else ``destination`` alone."""
    destination = Path(destination)
    if not EXPORTERS[fmt].ardusub:
        return [destination]
    return part_names(destination, len(ardusub_parts(mission)[1])) + [destination.with_suffix(".param")]
