"""Plans on disk: writing paths and plan summaries (atomically) and reading plan JSON back."""

from __future__ import annotations

import io
import json
import math
import os
from pathlib import Path

import numpy as np

from pierguard.errors import PierGuardError
from pierguard.fileio import atomic_write_text, read_document, require_file
from pierguard.world.grid import OccupancyGrid


def path_csv(path: np.ndarray) -> str:
    """A polyline, shape (k, 3) metres, as CSV text with an ``x,y,z`` header."""
    buffer = io.StringIO()
    buffer.write("x,y,z\n")
    np.savetxt(buffer, np.asarray(path, dtype=np.float64).reshape(-1, 3), fmt="%.6f", delimiter=",")
    return buffer.getvalue()


def write_plan(plan: dict, destination: str | os.PathLike) -> Path:
    """Write a plan: ``.json`` gets the whole ``plan`` dict, ``.csv`` its ``path`` only.

    Raises
    ------
    PierGuardError
        For another extension.
    """
    destination = Path(destination)
    suffix = destination.suffix.lower()
    if suffix == ".json":
        return atomic_write_text(destination, json.dumps(plan, indent=2) + "\n")
    if suffix == ".csv":
        return atomic_write_text(destination, path_csv(np.array(plan["path"], dtype=np.float64)))
    raise PierGuardError(f"{destination}: unknown output type {suffix or '(none)'}; use .json or .csv")


def read_plan(path: str | os.PathLike) -> dict:
    """A plan JSON written by ``pierguard plan -o PLAN.json``, or a mission by ``pierguard inspect -o MISSION.json``.

    Raises
    ------
    PierGuardError
        When the file is missing or is not a plan.
    """
    path = require_file(path, "plan file")
    plan = read_document(path, "json", PierGuardError, f"plan file not found: {path}", f"{path}: not a plan JSON file")
    if not isinstance(plan, dict) or ("path" not in plan and not (plan.get("kind") == "inspection" and "waypoints" in plan)):
        raise PierGuardError(f"{path}: not a plan JSON file (no 'path')")
    return plan


def recorded_clearance(plan: dict, source: str, default: float) -> float:
    """The clearance (m) a plan or mission document records, ``default`` where it records none.

    Raises
    ------
    PierGuardError
        When the recorded value is not a non-negative number of metres.
    """
    recorded = plan.get("clearance", default)
    try:
        value = float(recorded)
    except (TypeError, ValueError):
        value = float("nan")
    if not math.isfinite(value) or value < 0:
        raise PierGuardError(f"{source}: the clearance {recorded!r} is not a non-negative number of metres")
    return value


def check_plan_fits(grid: OccupancyGrid, plan: dict, source: str = "the plan") -> None:
    """Refuse a plan that was made on another map, or whose start, goal or path are missing or not finite."""
    for key in ("start", "goal"):
        try:
            point = np.array(plan[key], dtype=np.float64).reshape(3)
        except (KeyError, TypeError, ValueError):
            raise PierGuardError(f"{source} has no {key} (three numbers); write it with 'pierguard plan -o PLAN.json'") from None
        if not np.all(np.isfinite(point)):
            raise PierGuardError(f"{source}: the {key} is not finite")
    try:
        path = np.array(plan.get("path", plan.get("waypoints", [])), dtype=np.float64).reshape(-1, 3)
    except (TypeError, ValueError):
        raise PierGuardError(f"{source}: the path is not a list of [x, y, z] points") from None
    if not np.all(np.isfinite(path)):
        raise PierGuardError(f"{source}: the path has non-finite points")
    recorded = plan.get("map_fingerprint")
    if recorded is not None and recorded != grid.fingerprint():
        raise PierGuardError(f"{source} was made on another map (fingerprint {recorded}, this map's {grid.fingerprint()})")
    points = np.vstack([path, np.reshape(plan["start"], (1, 3)), np.reshape(plan["goal"], (1, 3))])
    if not grid.contains(points).all():
        raise PierGuardError(f"{source} reaches outside this map: it was made on another one")


def rounded(points) -> list:
    """Points as nested lists rounded to the micrometre, for plan files."""
    return np.round(np.asarray(points, dtype=np.float64), 6).tolist()


def plan_record(grid: OccupancyGrid, start: np.ndarray, goal: np.ndarray, clearance: float, clearance_source: str,
                source: str) -> dict:
    """What a plan file records about the problem it solved and the map it was made on.

    Keys: ``map``, ``start``, ``goal``, ``clearance``, ``clearance_source`` (``option``,
    ``map`` or ``default``), ``straight_line``, ``map_top_z``, ``surface_z``,
    ``map_bounds``, ``map_fingerprint`` and ``geo_origin`` where the map has one.
    """
    start, goal = np.asarray(start, dtype=np.float64), np.asarray(goal, dtype=np.float64)
    return {
        "map": source,
        "start": rounded(start),
        "goal": rounded(goal),
        "clearance": clearance,
        "clearance_source": clearance_source,
        "straight_line": round(float(np.linalg.norm(goal - start)), 6),
        "map_top_z": round(float(grid.bounds[1][2]), 6),
        "surface_z": round(grid.surface_z, 6),
        "map_bounds": [rounded(b) for b in grid.bounds],
        "map_fingerprint": grid.fingerprint(),
        **({"geo_origin": grid.metadata["geo_origin"]} if "geo_origin" in grid.metadata else {}),
    }
