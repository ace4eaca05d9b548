"""Writing paths and plan summaries to disk (atomically)."""

from __future__ import annotations

import io
import json
import os
from pathlib import Path

import numpy as np

from pierguard.errors import PierGuardError
from pierguard.fileio import atomic_write_text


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
