"""IMU time series from the logs a marine user has: a run folder, a CSV, a MAVLink ``.tlog`` or a dataflash ``.bin``.

Every reader returns the same :class:`ImuSeries`: time in seconds from the first
sample, specific force in m/s^2 and angular rate in rad/s, body axes. MAVLink IMU
messages carry milli-g and milli-radians per second (``SCALED_IMU*``, ``RAW_IMU`` as
ArduPilot fills it); dataflash ``IMU`` messages carry SI units (``AccX``, ``GyrX``,
``TimeUS``; the first IMU instance is read).
"""

from __future__ import annotations

import contextlib
import io
import os
import struct
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pierguard.errors import PierGuardError
from pierguard.sim.sensors import IMU_FIELDS
from pierguard.sim.vehicle import GRAVITY

DATAFLASH_HEADER = b"\xa3\x95"
"""The two bytes that start every dataflash message."""
MAVLINK_IMU = ("SCALED_IMU2", "SCALED_IMU", "RAW_IMU", "SCALED_IMU3")
"""MAVLink messages read, in order of preference (the first present in the log is used)."""
IMU_PARTS = dict(IMU_FIELDS)
"""A reading's part -> its columns in a CSV (the run folder's ``imu.csv`` layout)."""


@dataclass(frozen=True)
class ImuSeries:
    """Time (n,) s, specific force (n, 3) m/s^2 and angular rate (n, 3) rad/s, and where they came from."""

    time: np.ndarray
    accel: np.ndarray
    gyro: np.ndarray
    source: str


def _series(time, accel, gyro, source: str, path: Path) -> ImuSeries:
    time, accel, gyro = (np.asarray(a, dtype=np.float64) for a in (time, accel, gyro))
    if len(time) < 2:
        raise PierGuardError(f"{path}: holds {len(time)} IMU samples; a plot needs at least two")
    order = np.argsort(time, kind="stable")
    return ImuSeries(time[order] - time[order][0], accel[order].reshape(-1, 3), gyro[order].reshape(-1, 3), source)


def _read_csv(path: Path) -> ImuSeries:
    try:
        with open(path, encoding="utf-8") as handle:
            header = handle.readline().strip().split(",")
        table = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    except (UnicodeDecodeError, ValueError):
        raise PierGuardError(f"{path}: not a numeric CSV with a header row") from None
    names = {name.strip().lower(): i for i, name in enumerate(header)}
    time_key = next((k for k in ("t", "time", "time_s") if k in names), None)
    wanted = [*IMU_PARTS["accel"], *IMU_PARTS["gyro"]]
    missing = [k for k in wanted if k not in names]
    if time_key is None or missing:
        raise PierGuardError(f"{path}: needs columns t (or time), xacc..zacc (m/s^2) and xgyro..zgyro (rad/s); "
                             f"missing {', '.join(missing) or 't'}")
    if table.shape[1] != len(header):
        raise PierGuardError(f"{path}: rows do not match the header's {len(header)} columns")
    return _series(table[:, names[time_key]], table[:, [names[k] for k in wanted[:3]]],
                   table[:, [names[k] for k in wanted[3:]]], "csv", path)


def _read_tlog(path: Path) -> ImuSeries:
    from pymavlink import mavutil

    log = mavutil.mavlink_connection(str(path), dialect="ardupilotmega")
    found: dict[str, list] = {name: [] for name in MAVLINK_IMU}
    while (message := log.recv_match(type=list(MAVLINK_IMU))) is not None:
        if message.get_type() != "BAD_DATA":
            found[message.get_type()].append(message)
    name = next((n for n in MAVLINK_IMU if found[n]), None)
    if name is None:
        raise PierGuardError(f"{path}: no IMU messages ({', '.join(MAVLINK_IMU)}); is it a MAVLink telemetry log?")
    messages = found[name]
    time = [m.time_usec * 1e-6 if hasattr(m, "time_usec") else m.time_boot_ms * 1e-3 for m in messages]
    accel = [[m.xacc, m.yacc, m.zacc] for m in messages]
    gyro = [[m.xgyro, m.ygyro, m.zgyro] for m in messages]
    return _series(time, np.array(accel) * GRAVITY / 1000.0, np.array(gyro) / 1000.0, f"tlog {name}", path)


def _read_bin(path: Path) -> ImuSeries:
    from pymavlink import DFReader

    with open(path, "rb") as handle:
        if handle.read(2) != DATAFLASH_HEADER:
            raise PierGuardError(f"{path}: not an ArduPilot dataflash log (it does not start with a message header)")
    rows = []
    # DFReader prints a line per damaged byte; keep that off the user's terminal.
    with contextlib.redirect_stdout(io.StringIO()):
        try:
            log = DFReader.DFReader_binary(str(path))
            while (message := log.recv_match(type="IMU")) is not None:
                if getattr(message, "I", 0) == 0:
                    rows.append([message.TimeUS * 1e-6, message.AccX, message.AccY, message.AccZ,
                                 message.GyrX, message.GyrY, message.GyrZ])
        except (ValueError, IndexError, KeyError, AttributeError, struct.error, UnicodeDecodeError) as exc:
            raise PierGuardError(f"{path}: a damaged dataflash log ({type(exc).__name__})") from None
    if not rows:
        raise PierGuardError(f"{path}: no IMU messages; is it an ArduPilot dataflash (.bin) log?")
    rows = np.array(rows)
    return _series(rows[:, 0], rows[:, 1:4], rows[:, 4:7], "dataflash IMU", path)


def read_imu(source: str | os.PathLike) -> ImuSeries:
    """The IMU series of a run folder, ``.csv``, ``.tlog`` or ``.bin``.

    Raises
    ------
    PierGuardError
        For a missing, empty or unreadable source, or one without IMU data.
    """
    path = Path(source)
    if path.is_dir():
        if not (path / "imu.csv").is_file():
            raise PierGuardError(f"{path}: not a simulation run (no imu.csv)")
        return _read_csv(path / "imu.csv")
    if not path.is_file():
        raise PierGuardError(f"IMU log not found: {path}")
    if path.stat().st_size == 0:
        raise PierGuardError(f"{path}: the log is empty")
    readers = {".csv": _read_csv, ".tlog": _read_tlog, ".bin": _read_bin}
    reader = readers.get(path.suffix.lower())
    if reader is None:
        raise PierGuardError(f"{path}: unknown log type {path.suffix or '(none)'}; use a run folder, .csv, .tlog or .bin")
    return reader(path)
