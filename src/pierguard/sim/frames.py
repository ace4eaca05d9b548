"""Frames: the map's east-north-up metres and the vehicle model's north-east-down (Fossen's convention).

The map frame has x east, y north, z up; the model uses NED position ``(n, e, d)`` and
ZYX Euler angles ``(roll, pitch, yaw)`` with yaw clockwise from north (Fossen 2021,
*Handbook of Marine Craft Hydrodynamics and Motion Control*, 2nd ed., Sec. 2.2). The
body frame is x forward, y starboard, z down.
"""

from __future__ import annotations

import numpy as np
from numba import njit

_SWAP = np.array([1.0, 1.0, -1.0])


def enu_to_ned(points: np.ndarray) -> np.ndarray:
    """Map points (..., 3) east-north-up to north-east-down."""
    points = np.asarray(points, dtype=np.float64)
    return points[..., [1, 0, 2]] * _SWAP


def ned_to_enu(points: np.ndarray) -> np.ndarray:
    """Model points (..., 3) north-east-down to the map's east-north-up."""
    points = np.asarray(points, dtype=np.float64)
    return points[..., [1, 0, 2]] * _SWAP


def map_yaw_to_heading(yaw: np.ndarray) -> np.ndarray:
    """Map yaw (anticlockwise from east, radians) to heading (clockwise from north), wrapped to [-pi, pi)."""
    return wrap(np.pi / 2 - np.asarray(yaw, dtype=np.float64))


def heading_to_map_yaw(heading: np.ndarray) -> np.ndarray:
    """Heading (clockwise from north, radians) to map yaw (anticlockwise from east), wrapped to [-pi, pi)."""
    return wrap(np.pi / 2 - np.asarray(heading, dtype=np.float64))


def wrap(angle):
    """Angles wrapped to [-pi, pi)."""
    return (np.asarray(angle) + np.pi) % (2 * np.pi) - np.pi


@njit(cache=True)
def rotation(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """Body-to-NED rotation matrix (3, 3) of ZYX Euler angles (Fossen 2021, eq. 2.18)."""
    cr, sr = np.cos(roll), np.sin(roll)
    cp, sp = np.cos(pitch), np.sin(pitch)
    cy, sy = np.cos(yaw), np.sin(yaw)
    out = np.empty((3, 3))
    out[0, 0] = cy * cp
    out[0, 1] = -sy * cr + cy * sp * sr
    out[0, 2] = sy * sr + cy * cr * sp
    out[1, 0] = sy * cp
    out[1, 1] = cy * cr + sr * sp * sy
    out[1, 2] = -cy * sr + sp * sy * cr
    out[2, 0] = -sp
    out[2, 1] = cp * sr
    out[2, 2] = cp * cr
    return out


@njit(cache=True)
def euler_rates(roll: float, pitch: float) -> np.ndarray:
    """Matrix (3, 3) taking body rates (p, q, r) to Euler angle rates (Fossen 2021, eq. 2.29)."""
    sr, cr = np.sin(roll), np.cos(roll)
    cp = np.cos(pitch)
    tp = np.tan(pitch)
    out = np.zeros((3, 3))
    out[0, 0] = 1.0
    out[0, 1] = sr * tp
    out[0, 2] = cr * tp
    out[1, 1] = cr
    out[1, 2] = -sr
    out[2, 1] = sr / cp
    out[2, 2] = cr / cp
    return out
