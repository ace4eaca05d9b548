"""A run on disk: the state CSV, the IMU CSV, events, a summary and a MAVLink telemetry log (``.tlog``).

The ``.tlog`` is written by :mod:`pierguard.sim.tlog`.

A run folder is written whole into a temporary sibling and renamed into place, so an
interrupted run leaves no half-written log.
"""

from __future__ import annotations

import io
import json
import os
import shutil
from pathlib import Path

import numpy as np

from pierguard.errors import PierGuardError
from pierguard.mission.formats import export, written_files
from pierguard.mission.geo import GeoOrigin
from pierguard.mission.mission import Mission
from pierguard.sim.run import ESCAPE_SPEED
from pierguard.sim.sensors import IMU_FIELDS
from pierguard.sim.simrun import SimRun
from pierguard.sim.tlog import EPOCH, RATES, tlog_bytes
from pierguard.sim.vehicle import STATE_FIELDS

__all__ = ["EPOCH", "FILES", "RATES", "check_run_dir", "read_run", "tlog_bytes", "write_run"]

FILES = ("state.csv", "imu.csv", "events.json", "summary.json", "run.tlog", "runs.jsonl", "escape.waypoints",
         "escape.param")
STATE_COLUMNS = ["t", *(column for _, parts in STATE_FIELDS for column in parts), "cross_track", "mode"]
"""``state.csv``: time, the state's fields (the position in map metres), the cross-track error and the mode."""
IMU_COLUMNS = ["t", *(column for _, parts in IMU_FIELDS for column in parts)]
"""``imu.csv``: time and the readings' fields."""


def _csv(columns: list[str], rows: np.ndarray) -> bytes:
    buffer = io.StringIO()
    buffer.write(",".join(columns) + "\n")
    np.savetxt(buffer, rows, fmt="%.9g", delimiter=",")
    return buffer.getvalue().encode()


def state_rows(run: SimRun) -> np.ndarray:
    """The rows (n, 23) of ``state.csv``: the state's fields in order, the position in map metres."""
    states = run.states
    fields = [run.position if name == "position" else states[name] for name, _ in STATE_FIELDS]
    return np.column_stack([run.time, *fields, run.cross_track, run.mode])


def imu_rows(run: SimRun) -> np.ndarray:
    """The rows (n, 10) of ``imu.csv``: time and the readings' fields in order."""
    return np.column_stack([run.time, *(run.imu[name] for name, _ in IMU_FIELDS)])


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
        (staging / "state.csv").write_bytes(_csv(STATE_COLUMNS, state_rows(run)))
        (staging / "imu.csv").write_bytes(_csv(IMU_COLUMNS, imu_rows(run)))
        (staging / "events.json").write_text(json.dumps([e.to_dict() for e in run.events], indent=2) + "\n")
        summary = run.summary()
        if run.escape is not None:
            summary["escape_route"] = np.round(run.escape, 4).tolist()
        (staging / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
        (staging / "run.tlog").write_bytes(tlog_bytes(run))
        if run.escape is not None and len(run.escape) >= 2:
            write_escape(run, staging / "escape.waypoints")
        previous = destination.with_name(f".{destination.name}.old-{os.getpid()}")
        if destination.exists():
            destination.rename(previous)
        staging.rename(destination)
        shutil.rmtree(previous, ignore_errors=True)
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    return destination


def write_escape(run: SimRun, destination: Path) -> list[Path]:
    """The run's planned escape as an ArduSub mission (QGC WPL with its ``.param`` file): what a pilot, or an on-board
    script, must fly from where the trigger fired, since ArduSub's own failsafes do not leave a deck this way."""
    origin = run.route.origin or GeoOrigin(0.0, 0.0, float(run.settings.get("surface_z", 0.0)))
    mission = Mission(run.escape, origin, speed=ESCAPE_SPEED, acceptance_radius=0.2, name="escape")
    export(mission, "wpl", destination)
    return written_files(mission, "wpl", destination)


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
