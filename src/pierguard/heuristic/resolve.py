"""Which heuristic volume a planning run uses, from the name a user gives.

``model`` is the shipped network at the map's own resolution (tile by tile along a
coarse route, :mod:`pierguard.heuristic.tiles`), ``whole-map`` the shipped network on
the whole map pooled to its cube (the paper's), ``corridor`` the problem's dilated A*
path (an oracle, for tests and comparisons), a path to an ``.onnx`` file a trained
model (read tile by tile), and a path to an ``.npy`` file any probability volume of
the map's shape.
"""

from __future__ import annotations

import functools
import os
import time

import numpy as np

from pierguard.errors import PierGuardError
from pierguard.fileio import require_file
from pierguard.heuristic.labels import corridor
from pierguard.heuristic.runtime import HeuristicModel, ShippedHeuristic, shipped_model
from pierguard.problems.problem import Problem

HEURISTIC_SOURCES = ("model", "whole-map", "corridor")
"""The heuristic names that are not files."""


class NamedHeuristic:
    """The function ``problem -> volume`` that ``spec`` names, held by its name.

    It pickles as its name: a copy in another process loads the model (or file) on first
    use, once per process (:func:`_loaded`).

    Parameters
    ----------
    spec : str
        ``model``, ``whole-map``, ``corridor``, an ``.onnx`` model or an ``.npy`` volume.
    threads : int
        onnxruntime intra-op threads of a model.
    compute : callable, optional
        The loaded function, when the caller has it.
    """

    def __init__(self, spec: str, threads: int = 2, compute=None) -> None:
        self.spec, self.threads, self._compute = spec, threads, compute

    def __call__(self, problem: Problem):
        if self._compute is None:
            self._compute = _loaded(self.spec, self.threads, _stamp(self.spec))
        return self._compute(problem)

    def __reduce__(self):
        return NamedHeuristic, (self.spec, self.threads)

    def __repr__(self) -> str:
        return f"NamedHeuristic({self.spec!r}, threads={self.threads})"


def heuristic_source(spec: str, threads: int = 2) -> NamedHeuristic:
    """The function ``problem -> volume`` that ``spec`` names, its model or file loaded and checked here, for a
    planner to run beside its search (:mod:`pierguard.planners.route`).

    Raises
    ------
    PierGuardError
        For a missing, foreign or malformed file (:class:`~pierguard.heuristic.runtime.ModelError` for models).
    """
    return NamedHeuristic(spec, threads, _load(spec, threads))


def _stamp(spec: str) -> tuple | None:
    """A file's modification time and size (a file changed on disk is read again); None for the named sources."""
    if spec in HEURISTIC_SOURCES:
        return None
    try:
        found = os.stat(spec)
    except OSError:
        return None
    return found.st_mtime_ns, found.st_size


@functools.cache
def _loaded(spec: str, threads: int, stamp: tuple | None):
    """:func:`_load`, once per process and file version (for copies that came from another process)."""
    return _load(spec, threads)


def _load(spec: str, threads: int):
    if spec == "model":
        return ShippedHeuristic(threads)
    if spec == "whole-map":
        return shipped_model(threads).whole_map
    if spec == "corridor":
        return corridor
    path = require_file(spec, "heuristic file")
    if path.suffix.lower() == ".onnx":
        return HeuristicModel(path, threads=threads).heuristic
    volume = _volume_file(path)
    return functools.partial(_checked_shape, path, volume)


def _volume_file(path) -> np.ndarray:
    if path.suffix.lower() != ".npy":
        raise PierGuardError(f"{path}: a heuristic is 'model', 'whole-map', 'corridor', an .onnx model or an .npy volume")
    try:
        volume = np.load(path, allow_pickle=False)
    except (ValueError, OSError) as exc:
        raise PierGuardError(f"{path}: not a .npy probability volume ({str(exc).splitlines()[0]})") from None
    if not isinstance(volume, np.ndarray) or volume.dtype.kind not in "biuf":
        raise PierGuardError(f"{path}: not a numeric .npy probability volume")
    if not np.all(np.isfinite(volume)) or volume.min() < 0 or not volume.max() > 0:
        raise PierGuardError(f"{path}: a heuristic volume needs finite, non-negative weights, some positive")
    return volume


def _checked_shape(path, volume: np.ndarray, problem: Problem) -> np.ndarray:
    if volume.shape != problem.grid.shape:
        shapes = " x ".join(map(str, volume.shape)), " x ".join(map(str, problem.grid.shape))
        raise PierGuardError(f"{path}: heuristic shape {shapes[0]} differs from the map's {shapes[1]}")
    return volume


def heuristic_volume(spec: str, problem: Problem) -> tuple[np.ndarray, float]:
    """The heuristic volume ``spec`` names for ``problem`` and the seconds it took.

    Returns
    -------
    volume : ndarray, shape (nx, ny, nz), or SparseVolume
        Non-negative sampling weights over the map.
    seconds : float
        The time to compute the volume, inference included; loading a model file is not counted.

    Raises
    ------
    PierGuardError
        For a missing, foreign or malformed file (:class:`~pierguard.heuristic.runtime.ModelError` for models).
    """
    compute = heuristic_source(spec)  # loading a model is not the heuristic's time
    began = time.perf_counter()
    return compute(problem), time.perf_counter() - began
