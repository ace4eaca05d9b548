"""The voxel world: a boolean occupancy grid placed in metres.

Axis order is ``(x, y, z)`` with ``z`` up: index ``k = 0`` is the seabed layer and
the last ``k`` is at the water surface, under the pier deck. Voxel ``(i, j, k)``
spans ``origin + resolution * [i, i+1) x [j, j+1) x [k, k+1)`` and has its centre
at ``origin + resolution * (i + 0.5, j + 0.5, k + 0.5)``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy import ndimage


@dataclass(frozen=True, eq=False)
class OccupancyGrid:
    """Boolean voxels (``True`` = blocked) with a resolution and an origin.

    Parameters
    ----------
    occupancy : ndarray of bool, shape (nx, ny, nz)
        Blocked voxels. Stored read-only.
    resolution : float
        Edge length of one voxel in metres.
    origin : array_like of float, shape (3,)
        World position in metres of the minimum corner of voxel ``(0, 0, 0)``.
    metadata : dict
        JSON-compatible provenance (generator, seed, name, inflation radius).
    """

    occupancy: np.ndarray
    resolution: float = 1.0
    origin: np.ndarray = field(default_factory=lambda: np.zeros(3))
    metadata: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        occ = np.asarray(self.occupancy)
        if occ.ndim != 3 or min(occ.shape) < 1:
            raise ValueError(f"occupancy must be a non-empty 3-D array, got shape {occ.shape}")
        if occ.dtype != np.bool_:
            raise ValueError(f"occupancy must be boolean, got dtype {occ.dtype}")
        res = float(self.resolution)
        if not np.isfinite(res) or res <= 0:
            raise ValueError(f"resolution must be a positive number of metres, got {self.resolution}")
        origin = np.array(self.origin, dtype=np.float64).reshape(-1)
        if origin.shape != (3,) or not np.all(np.isfinite(origin)):
            raise ValueError(f"origin must be three finite numbers, got {self.origin}")
        occ = np.ascontiguousarray(occ)
        occ.flags.writeable = False
        origin.flags.writeable = False
        object.__setattr__(self, "occupancy", occ)
        object.__setattr__(self, "resolution", res)
        object.__setattr__(self, "origin", origin)
        object.__setattr__(self, "metadata", dict(self.metadata))

    @property
    def shape(self) -> tuple[int, int, int]:
        """Number of voxels along x, y and z."""
        return self.occupancy.shape  # type: ignore[return-value]

    @property
    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Minimum and maximum corners of the mapped box, shape (3,) each, metres."""
        return self.origin.copy(), self.origin + self.resolution * np.array(self.shape)

    @property
    def occupied_fraction(self) -> float:
        """Fraction of voxels that are blocked."""
        return float(np.count_nonzero(self.occupancy)) / self.occupancy.size

    @property
    def free_volume(self) -> float:
        """Volume of the free voxels in cubic metres."""
        free = self.occupancy.size - np.count_nonzero(self.occupancy)
        return float(free) * self.resolution**3

    def world_to_voxel(self, points: np.ndarray) -> np.ndarray:
        """Continuous voxel coordinates of world points.

        Parameters
        ----------
        points : ndarray, shape (..., 3)
            Positions in metres.

        Returns
        -------
        ndarray of float, shape (..., 3)
            ``(points - origin) / resolution``; voxel ``i`` covers ``[i, i+1)``.
        """
        return (np.asarray(points, dtype=np.float64) - self.origin) / self.resolution

    def world_to_index(self, points: np.ndarray) -> np.ndarray:
        """Index of the voxel holding each world point, shape (..., 3), int64.

        Points on a face between two voxels belong to the upper one. Indices of
        points outside the map fall outside ``[0, shape)``; see :meth:`contains`.
        """
        return np.floor(self.world_to_voxel(points)).astype(np.int64)

    def index_to_world(self, indices: np.ndarray) -> np.ndarray:
        """Centres in metres of voxels ``indices`` (shape (..., 3)), shape (..., 3)."""
        return self.origin + self.resolution * (np.asarray(indices, dtype=np.float64) + 0.5)

    def contains(self, points: np.ndarray) -> np.ndarray:
        """Whether each point (shape (..., 3), metres) lies inside the map's closed box."""
        lo, hi = self.bounds
        p = np.asarray(points, dtype=np.float64)
        return np.all((p >= lo) & (p <= hi), axis=-1)

    def index_in_bounds(self, indices: np.ndarray) -> np.ndarray:
        """Whether each voxel index (shape (..., 3)) lies inside the grid."""
        idx = np.asarray(indices)
        return np.all((idx >= 0) & (idx < np.array(self.shape)), axis=-1)

    def clearance_field(self) -> np.ndarray:
        """Distance in metres from each voxel centre to the nearest blocked voxel centre.

        Returns
        -------
        ndarray of float32, shape (nx, ny, nz)
            Zero inside obstacles, ``inf`` everywhere when nothing is blocked. The map's
            border is not an obstacle here: leaving the map is forbidden separately.
        """
        return self._centre_distance().astype(np.float32)

    def _centre_distance(self) -> np.ndarray:
        """Float64 form of :meth:`clearance_field`."""
        if not self.occupancy.any():
            return np.full(self.shape, np.inf)
        return ndimage.distance_transform_edt(~self.occupancy, sampling=self.resolution)

    def inflate(self, radius: float) -> OccupancyGrid:
        """Block every voxel whose centre lies within ``radius`` metres of a blocked centre.

        This is the Minkowski sum of the blocked centres with a ball, sampled at voxel
        centres (the usual costmap inflation). A path that stays in free voxels of the
        result keeps at least ``radius - sqrt(3) * resolution`` metres from any blocked
        voxel's cube, so ``radius`` should carry a margin of about one voxel.

        Parameters
        ----------
        radius : float
            Robot radius plus safety margin, metres, ``>= 0``.

        Returns
        -------
        OccupancyGrid
            A new grid; ``metadata["inflation_radius"]`` records ``radius``.
        """
        radius = float(radius)
        if not np.isfinite(radius) or radius < 0:
            raise ValueError(f"clearance must be a non-negative number of metres, got {radius}")
        if radius < self.resolution or not self.occupancy.any():
            inflated = self.occupancy
        else:
            inflated = self._centre_distance() <= radius + 1e-9 * self.resolution
        meta = {**self.metadata, "inflation_radius": radius}
        return OccupancyGrid(inflated, self.resolution, self.origin, meta)
