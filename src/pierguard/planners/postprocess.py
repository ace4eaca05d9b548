"""Post-processing of solution paths, every result re-checked exactly.

* :func:`shortcut_path` — greedy string pulling (never longer).
* :func:`smooth_path` — a clamped cubic B-spline on the path's vertices, its control
  polygon densified until the sampled curve is collision-free.
* :func:`dwa_refine` — a dynamic-window local planner that flies the path with speed,
  acceleration and turn-rate limits (Fox, Burgard & Thrun 1997), the refinement of
  BRRT*-DWA (Ayalew et al. 2024).

Each returns the input path unchanged when it cannot produce a collision-free one.
:data:`POSTPROCESS` names the steps :func:`pierguard.planners.api.plan` applies after a
method's own refinement.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from pierguard.collision.safemap import SafeMap
from pierguard.registry import Registry
from pierguard.search.shortcut import path_length, shortcut


def shortcut_path(checker: SafeMap, path: np.ndarray) -> np.ndarray:
    """Greedy shortcut of a free polyline, shape (k, 3) metres."""
    grid = checker.inflated
    short = shortcut(checker.blocked, grid.world_to_voxel(path))
    result = grid.origin + grid.resolution * short
    result[0], result[-1] = path[0], path[-1]
    return result if checker.path_free(result) else np.asarray(path, dtype=np.float64)


def _bspline(control: np.ndarray, samples: int) -> np.ndarray:
    n = len(control)
    k = min(3, n - 1)
    inner = np.linspace(0.0, 1.0, n - k + 1)[1:-1]
    knots = np.concatenate([np.zeros(k + 1), inner, np.ones(k + 1)])
    from scipy.interpolate import BSpline  # here, not at the top: slow to import, and only this uses it

    return BSpline(knots, control, k)(np.linspace(0.0, 1.0, samples))


def smooth_path(checker: SafeMap, path: np.ndarray, *, attempts: int = 5) -> np.ndarray:
    """A smooth free curve through the path's end points, or the path itself.

    The path's vertices are the control points of a clamped cubic B-spline sampled
    every half voxel. If the samples collide, midpoints are added to the control
    polygon, which pulls the curve towards it, up to ``attempts`` times.
    """
    control = np.asarray(path, dtype=np.float64)
    if len(control) < 3:
        return control
    length = path_length(control)
    samples = max(8, int(np.ceil(2.0 * length / checker.inflated.resolution)))
    for _ in range(attempts):
        curve = _bspline(control, samples)
        curve[0], curve[-1] = path[0], path[-1]
        if checker.path_free(curve):
            return curve
        mids = (control[:-1] + control[1:]) / 2.0
        control = np.insert(control, np.arange(1, len(control)), mids, axis=0)
    return np.asarray(path, dtype=np.float64)


@dataclass(frozen=True)
class Vehicle:
    """Limits of the dynamic window, defaults for a BlueROV2 at inspection speed."""

    speed: float = 0.6
    accel: float = 0.4
    yaw_rate: float = 0.8
    heave: float = 0.3
    dt: float = 0.5
    horizon: float = 2.5


def dwa_refine(checker: SafeMap, path: np.ndarray, vehicle: Vehicle = Vehicle(), *, max_steps: int = 4000) -> np.ndarray:
    """Fly ``path`` with a dynamic window approach; return the flown track or ``path``.

    The vehicle is a unicycle in the horizontal plane with independent heave. Each
    step samples (speed, yaw rate, heave) in the window reachable within ``dt``,
    rolls each command out over ``horizon`` seconds, drops rollouts that collide
    (exact checks), and scores the rest by closeness to a carrot one horizon ahead
    on ``path``, clearance and speed.
    """
    path = np.asarray(path, dtype=np.float64)
    if len(path) < 2:
        return path
    seg = np.diff(path, axis=0)
    seg_len = np.linalg.norm(seg, axis=1)
    cum = np.concatenate([[0.0], np.cumsum(seg_len)])
    total = cum[-1]
    clearance = checker.grid.clearance_field()
    lookahead = vehicle.speed * vehicle.horizon

    def closest_s(p: np.ndarray) -> float:
        t = np.clip(np.einsum("ij,ij->i", p - path[:-1], seg) / np.maximum(seg_len**2, 1e-12), 0.0, 1.0)
        i = int(np.argmin(np.linalg.norm(path[:-1] + seg * t[:, None] - p, axis=1)))
        return float(cum[i] + t[i] * seg_len[i])

    def point_at(s: float) -> np.ndarray:
        s = min(max(s, 0.0), total)
        i = min(int(np.searchsorted(cum, s, side="right")) - 1, len(seg) - 1)
        return path[i] + seg[i] * ((s - cum[i]) / seg_len[i] if seg_len[i] > 0 else 0.0)

    position = path[0].copy()
    heading = np.arctan2(seg[0, 1], seg[0, 0])
    speed = 0.0
    progress = 0.0
    track = [position.copy()]
    steps = int(round(vehicle.horizon / vehicle.dt))
    for _ in range(max_steps):
        if np.linalg.norm(path[-1] - position) <= lookahead and checker.segment_free(position, path[-1]):
            track.append(path[-1].copy())
            result = np.array(track)
            return result if checker.path_free(result) else path
        speeds = np.linspace(max(0.0, speed - vehicle.accel * vehicle.dt), min(vehicle.speed, speed + vehicle.accel * vehicle.dt), 5)
        v, w, h = np.meshgrid(speeds, np.linspace(-vehicle.yaw_rate, vehicle.yaw_rate, 9), np.linspace(-vehicle.heave, vehicle.heave, 5), indexing="ij")
        v, w, h = v.ravel(), w.ravel(), h.ravel()
        t = vehicle.dt * np.arange(1, steps + 1)
        yaw = heading + np.outer(w, t)
        dx = np.cumsum(v[:, None] * np.cos(yaw) * vehicle.dt, axis=1)
        dy = np.cumsum(v[:, None] * np.sin(yaw) * vehicle.dt, axis=1)
        dz = np.outer(h, t)
        roll = position + np.stack([dx, dy, dz], axis=2)
        starts = np.concatenate([np.broadcast_to(position, (len(v), 1, 3)), roll[:, :-1]], axis=1)
        free = checker.segments_free(starts.reshape(-1, 3), roll.reshape(-1, 3)).reshape(len(v), steps).all(axis=1)
        if not free.any():
            return path
        progress = max(progress, closest_s(position))
        carrot = point_at(progress + lookahead)
        index = checker.inflated.world_to_index(roll.reshape(-1, 3))
        index = np.clip(index, 0, np.array(clearance.shape) - 1)
        room = clearance[index[:, 0], index[:, 1], index[:, 2]].reshape(len(v), steps).min(axis=1)
        score = -np.linalg.norm(roll[:, -1] - carrot, axis=1) + 0.2 * np.minimum(room, 2.0) + 0.5 * v
        score[~free] = -np.inf
        best = int(np.argmax(score))
        position = roll[best, 0].copy()
        heading = heading + w[best] * vehicle.dt
        speed = v[best]
        track.append(position.copy())
    return path


@dataclass(frozen=True)
class PostprocessSpec:
    """A named post-processing step: ``apply(checker, path) -> path`` (k, 3) metres, free or the path itself."""

    name: str
    description: str
    apply: Callable[[SafeMap, np.ndarray], np.ndarray]


def _unchanged(checker: SafeMap, path: np.ndarray) -> np.ndarray:
    return path


def _shortcut_then_smooth(checker: SafeMap, path: np.ndarray) -> np.ndarray:
    return smooth_path(checker, shortcut_path(checker, path))


POSTPROCESS: Registry[PostprocessSpec] = Registry("post-processing", (
    PostprocessSpec("none", "the solution as the planner returns it", _unchanged),
    PostprocessSpec("shortcut", "greedy string pulling: never longer", shortcut_path),
    PostprocessSpec("smooth", "shortcut, then a clamped cubic B-spline densified until free", _shortcut_then_smooth),
))
"""The post-processing steps by name (``pierguard plan --postprocess``)."""
