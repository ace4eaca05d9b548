"""Heuristic inference without torch: the exported ONNX model under onnxruntime.

:class:`HeuristicModel` refuses, with one-line :class:`ModelError` messages, a file
that is missing, truncated or corrupt, not PierGuard's format, of another version,
or whose inputs do not match its declared grid. The shipped model's checksum is also
checked against its model card (:func:`shipped_model`).
"""

from __future__ import annotations

import hashlib
import json
import os
from importlib import resources
from pathlib import Path

import numpy as np

from pierguard.errors import PierGuardError
from pierguard.heuristic.encoding import encode
from pierguard.heuristic.region import DEFAULT_THRESHOLD, network_volume
from pierguard.heuristic.tiles import TILE, tiled_volume
from pierguard.problems.problem import Problem
from pierguard.world.arrays import resample_nearest
from pierguard.world.sparse import SparseVolume

MODEL_FORMAT = "pierguard-heuristic"
MODEL_VERSION = 1
SHIPPED_MODEL = "pierguard-g32.onnx"
SHIPPED_CARD = "pierguard-g32.json"
TILE_MODEL = "pierguard-tiles-g32.onnx"
TILE_CARD = "pierguard-tiles-g32.json"
KINDS = ("whole-map", "tiles")
"""The shipped models' kinds: the paper's network trained on whole maps, and the one trained on tiles of large
maps (:mod:`pierguard.heuristic.tile_data`)."""


def _names(kind: str) -> tuple[str, str]:
    """The model and card files of the shipped model of ``kind``."""
    if kind not in KINDS:
        raise ModelError(f"no shipped model of kind {kind!r}; kinds: {', '.join(KINDS)}")
    return (SHIPPED_MODEL, SHIPPED_CARD) if kind == "whole-map" else (TILE_MODEL, TILE_CARD)


class ModelError(PierGuardError):
    """A heuristic model file cannot be used."""


class HeuristicModel:
    """A loaded heuristic network.

    Parameters
    ----------
    path : path-like
        ONNX file written by :func:`pierguard.heuristic.export.export_onnx`.
    threads : int
        onnxruntime intra-op threads.
    """

    def __init__(self, path: str | os.PathLike, threads: int = 2) -> None:
        path = Path(path)
        try:
            data = path.read_bytes()
        except OSError as exc:
            raise ModelError(f"{path}: cannot read the heuristic model ({exc.strerror or exc})") from None
        self._load(data, str(path), threads)

    @classmethod
    def from_bytes(cls, data: bytes, label: str = "model", threads: int = 2) -> HeuristicModel:
        """A model from the bytes of an ONNX file."""
        model = cls.__new__(cls)
        model._load(data, label, threads)
        return model

    def _load(self, data: bytes, label: str, threads: int) -> None:
        import onnxruntime as ort

        options = ort.SessionOptions()
        options.intra_op_num_threads = threads
        options.inter_op_num_threads = 1
        options.log_severity_level = 4
        try:
            session = ort.InferenceSession(data, options, providers=["CPUExecutionProvider"])
        except Exception as exc:  # onnxruntime raises several private exception types
            raise ModelError(f"{label}: not a readable ONNX model (truncated or corrupt): {str(exc).splitlines()[0][:120]}") from None
        meta = session.get_modelmeta().custom_metadata_map
        if meta.get("format") != MODEL_FORMAT:
            raise ModelError(f"{label}: not a PierGuard heuristic model (no '{MODEL_FORMAT}' metadata)")
        if meta.get("version") != str(MODEL_VERSION):
            raise ModelError(f"{label}: model format version {meta.get('version')}, this PierGuard reads {MODEL_VERSION}")
        try:
            grid = int(meta["grid"])
        except (KeyError, ValueError):
            raise ModelError(f"{label}: model metadata lacks its grid size") from None
        inputs = {i.name: i.shape for i in session.get_inputs()}
        if set(inputs) != {"e1", "e2"} or any(list(s[1:]) != [1, grid, grid, grid] for s in inputs.values()):
            raise ModelError(f"{label}: model inputs {inputs} do not match its declared {grid}^3 grid")
        self.session = session
        self.grid = grid
        self.metadata = dict(meta)
        self.threshold = float(meta.get("threshold", DEFAULT_THRESHOLD))

    def run(self, e1: np.ndarray, e2: np.ndarray) -> np.ndarray:
        """Probabilities (N, 1, g, g, g) of encoded inputs ``e1``, ``e2`` (N, 1, g, g, g)."""
        return self.session.run(None, {"e1": e1.astype(np.float32), "e2": e2.astype(np.float32)})[0]

    def output(self, blocked: np.ndarray, start_voxel: np.ndarray, goal_voxel: np.ndarray) -> np.ndarray:
        """The network's probabilities (g, g, g) for the inflated map ``blocked`` (nx, ny, nz), float32."""
        e1, e2 = encode(blocked, start_voxel, goal_voxel, self.grid)
        return self.run(e1[None], e2[None])[0, 0]

    def probability(self, blocked: np.ndarray, start_voxel: np.ndarray, goal_voxel: np.ndarray) -> np.ndarray:
        """Predicted probability at each voxel of the inflated map ``blocked`` (nx, ny, nz), float32."""
        return resample_nearest(self.output(blocked, start_voxel, goal_voxel), blocked.shape)

    def whole_map(self, problem: Problem) -> np.ndarray:
        """The paper's sampling volume (nx, ny, nz) float32 of ``problem``: the whole map pooled to the network's cube."""
        blocked = problem.checker.blocked
        inflated = problem.checker.inflated
        start, goal = inflated.voxel_of(problem.start), inflated.voxel_of(problem.goal)
        return network_volume(self.output(blocked, start, goal), blocked, start, goal, self.threshold)

    def heuristic(self, problem: Problem) -> np.ndarray | SparseVolume:
        """The sampling volume of ``problem`` at the map's own resolution (:mod:`pierguard.heuristic.tiles`).

        A map no larger than one tile is read whole (:meth:`whole_map`), as it would be by
        the tiles; a larger one tile by tile along the coarse route, the result sparse.
        """
        blocked = problem.checker.blocked
        if max(blocked.shape) <= TILE or TILE % self.grid:
            return self.whole_map(problem)
        inflated = problem.checker.inflated
        start, goal = inflated.voxel_of(problem.start), inflated.voxel_of(problem.goal)
        tiled = tiled_volume(self.run, self.grid, blocked, start, goal, self.threshold)
        return self.whole_map(problem) if tiled is None else tiled


def _shipped_bytes(name: str) -> bytes:
    try:
        return resources.files("pierguard.heuristic.models").joinpath(name).read_bytes()
    except OSError:
        raise ModelError(f"the shipped heuristic model is missing ({name}); reinstall PierGuard") from None


def shipped_card(kind: str = "whole-map") -> dict:
    """The model card of the shipped model of ``kind`` (:data:`KINDS`)."""
    name = _names(kind)[1]
    try:
        return json.loads(_shipped_bytes(name))
    except ValueError:
        raise ModelError(f"the shipped model card {name} is unreadable; reinstall PierGuard") from None


def shipped_model(threads: int = 2, kind: str = "whole-map") -> HeuristicModel:
    """The model of ``kind`` inside the package, checked against the checksum in its card."""
    name = _names(kind)[0]
    data = _shipped_bytes(name)
    if hashlib.sha256(data).hexdigest() != shipped_card(kind).get("sha256"):
        raise ModelError(f"the shipped model {name} does not match its card's checksum; reinstall PierGuard")
    return HeuristicModel.from_bytes(data, name, threads)


class ShippedHeuristic:
    """The shipped heuristic as ``model`` names it: a map within one tile read whole by the whole-map network, a
    larger one tile by tile by the tile model (the whole-map network when no tile model is shipped).

    Parameters
    ----------
    threads : int
        onnxruntime intra-op threads of each model.
    """

    def __init__(self, threads: int = 2) -> None:
        self.whole = shipped_model(threads)
        has_tiles = resources.files("pierguard.heuristic.models").joinpath(TILE_MODEL).is_file()
        self.tiles = shipped_model(threads, "tiles") if has_tiles else self.whole

    def __call__(self, problem: Problem) -> np.ndarray | SparseVolume:
        if max(problem.grid.shape) <= TILE:
            return self.whole.whole_map(problem)
        return self.tiles.heuristic(problem)
