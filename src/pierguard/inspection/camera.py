"""The inspection camera: a pinhole frustum with a useful range and an incidence limit.

Defaults are a BlueROV2's Low-Light HD USB camera behind its flat port, 80 x 64 degrees
underwater (Blue Robotics' product figures), on its tilt mount (+-90 degrees), with a
turbid-harbour useful range of 0.5-3.0 m and surfaces seen at most 60 degrees off
their normal (beyond that, detail smears along the surface). A surface element is
*seen* from a viewpoint when its centre lies in the frustum and the range, it faces
the camera within the incidence limit by its surface normal, the camera lies in front
of the voxel face's own plane (never from behind), and the sight line from the
camera to it crosses free voxels only (the exact traversal of :mod:`pierguard.collision`).
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass, fields
from pathlib import Path

import numpy as np

from pierguard.collision.safemap import SafeMap
from pierguard.errors import PierGuardError
from pierguard.fileio import require_file


class CameraError(PierGuardError):
    """A camera model that cannot see."""


@dataclass(frozen=True)
class Camera:
    """Pinhole camera: fields of view and incidence limit in degrees, ranges in metres."""

    horizontal_fov: float = 80.0
    vertical_fov: float = 64.0
    min_range: float = 0.5
    max_range: float = 3.0
    max_incidence: float = 60.0

    def __post_init__(self) -> None:
        for name in ("horizontal_fov", "vertical_fov"):
            value = getattr(self, name)
            if not (np.isfinite(value) and 0 < value < 180):
                raise CameraError(f"camera {name.replace('_', ' ')} must lie strictly between 0 and 180 degrees, got {value:g}")
        if not (np.isfinite(self.min_range) and np.isfinite(self.max_range) and 0 <= self.min_range < self.max_range):
            raise CameraError(f"camera range must satisfy 0 <= min_range < max_range, got {self.min_range:g}..{self.max_range:g} m")
        if not (np.isfinite(self.max_incidence) and 0 < self.max_incidence <= 90):
            raise CameraError(f"camera max incidence must lie in (0, 90] degrees, got {self.max_incidence:g}")

    @classmethod
    def from_toml(cls, path: str | Path) -> Camera:
        """A camera from a TOML file with any of the field names as keys (others refused)."""
        path = require_file(path, "camera file")
        try:
            data = tomllib.loads(Path(path).read_text(encoding="utf-8"))
        except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
            raise CameraError(f"{path}: not a TOML file ({str(exc).splitlines()[0]})") from None
        names = {f.name for f in fields(cls)}
        unknown = sorted(set(data) - names)
        if unknown:
            raise CameraError(f"{path}: unknown camera key {unknown[0]!r}; keys are {', '.join(sorted(names))}")
        try:
            return cls(**{k: float(v) for k, v in data.items()})
        except (TypeError, ValueError):
            raise CameraError(f"{path}: camera values must be numbers") from None


def optical_axes(yaw: np.ndarray, tilt: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Forward, right and up unit vectors (n, 3), map frame, of cameras at map ``yaw`` (from +x, anticlockwise) and
    ``tilt`` (up positive), radians."""
    yaw, tilt = np.atleast_1d(yaw), np.atleast_1d(tilt)
    cy, sy, ct, st = np.cos(yaw), np.sin(yaw), np.cos(tilt), np.sin(tilt)
    forward = np.column_stack([cy * ct, sy * ct, st])
    right = np.column_stack([sy, -cy, np.zeros_like(yaw)])
    up = np.cross(right, forward)
    return forward, right, up


def in_view(camera: Camera, position: np.ndarray, yaw: float, tilt: float, centres: np.ndarray,
            normals: np.ndarray, faces: np.ndarray | None = None) -> np.ndarray:
    """Geometric visibility (n,) bool of surface elements from one viewpoint, line of sight not checked.

    The element must face the camera within the incidence limit by its surface ``normals`` and, when its voxel
    ``faces``' axis normals are given, lie in front of its face's plane (never seen from behind).
    """
    forward, right, up = (a[0] for a in optical_axes(np.array([yaw]), np.array([tilt])))
    offset = centres - position
    distance = np.linalg.norm(offset, axis=1)
    depth = offset @ forward
    ahead = depth > 1e-9
    safe = np.where(ahead, depth, 1.0)
    horizontal = np.abs(np.arctan2(offset @ right, safe))
    vertical = np.abs(np.arctan2(offset @ up, safe))
    limit = np.cos(np.radians(camera.max_incidence))
    facing = -np.sum(offset * normals, axis=1) >= limit * distance
    if faces is not None:
        facing &= -np.sum(offset * faces, axis=1) > 1e-9 * distance  # never from behind the voxel face
    return (ahead & (distance >= camera.min_range) & (distance <= camera.max_range)
            & (horizontal <= np.radians(camera.horizontal_fov) / 2) & (vertical <= np.radians(camera.vertical_fov) / 2)
            & facing)


def seen(camera: Camera, sight: SafeMap, position: np.ndarray, yaw: float, tilt: float,
         centres: np.ndarray, normals: np.ndarray, faces: np.ndarray, resolution: float,
         framed: np.ndarray | None = None) -> np.ndarray:
    """Visibility (n,) bool: in view and with a clear sight line; ``sight`` checks on the raw map (clearance 0).

    ``normals`` are the surface normals (the incidence test) and ``faces`` the voxel faces' axis normals (the camera
    must lie in front of the face); the sight line ends a quarter voxel off the face, inside the free voxel it borders.
    ``framed`` is :func:`in_view`'s answer for the same pose where the caller has it.
    """
    visible = in_view(camera, position, yaw, tilt, centres, normals, faces) if framed is None else framed.copy()
    index = np.flatnonzero(visible)
    if len(index):
        ends = centres[index] + 0.25 * resolution * faces[index]
        starts = np.broadcast_to(position, ends.shape)
        visible[index] = sight.segments_free(np.ascontiguousarray(starts), ends)
    return visible
