"""A run on disk: the state CSV, the IMU CSV, events, a summary and a MAVLink telemetry log (``.tlog``).

The ``.tlog`` is what QGroundControl and MAVProxy record: each MAVLink 2 packet
preceded by its receive time, a big-endian 64-bit count of microseconds since the
Unix epoch. The vehicle speaks as ArduSub does (system 1, component 1, HEARTBEAT with
``MAV_TYPE_SUBMARINE``); rates follow ArduSub's stream groups at the values of
:data:`RATES`. Times start at :data:`EPOCH` so that the same seed gives the same file.

A run folder is written whole into a temporary sibling and renamed into place, so an
interrupted run leaves no half-written log.
"""

from __future__ import annotations

import io
import json
import os
import shutil
import struct
from pathlib import Path

import numpy as np

from pierguard.errors import PierGuardError
from pierguard.mission.geo import to_geodetic
from pierguard.sim.frames import ned_to_enu, rotation
from pierguard.sim.run import MODES, SimRun
from pierguard.sim.vehicle import GRAVITY

EPOCH = 1_767_225_600.0
"""s: 2026-01-01T00:00:00Z, the start time written into logs."""
RATES = {"HEARTBEAT": 1.0, "ATTITUDE": 10.0, "SCALED_IMU2": 25.0, "SCALED_PRESSURE": 5.0, "LOCAL_POSITION_NED": 5.0,
         "GLOBAL_POSITION_INT": 5.0}
"""Hz of each message (ArduSub's SRn_EXTRA1, SRn_RAW_SENS, SRn_POSITION groups)."""
ARDUSUB_MODE = {"mission": 3, "escape": 9, "done": 9}
"""ArduSub custom modes: 3 AUTO, 9 SURFACE."""
FILES = ("state.csv", "imu.csv", "events.json", "summary.json", "run.tlog")
STATE_COLUMNS = ("t,x,y,z,roll,pitch,yaw,u,v,w,p,q,r," + ",".join(f"thrust{i + 1}" for i in range(8))
                 + ",cross_track,mode").split(",")
IMU_COLUMNS = ["t", "xacc", "yacc", "zacc", "xgyro", "ygyro", "zgyro", "pressure_mbar", "depth_m", "heading_rad"]


def _csv(columns: list[str], rows: np.ndarray) -> bytes:
    buffer = io.StringIO()
    buffer.write(",".join(columns) + "\n")
    np.savetxt(buffer, rows, fmt="%.9g", delimiter=",")
    return buffer.getvalue().encode()


def _every(times: np.ndarray, rate: float) -> np.ndarray:
    """Indices of the samples that start each 1/rate window."""
    slots = np.floor(times * rate + 1e-9).astype(np.int64)
    return np.flatnonzero(np.r_[True, np.diff(slots) > 0])


def tlog_bytes(run: SimRun) -> bytes:
    """The run as a MAVLink 2 telemetry log (see the module notes)."""
    from pymavlink.dialects.v20 import ardupilotmega as mavlink

    mav = mavlink.MAVLink(None, srcSystem=1, srcComponent=1)
    records: list[tuple[float, int, bytes]] = []
    t, state = run.time, run.state

    def add(when: float, message) -> None:
        records.append((when, len(records), message.pack(mav)))


    def boot(i: int) -> int:
        return int(round(1000 * t[i]))

    for i in _every(t, RATES["HEARTBEAT"]):
        mode = MODES[run.mode[i]]
        add(t[i], mav.heartbeat_encode(mavlink.MAV_TYPE_SUBMARINE, mavlink.MAV_AUTOPILOT_ARDUPILOTMEGA,
                                       mavlink.MAV_MODE_FLAG_SAFETY_ARMED | mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED,
                                       ARDUSUB_MODE[mode], mavlink.MAV_STATE_ACTIVE))
    for i in _every(t, RATES["ATTITUDE"]):
        s = state[i]
        add(t[i], mav.attitude_encode(boot(i), *map(float, s[3:6]), *map(float, s[9:12])))
    imu = run.imu
    for i in _every(t, RATES["SCALED_IMU2"]):
        acc = np.nan_to_num(imu[i, :3] / GRAVITY * 1000.0, nan=0.0)
        gyro = np.nan_to_num(imu[i, 3:6] * 1000.0, nan=0.0)
        add(t[i], mav.scaled_imu2_encode(boot(i), *(int(round(v)) for v in acc), *(int(round(v)) for v in gyro), 0, 0, 0))
    for i in _every(t, RATES["SCALED_PRESSURE"]):
        add(t[i], mav.scaled_pressure_encode(boot(i), float(imu[i, 6]) if np.isfinite(imu[i, 6]) else 0.0, 0.0, 1500))
    velocity_ned = np.array([rotation(*s[3:6]) @ s[6:9] for s in state])
    for i in _every(t, RATES["LOCAL_POSITION_NED"]):
        add(t[i], mav.local_position_ned_encode(boot(i), *map(float, state[i, :3]), *map(float, velocity_ned[i])))
    origin = run.route.origin
    if origin is not None:
        geodetic = to_geodetic(ned_to_enu(state[:, :3]), origin)
        for i in _every(t, RATES["GLOBAL_POSITION_INT"]):
            lat, lon, alt = geodetic[i]
            heading = int(round(np.degrees(state[i, 5]) % 360 * 100))
            add(t[i], mav.global_position_int_encode(boot(i), int(round(lat * 1e7)), int(round(lon * 1e7)),
                                                     int(round(alt * 1000)), int(round(alt * 1000)),
                                                     *(int(round(v * 100)) for v in velocity_ned[i]), heading))
    for event in run.events:
        severity = mavlink.MAV_SEVERITY_CRITICAL if event.kind.startswith(("trigger", "contact")) else mavlink.MAV_SEVERITY_WARNING
        add(event.time, mav.statustext_encode(severity, f"{event.kind}: {event.message}"[:50].encode()))
    records.sort()
    out = bytearray()
    for when, _, packet in records:
        out += struct.pack(">Q", int(round((EPOCH + when) * 1e6))) + packet
    return bytes(out)


def check_run_dir(destination: Path) -> None:
    """Refuse an output folder that holds files other than a previous run's, or is a file."""
    if destination.exists() and not destination.is_dir():
        raise PierGuardError(f"{destination}: is a file; the run is written to a folder")
    if destination.is_dir():
        other = sorted(p.name for p in destination.iterdir() if p.name not in FILES)
        if other:
            raise PierGuardError(f"{destination}: holds other files ({other[0]}, ...); give an empty or new folder")


def write_run(run: SimRun, destination: str | os.PathLike) -> Path:
    """Write the run's files into folder ``destination``, replacing a previous run there, all or nothing."""
    destination = Path(destination)
    check_run_dir(destination)
    destination.parent.mkdir(parents=True, exist_ok=True)
    staging = destination.with_name(f".{destination.name}.partial-{os.getpid()}")
    shutil.rmtree(staging, ignore_errors=True)
    staging.mkdir()
    try:
        positions = run.position
        angles = run.state[:, 3:20]
        rows = np.column_stack([run.time, positions, angles, run.cross_track, run.mode])
        (staging / "state.csv").write_bytes(_csv(STATE_COLUMNS, rows))
        (staging / "imu.csv").write_bytes(_csv(IMU_COLUMNS, np.column_stack([run.time, run.imu])))
        (staging / "events.json").write_text(json.dumps([e.to_dict() for e in run.events], indent=2) + "\n")
        summary = run.summary()
        if run.escape is not None:
            summary["escape_route"] = np.round(run.escape, 4).tolist()
        (staging / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
        (staging / "run.tlog").write_bytes(tlog_bytes(run))
        previous = destination.with_name(f".{destination.name}.old-{os.getpid()}")
        if destination.exists():
            destination.rename(previous)
        staging.rename(destination)
        shutil.rmtree(previous, ignore_errors=True)
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    return destination


def read_run(folder: str | os.PathLike) -> dict:
    """A run folder's trajectory, cross-track error and events.

    Returns
    -------
    dict
        ``time`` (n,), ``position`` (n, 3) map metres, ``cross_track`` (n,), ``events`` (list of dict).
    """
    folder = Path(folder)
    state_file = folder / "state.csv"
    if not state_file.is_file():
        raise PierGuardError(f"{folder}: not a simulation run (no state.csv); write one with 'pierguard simulate'")
    try:
        table = np.loadtxt(state_file, delimiter=",", skiprows=1, ndmin=2)
        events = json.loads((folder / "events.json").read_text()) if (folder / "events.json").exists() else []
    except (ValueError, json.JSONDecodeError):
        raise PierGuardError(f"{folder}: the run's files are damaged") from None
    if table.shape[1] != len(STATE_COLUMNS) or not len(table):
        raise PierGuardError(f"{state_file}: not a PierGuard state file")
    column = {name: i for i, name in enumerate(STATE_COLUMNS)}
    return {"time": table[:, 0], "position": table[:, 1:4], "cross_track": table[:, column["cross_track"]],
            "events": events}
