"""Missions as ArduSub executes them: the mission items, the vehicle parameters they assume, and their meaning.

Read from ArduPilot's ``AP_Mission`` and ``ArduSub/commands_logic.cpp``:

- A NAV item runs until reached (within ``WPNAV_RADIUS``, a 3-D distance) and, for
  ``NAV_WAYPOINT``, its hold ``p1`` seconds; the vehicle stops at every waypoint.
  ``p2`` (acceptance) and ``p4`` (yaw) are not used by ArduSub.
- The DO items after a NAV item start when that NAV item *completes*, and run while the
  vehicle flies to the next NAV item; those not started when it completes are dropped.
  So every action that must happen at a stop is followed by a ``NAV_LOITER_TIME`` at the
  same point: the shot is taken while the vehicle holds there.
- ``Sub::start_command`` refuses a NAV item whose altitude (frame 3, relative to home at
  the surface) is positive, and reads altitude 0 as "hold the current depth": every
  waypoint here lies below the surface, altitude negative.
- The same check reads the payload of the DO and CONDITION items ArduSub handles itself
  (CONDITION_YAW, DO_MOUNT_CONTROL, ...) as a location and refuses them, so they are not
  written. Heading is set by ``DO_SET_ROI`` (a real location, passing the check: the
  vehicle faces it), tilt by ``DO_GIMBAL_MANAGER_PITCHYAW``, stills by
  ``DO_DIGICAM_CONTROL`` (shoot), video by ``VIDEO_START_CAPTURE`` /
  ``VIDEO_STOP_CAPTURE`` (ArduPilot 4.4 and later): these four AP_Mission runs itself.
  Without an ROI the vehicle faces the next waypoint (``WP_YAW_BEHAVIOR`` 1).
- Mission storage holds :data:`MAX_ITEMS` items besides home on 16 KiB boards (Pixhawk 1,
  Navigator): ``(9842 - 4) / 15`` with ArduSub's storage layout. Longer missions are split
  into parts (:func:`split`), each a file that starts where the last ended.

:func:`mission_items` writes a :class:`~pierguard.mission.mission.Mission` in this
form; :func:`interpret` reads items back the way ArduSub runs them (the simulator flies
that, never the mission JSON); :func:`vehicle_parameters` lists what the mission assumes.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from pierguard.mission.geo import GeoOrigin, from_geodetic, to_geodetic
from pierguard.mission.mission import Mission, MissionError

NAV_WAYPOINT = 16
NAV_LOITER_TIME = 19
DO_SET_ROI = 201
DO_DIGICAM_CONTROL = 203
DO_GIMBAL_MANAGER_PITCHYAW = 1000
VIDEO_START_CAPTURE = 2500
VIDEO_STOP_CAPTURE = 2501
FRAME_GLOBAL = 0
FRAME_MISSION = 2
FRAME_RELATIVE_ALT = 3
NAV_COMMANDS = (NAV_WAYPOINT, NAV_LOITER_TIME)
DO_COMMANDS = (DO_SET_ROI, DO_DIGICAM_CONTROL, DO_GIMBAL_MANAGER_PITCHYAW, VIDEO_START_CAPTURE, VIDEO_STOP_CAPTURE)
KNOWN = NAV_COMMANDS + DO_COMMANDS
MAX_ITEMS = 654
"""Mission items besides home an ArduSub board with 16 KiB of storage keeps (ArduPilot's AP_Mission and storage
layout: 9842 bytes of mission storage, 15 bytes an item, 655 with home)."""
SETTLE_S = 4
"""s held at a stop before a shot or a pass: the turn to the new heading (at most 60 deg/s) and the settle."""
SHOT_S = 2
"""s held while a still is taken."""
ROI_DISTANCE = 50.0
"""m: how far along the wanted heading the region of interest is placed (the vehicle faces it)."""
DEFAULT_RADIUS = 0.5
"""m: the acceptance radius (WPNAV_RADIUS) a mission assumes when its legs allow."""
MIN_RADIUS = 0.1
"""m: the smallest acceptance radius written; legs shorter than it are merged away."""


@dataclass(frozen=True)
class Item:
    """One MAVLink mission item: ``command``, ``frame``, ``params`` (p1..p4), ``x, y, z`` (lat, lon in degrees and
    altitude in metres for items with a location, else p5..p7)."""

    command: int
    frame: int
    params: tuple[float, float, float, float]
    x: float
    y: float
    z: float


def stored(geodetic: np.ndarray) -> np.ndarray:
    """Latitude, longitude and altitude (k, 3) as ArduPilot stores a mission item's location: degrees in units of
    1e-7 (``MISSION_ITEM_INT``), altitude in centimetres."""
    geodetic = np.asarray(geodetic, dtype=np.float64).reshape(-1, 3)
    return np.column_stack([np.round(geodetic[:, :2], 7), np.round(geodetic[:, 2], 2)])


def stored_waypoints(mission: Mission) -> np.ndarray:
    """The mission's waypoints (k, 3), map metres, where ArduPilot will hold them (:func:`stored`)."""
    return from_geodetic(stored(mission.geodetic()), mission.origin)


def _nav(command: int, lat: float, lon: float, alt: float, p1: float = 0.0) -> Item:
    return Item(command, FRAME_RELATIVE_ALT, (float(p1), 0.0, 0.0, 0.0), float(lat), float(lon), float(alt))


def _do(command: int, p1: float = 0.0, p2: float = 0.0, p3: float = 0.0, p4: float = 0.0, x: float = 0.0,
        y: float = 0.0, z: float = 0.0) -> Item:
    return Item(command, FRAME_MISSION, (float(p1), float(p2), float(p3), float(p4)), float(x), float(y), float(z))


def acceptance_radius(mission: Mission) -> float:
    """WPNAV_RADIUS (m) the mission assumes: :data:`DEFAULT_RADIUS`, or less where a leg is shorter (never below
    :data:`MIN_RADIUS`)."""
    legs = np.linalg.norm(np.diff(mission.waypoints, axis=0), axis=1)
    legs = legs[legs >= MIN_RADIUS]  # shorter ones are no legs (:func:`mission_items`)
    shortest = float(legs.min()) if len(legs) else DEFAULT_RADIUS
    return float(max(MIN_RADIUS, min(DEFAULT_RADIUS, 0.9 * shortest)))


def mission_items(mission: Mission) -> list[Item]:
    """The mission as ArduSub items after home (see the module notes).

    A waypoint within :data:`MIN_RADIUS` of the one flown to before it gets no NAV item of its own: its actions
    happen at that stop, so that no leg is shorter than the acceptance radius.

    Raises
    ------
    MissionError
        When a waypoint lies at or above the surface.
    """
    geo = stored(mission.geodetic())
    if np.any(geo[:, 2] >= 0):
        k = int(np.flatnonzero(geo[:, 2] >= 0)[0])
        raise MissionError(f"waypoint {k} lies {geo[k, 2]:.3f} m above the surface: ArduSub refuses a positive altitude "
                           "and reads 0 as 'hold the current depth'; keep every waypoint below the surface")
    n = len(geo)
    yaw = mission.headings()
    tilt = np.zeros(n) if mission.tilt is None else np.asarray(mission.tilt)
    capture = np.zeros(n, dtype=bool) if mission.capture is None else np.asarray(mission.capture)
    video = np.zeros(n - 1, dtype=bool) if mission.video is None else np.asarray(mission.video)
    roi = mission.waypoints[:, :2] + ROI_DISTANCE * np.column_stack([np.cos(yaw), np.sin(yaw)])
    roi_geo = stored(to_geodetic(np.column_stack([roi, mission.waypoints[:, 2]]), mission.origin))
    items: list[Item] = []
    recording = aimed = False
    pitch = 0.0  # the camera tilt last set
    aims = capture.copy()  # waypoints where the vehicle is aimed before an action
    aims[:-1] |= video & ~np.r_[False, video[:-1]]
    stop = 0  # the waypoint the vehicle last flew to
    for i in range(n):
        if i == 0 or np.linalg.norm(mission.waypoints[i] - mission.waypoints[stop]) >= MIN_RADIUS:  # 0: dive to it
            items.append(_nav(NAV_WAYPOINT, *geo[i]))
            stop = i
        lat, lon, alt = geo[stop]  # a waypoint closer than MIN_RADIUS to the stop is that stop: no leg to it
        starts_pass = i < n - 1 and video[i]
        if capture[i] or (starts_pass and not recording):
            items.append(Item(DO_SET_ROI, FRAME_RELATIVE_ALT, (0.0, 0.0, 0.0, 0.0), *map(float, roi_geo[i])))
            if tilt[i] != pitch:
                items.append(_do(DO_GIMBAL_MANAGER_PITCHYAW, float(np.degrees(tilt[i])), 0.0, 0.0, 0.0))
                pitch = tilt[i]
            items.append(_nav(NAV_LOITER_TIME, lat, lon, alt, SETTLE_S))
            aimed = True
            if capture[i]:
                items.append(_do(DO_DIGICAM_CONTROL, x=1))
                items.append(_nav(NAV_LOITER_TIME, lat, lon, alt, SHOT_S))
            if starts_pass:
                items.append(_do(VIDEO_START_CAPTURE))
                recording = True
        elif recording and starts_pass:  # the next leg of the same pass: a new heading as it begins
            items.append(Item(DO_SET_ROI, FRAME_RELATIVE_ALT, (0.0, 0.0, 0.0, 0.0), *map(float, roi_geo[i])))
            if tilt[i] != pitch:
                items.append(_do(DO_GIMBAL_MANAGER_PITCHYAW, float(np.degrees(tilt[i])), 0.0, 0.0, 0.0))
                pitch = tilt[i]
        if recording and not starts_pass:
            items.append(_do(VIDEO_STOP_CAPTURE))
            recording = False
        if aimed and not starts_pass and i < n - 1 and not aims[i + 1]:  # a transit follows: face the way again
            items.append(Item(DO_SET_ROI, FRAME_RELATIVE_ALT, (0.0, 0.0, 0.0, 0.0), 0.0, 0.0, 0.0))
            aimed = False
    if items and items[-1].command not in NAV_COMMANDS:  # a DO item after the last NAV item may never run
        lat, lon, alt = geo[-1]
        items.append(_nav(NAV_LOITER_TIME, lat, lon, alt, 1))
    return items


def split(items: list[Item], limit: int = MAX_ITEMS) -> list[list[Item]]:
    """The items in parts of at most ``limit`` each, cut only before a ``NAV_WAYPOINT`` that begins a transfer (so
    no still or pass is cut); each part after the first begins at the point where the one before ended."""
    if len(items) <= limit:
        return [items]
    parts, start = [], 0
    while len(items) - start > limit:
        cut = None
        for k in range(start + limit - 1, start, -1):  # the last cut point that fits, leaving room for the lead-in
            if items[k].command == NAV_WAYPOINT and _free_between(items, k):
                cut = k
                break
        if cut is None:
            raise MissionError(f"no place to split the mission into parts of {limit} items without cutting a pass")
        parts.append(items[start:cut])
        lead = _last_nav(items, cut)
        items = items[:cut] + [lead] + items[cut:]
        start = cut
    parts.append(items[start:])
    return parts


def _free_between(items: list[Item], k: int) -> bool:
    """Whether no pass is recording and no region of interest is set when NAV item ``k`` starts."""
    recording = aimed = False
    for item in items[:k]:
        if item.command == VIDEO_START_CAPTURE:
            recording = True
        elif item.command == VIDEO_STOP_CAPTURE:
            recording = False
        elif item.command == DO_SET_ROI:
            aimed = (item.x, item.y) != (0.0, 0.0)
    return not recording and not aimed


def _last_nav(items: list[Item], k: int) -> Item:
    previous = next(item for item in reversed(items[:k]) if item.command in NAV_COMMANDS)
    return Item(NAV_WAYPOINT, FRAME_RELATIVE_ALT, (0.0, 0.0, 0.0, 0.0), previous.x, previous.y, previous.z)


FAILSAFE_PARAMETERS = {"FS_GCS_ENABLE": 1, "FS_PILOT_INPUT": 0, "FS_EKF_ACTION": 1}
"""The failsafe parameters PierGuard's missions are flown with (see :func:`vehicle_parameters`)."""


def vehicle_parameters(mission: Mission, radius: float) -> dict[str, float]:
    """ArduSub parameters the mission assumes, name -> value (their units: cm, cm/s)."""
    speed = float(mission.speed)
    return {
        "WPNAV_RADIUS": round(100.0 * radius, 1),  # cm: a waypoint is reached within it (3-D)
        "WPNAV_SPEED": round(100.0 * speed, 1),  # cm/s: horizontal speed between waypoints
        "WPNAV_SPEED_UP": round(100.0 * speed, 1),  # cm/s: climb rate (column passes are flown at the same speed)
        "WPNAV_SPEED_DN": round(100.0 * speed, 1),  # cm/s: descent rate
        "WP_YAW_BEHAVIOR": 1,  # face the next waypoint unless a region of interest is set
        "MIS_RESTART": 0,  # resume where the mission stopped when AUTO is entered again
        # A lost tether under a deck: ArduSub's default (2, disarm) floats the vehicle up into the deck, depth hold (3)
        # lets the current carry it into a pile, surface (4) climbs into the deck; warn only (1) flies the planned,
        # collision-free mission on to its end, where AUTO holds position (see pierguard.sim.failsafe).
        # FS_PILOT_INPUT 0: no joystick input is sent during an AUTO mission, do not disarm for its absence;
        # FS_EKF_ACTION 1: a bad estimate warns the pilot (disarming under a deck floats into it)
        **FAILSAFE_PARAMETERS,
        "MNT1_TYPE": 1,  # the camera's tilt servo mount
        "CAM1_TYPE": 5,  # MAVLink camera trigger: a companion (BlueOS) takes the still on DO_DIGICAM_CONTROL
    }


@dataclass
class FlightPlan:
    """What ArduSub does with a list of items, in map metres.

    Attributes
    ----------
    targets : ndarray (m, 3)
        The NAV items' points in order (holds repeat their point).
    hold : ndarray (m,)
        Seconds held at each once reached.
    heading : list of ndarray or None
        The region of interest (2,) map metres faced while flying to and holding at each target, or None (face the
        next target).
    tilt : ndarray (m,)
        Camera tilt (radians) while flying to and holding at each.
    events : list of tuple
        ``(target index, kind, when)``: ``kind`` ``"still"``, ``"video-start"`` or ``"video-stop"``; ``when``
        ``"start"`` (as the target's NAV item starts).
    """

    targets: np.ndarray
    hold: np.ndarray
    heading: list
    tilt: np.ndarray
    events: list = field(default_factory=list)


def interpret(items: list[Item], origin: GeoOrigin) -> FlightPlan:
    """The flight ArduSub makes of ``items`` (home excluded; see the module notes): DO items take effect when the
    NAV item before them completes, that is as the next NAV item starts.

    Raises
    ------
    MissionError
        For a command ArduSub or this reading does not know, or a NAV item at or above the surface.
    """
    targets, hold, heading, tilt, events = [], [], [], [], []
    roi, pitch = None, 0.0
    pending: list[Item] = []
    for number, item in enumerate(items, start=1):
        if item.command not in KNOWN:
            raise MissionError(f"item {number}: command {item.command} is not one this mission reader knows "
                               f"({', '.join(map(str, KNOWN))})")
        if item.command in NAV_COMMANDS:
            if item.frame != FRAME_RELATIVE_ALT:
                raise MissionError(f"item {number}: a NAV item in frame {item.frame}; ArduSub needs frame 3 (altitude "
                                   "relative to home)")
            if item.z >= 0:
                raise MissionError(f"item {number}: altitude {item.z:g} m; ArduSub refuses a positive altitude and reads 0 "
                                   "as 'hold the current depth'")
            index = len(targets)
            for do in pending:  # they start as this NAV item starts
                if do.command == DO_SET_ROI:
                    roi = None if (do.x, do.y) == (0.0, 0.0) else from_geodetic(np.array([[do.x, do.y, do.z]]),
                                                                               origin)[0, :2]
                elif do.command == DO_GIMBAL_MANAGER_PITCHYAW:
                    pitch = np.radians(do.params[0])
                elif do.command == DO_DIGICAM_CONTROL:
                    events.append((index, "still", "start"))
                elif do.command == VIDEO_START_CAPTURE:
                    events.append((index, "video-start", "start"))
                elif do.command == VIDEO_STOP_CAPTURE:
                    events.append((index, "video-stop", "start"))
            pending = []
            point = from_geodetic(np.array([[item.x, item.y, item.z]]), origin)[0]
            if item.command == NAV_LOITER_TIME and (item.x, item.y) == (0.0, 0.0):
                point = targets[-1] if targets else point
            targets.append(point)
            hold.append(float(item.params[0]))
            heading.append(None if roi is None else roi.copy())
            tilt.append(pitch)
        else:
            pending.append(item)
    if not targets:
        raise MissionError("the mission has no NAV item to fly")
    return FlightPlan(np.array(targets), np.array(hold), heading, np.array(tilt), events)
