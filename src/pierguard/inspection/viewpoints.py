"""Candidate viewpoints around the targets, and what each sees.

Candidates stand off each sampled surface element along its normal at every requested
standoff (with a seeded sideways jitter of up to a quarter of the standoff), and again
raised by :data:`ELEVATION` degrees looking down at it, at free
positions that keep the robot's clearance, below the surface and reachable from the
launch point through free water; the camera looks back at the element (yaw from the
horizontal part of the view direction, tilt from its vertical part, within the
camera mount's +-90 degrees). What no candidate sees is reported as *occluded* (some
candidate had it in its frustum, but an obstacle was in the way) or *out of reach*
(no candidate position with the clearance had it in its frustum at all).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pierguard.collision.safemap import SafeMap
from pierguard.errors import PierGuardError
from pierguard.inspection.camera import Camera
from pierguard.inspection.passes import Scorer
from pierguard.inspection.targets import Surface
from pierguard.progress import Progress

DEFAULT_STANDOFFS = (1.0, 1.5, 2.25)
"""m: distances from the surface at which candidates are placed."""
ELEVATION = 35.0
"""Degrees above the element's normal from which a second candidate looks down at it."""
MAX_SAMPLES = 2500
"""Surface elements sampled as candidate anchors (all when there are fewer)."""


@dataclass(frozen=True)
class Viewpoints:
    """Candidates: ``positions`` (m, 3) map metres, ``yaw`` and ``tilt`` (m,) radians, ``sees`` element indices per
    candidate; ``in_frustum`` (n,) bool, whether any candidate had each element in view before occlusion."""

    positions: np.ndarray
    yaw: np.ndarray
    tilt: np.ndarray
    sees: list
    in_frustum: np.ndarray


def look_angles(direction: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Map yaw and camera tilt (radians, each (n,)) looking along ``direction`` (n, 3)."""
    horizontal = np.hypot(direction[:, 0], direction[:, 1])
    yaw = np.where(horizontal > 1e-9, np.arctan2(direction[:, 1], direction[:, 0]), 0.0)
    tilt = np.arctan2(direction[:, 2], horizontal)
    return yaw, tilt


def candidates(safe: SafeMap, surface: Surface, camera: Camera, reach: np.ndarray, rng: np.random.Generator,
               standoffs=DEFAULT_STANDOFFS, progress: Progress | None = None, among: np.ndarray | None = None,
               spread: float = 0.25, repeats: int = 1) -> Viewpoints:
    """Sample candidate viewpoints in the water ``reach`` (nx, ny, nz) bool and compute what each sees (see the module
    notes): anchored on elements ``among`` (indices; default all), ``repeats`` times each, with a sideways jitter of up
    to ``spread`` times the standoff."""
    grid = safe.grid
    standoffs = np.asarray(standoffs, dtype=np.float64)
    if not len(standoffs) or not np.all(np.isfinite(standoffs)) or np.any(standoffs < camera.min_range) \
            or np.any(standoffs > camera.max_range):
        raise PierGuardError(f"--standoff values must lie within the camera's range {camera.min_range:g}..{camera.max_range:g} m")
    pool = np.arange(len(surface)) if among is None else np.asarray(among, dtype=np.int64)
    anchors = np.tile(rng.permutation(pool)[:MAX_SAMPLES // repeats], repeats)
    base = surface.centres[anchors][:, None, :] + surface.normals[anchors][:, None, :] * standoffs[None, :, None]
    jitter = rng.uniform(-spread, spread, base.shape) * standoffs[None, :, None]
    normals = np.broadcast_to(surface.normals[anchors][:, None, :], base.shape)
    jitter -= np.sum(jitter * normals, axis=2, keepdims=True) * normals  # sideways only
    level = (base + jitter).reshape(-1, 3)
    # Each also from above, looking down at the element (past low clutter in front of it), unless it faces down.
    lift = np.broadcast_to(np.tan(np.radians(ELEVATION)) * standoffs[None, :], base.shape[:2]).reshape(-1)
    facing_up = np.broadcast_to(surface.normals[anchors][:, None, 2] > -0.5, base.shape[:2]).reshape(-1)
    raised = level[facing_up] + np.column_stack([np.zeros((facing_up.sum(), 2)), lift[facing_up]])
    targets = np.broadcast_to(surface.centres[anchors][:, None, :], base.shape).reshape(-1, 3)
    positions = np.vstack([level, raised])
    looking = np.vstack([targets, targets[facing_up]]) - positions
    lo, hi = grid.bounds
    inside = np.all((positions > lo) & (positions < hi), axis=1) & (positions[:, 2] < grid.surface_z)
    positions, looking = np.round(positions[inside], 6), looking[inside]  # as a mission writes them
    ok = safe.points_free(positions)
    for corner in 0.015 * (2.0 * np.indices((2, 2, 2)).reshape(3, -1).T - 1.0):  # free once an autopilot rounds it
        ok &= safe.points_free(positions + corner)
    ok[ok] &= reach[tuple(safe.inflated.voxel_of(positions[ok]).T)]
    positions, looking = positions[ok], looking[ok]
    yaw, tilt = look_angles(looking)
    scorer = Scorer(safe, surface, camera)
    sees, framed = [], np.zeros(len(surface), dtype=bool)
    for i, position in enumerate(positions):
        found, frames = scorer.sees(position[None], yaw[i], tilt[i])
        framed[frames] = True
        sees.append(found)
        if progress is not None and i % 200 == 0:
            progress("viewpoints", i, len(positions))
    if progress is not None:
        progress("viewpoints", len(positions), len(positions))
    return Viewpoints(positions, yaw, tilt, sees, framed)
