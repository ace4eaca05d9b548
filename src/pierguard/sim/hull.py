"""The executed trajectory against the map, with the vehicle's real hull: an oriented box per sample.

The BlueROV2 Heavy is a box of 457 x 575 x 254 mm (Blue Robotics' published
dimensions; length along body x, width along y, height along z). Every sample's box,
padded by the farthest any hull corner moved since the previous sample (so the motion
between samples is covered), is tested exactly against every blocked voxel cube it may
reach with the separating-axis theorem for two boxes (Gottschalk, Lin & Manocha,
"OBBTree", SIGGRAPH 1996: 15 candidate axes). Space outside the map counts as blocked.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from pierguard.problems.problem import BLUEROV2_HEAVY_SIZE
from pierguard.world.grid import OccupancyGrid

HALF_EXTENTS = tuple(0.5 * s for s in BLUEROV2_HEAVY_SIZE)
"""m: half length, width and height of the hull box."""
EPS = 1e-12


@njit(cache=True)
def boxes_overlap(centre, axes, half, cube_centre, cube_half):
    """Whether an oriented box (centre (3,), axes (3, 3) as columns, half extents (3,)) meets an axis-aligned cube.

    Closed boxes: touching counts as overlap.
    """
    d = cube_centre - centre
    # Cube axes (world x, y, z).
    for i in range(3):
        r = cube_half + abs(axes[i, 0]) * half[0] + abs(axes[i, 1]) * half[1] + abs(axes[i, 2]) * half[2]
        if abs(d[i]) > r + EPS:
            return False
    # Box axes.
    for j in range(3):
        a = axes[:, j]
        r = half[j] + cube_half * (abs(a[0]) + abs(a[1]) + abs(a[2]))
        if abs(d[0] * a[0] + d[1] * a[1] + d[2] * a[2]) > r + EPS:
            return False
    # Cross products of a world axis with a box axis.
    for i in range(3):
        for j in range(3):
            a = axes[:, j]
            n = np.zeros(3)
            n[(i + 1) % 3] = -a[(i + 2) % 3]
            n[(i + 2) % 3] = a[(i + 1) % 3]
            length = np.sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2])
            if length < 1e-9:
                continue
            r = cube_half * (abs(n[0]) + abs(n[1]) + abs(n[2]))
            for k in range(3):
                b = axes[:, k]
                r += half[k] * abs(n[0] * b[0] + n[1] * b[1] + n[2] * b[2])
            if abs(d[0] * n[0] + d[1] * n[1] + d[2] * n[2]) > r + EPS * length:
                return False
    return True


@njit(cache=True)
def first_contact(occupancy, origin, resolution, centres, axes, half, pad):
    """Index of the first sample whose padded box meets a blocked (or outside) voxel, and that voxel; -1 if none.

    ``centres`` (n, 3) metres, ``axes`` (n, 3, 3) box axes as columns, ``half`` (3,), ``pad`` (n,) metres.
    """
    nx, ny, nz = occupancy.shape
    cube_half = 0.5 * resolution
    voxel = np.full(3, -1, dtype=np.int64)
    for s in range(centres.shape[0]):
        h = half + pad[s]
        c = centres[s]
        A = axes[s]
        lo = np.empty(3, dtype=np.int64)
        hi = np.empty(3, dtype=np.int64)
        for i in range(3):
            reach = abs(A[i, 0]) * h[0] + abs(A[i, 1]) * h[1] + abs(A[i, 2]) * h[2]
            lo[i] = np.int64(np.floor((c[i] - reach - origin[i]) / resolution))
            hi[i] = np.int64(np.floor((c[i] + reach - origin[i]) / resolution))
        for i in range(lo[0], hi[0] + 1):
            for j in range(lo[1], hi[1] + 1):
                for k in range(lo[2], hi[2] + 1):
                    outside = i < 0 or j < 0 or k < 0 or i >= nx or j >= ny or k >= nz
                    if not outside and not occupancy[i, j, k]:
                        continue
                    cube = origin + resolution * (np.array([i, j, k]) + 0.5)
                    if boxes_overlap(c, A, h, cube, cube_half):
                        voxel[0], voxel[1], voxel[2] = i, j, k
                        return s, voxel
    return -1, voxel


@dataclass(frozen=True)
class Contact:
    """Where the hull first touched the map: sample index, time (s), hull centre (3,) m, voxel (3,), and if outside."""

    sample: int
    time: float
    position: np.ndarray
    voxel: tuple
    outside: bool


def hull_axes(rotations_ned: np.ndarray) -> np.ndarray:
    """Map-frame (east-north-up) box axes (n, 3, 3) of body-to-NED rotations (n, 3, 3)."""
    swap = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
    return np.einsum("ab,nbc->nac", swap, rotations_ned)


def sweep_padding(centres: np.ndarray, axes: np.ndarray, half: np.ndarray) -> np.ndarray:
    """Per sample (n,), the farthest any hull corner moved since the previous sample (0 for the first)."""
    signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], dtype=np.float64)
    corners = centres[:, None, :] + np.einsum("nij,cj->nci", axes, signs * half)
    moved = np.linalg.norm(np.diff(corners, axis=0), axis=2).max(axis=1)
    return np.r_[0.0, moved]


def hull_touches(grid: OccupancyGrid, centre: np.ndarray, rotation_ned: np.ndarray, pad: float,
                 half=HALF_EXTENTS) -> bool:
    """Whether the hull box at ``centre`` (3,) map metres and body-to-NED ``rotation_ned`` (3, 3), grown by ``pad``
    metres, meets a blocked (or outside) voxel."""
    axes = np.ascontiguousarray(hull_axes(np.asarray(rotation_ned)[None]))
    sample, _ = first_contact(grid.occupancy, grid.origin, grid.resolution, np.asarray(centre, dtype=np.float64)[None],
                              axes, np.asarray(half, dtype=np.float64), np.array([float(pad)]))
    return sample >= 0


def check_hull(grid: OccupancyGrid, times: np.ndarray, centres: np.ndarray, rotations_ned: np.ndarray,
               half=HALF_EXTENTS) -> Contact | None:
    """The first contact of the hull box with the raw map along a trajectory, or None.

    ``centres`` (n, 3) map metres, ``rotations_ned`` (n, 3, 3) body-to-NED rotations.
    """
    centres = np.ascontiguousarray(centres, dtype=np.float64)
    axes = np.ascontiguousarray(hull_axes(rotations_ned))
    half = np.asarray(half, dtype=np.float64)
    pad = sweep_padding(centres, axes, half)
    sample, voxel = first_contact(grid.occupancy, grid.origin, grid.resolution, centres, axes, half, pad)
    if sample < 0:
        return None
    outside = bool(np.any(voxel < 0) or np.any(voxel >= np.array(grid.shape)))
    return Contact(int(sample), float(times[sample]), centres[sample].copy(), tuple(int(v) for v in voxel), outside)
