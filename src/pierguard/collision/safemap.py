"""The safe world: a map and the robot's clearance, resolved once, with exact validity queries in metres.

A :class:`SafeMap` is what every stage that moves the robot takes (problems, planners,
inspection, simulator, view) instead of ``(grid, clearance)``: it inflates the map once
(:meth:`OccupancyGrid.inflate`: every voxel within the clearance of a blocked voxel's
cube *or of the map's outside* is blocked) and then treats the robot as a point.
Validity follows the contact rule of :mod:`pierguard.collision.traversal`, under which
leaving the map is never free. :attr:`SafeMap.sight` is the raw map at clearance 0, for
lines of sight.
"""

from __future__ import annotations

from functools import cached_property

import numpy as np
from scipy import ndimage

from pierguard.collision import traversal
from pierguard.world.grid import OccupancyGrid, check_grid_size
from pierguard.world.inflation_cache import CacheLookup, inflate_cached

COMPONENT_BYTES_PER_VOXEL = 6
"""Peak bytes a voxel costs while the free water connected to a point is found (int32 labels, two masks)."""


class SafeMap:
    """Exact validity queries against ``grid`` inflated by ``clearance`` metres, the map's outside blocked.

    Parameters
    ----------
    grid : OccupancyGrid
        The raw map.
    clearance : float
        Robot radius plus safety margin in metres.
    cache : bool
        Read and keep the inflation in the disk cache (:mod:`pierguard.world.inflation_cache`).

    Attributes
    ----------
    inflated : OccupancyGrid
        The map the queries run on.
    blocked : ndarray of bool, shape (nx, ny, nz)
        ``inflated.occupancy``.
    cache_lookup : CacheLookup
        Where the inflation's cache entry lies and, when one was there but not used, why.
    """

    def __init__(self, grid: OccupancyGrid, clearance: float, cache: bool = True) -> None:
        self.grid = grid
        self.clearance = float(clearance)
        if cache:
            self.inflated, self.cache_lookup = inflate_cached(grid, self.clearance)
        else:
            self.inflated, self.cache_lookup = grid.inflate(self.clearance), CacheLookup(None, None)
        self.blocked = self.inflated.occupancy

    @cached_property
    def sight(self) -> SafeMap:
        """The raw map at clearance 0 (nothing inflated): lines of sight, contact with the map itself."""
        return self if self.clearance == 0 else SafeMap(self.grid, 0.0)

    def robust_path_free(self, path: np.ndarray, margin: float) -> bool:
        """Whether the polyline (k, 3) metres is free as it is and with each segment's two ends moved, independently,
        to every corner of the cube of half side ``margin`` about them: a path that stays free when an autopilot rounds
        its coordinates (a screen, not a proof: the rounded path itself is what gets the exact check)."""
        path = np.asarray(path, dtype=np.float64)
        if not self.path_free(path):
            return False
        corners = margin * (2.0 * np.indices((2, 2, 2)).reshape(3, -1).T - 1.0)
        a = (path[:-1, None, None, :] + corners[None, :, None, :]) + 0 * corners[None, None, :, :]
        b = (path[1:, None, None, :] + corners[None, None, :, :]) + 0 * corners[None, :, None, :]
        return bool(np.all(self.segments_free(a.reshape(-1, 3), b.reshape(-1, 3))))

    def component(self, point: np.ndarray) -> np.ndarray:
        """Free voxels (nx, ny, nz) bool of the inflated map connected (6-neighbours) to ``point``'s voxel.

        Raises
        ------
        ValueError
            When ``point`` lies within the clearance of an obstacle or of the map's outside.
        """
        if not self.point_free(point):
            raise ValueError("the point lies within the clearance of an obstacle or of the map's side")
        check_grid_size(self.grid.shape, "labelling the map's free water", COMPONENT_BYTES_PER_VOXEL)
        labels, _ = ndimage.label(~self.blocked)
        return labels == labels[tuple(self.inflated.voxel_of(np.asarray(point, dtype=np.float64)))]

    def _voxel(self, points: np.ndarray) -> np.ndarray:
        return np.ascontiguousarray(self.inflated.world_to_voxel(points), dtype=np.float64)

    def points_free(self, points: np.ndarray) -> np.ndarray:
        """Validity of points, shape (n, 3) metres -> bool, shape (n,)."""
        p = self._voxel(np.atleast_2d(points))
        ok = np.all(np.isfinite(p), axis=1)
        result = np.zeros(len(p), dtype=bool)
        result[ok] = traversal.points_free(self.blocked, p[ok])
        return result

    def point_free(self, point: np.ndarray) -> bool:
        """Validity of one point, shape (3,), metres."""
        return bool(self.points_free(np.asarray(point, dtype=np.float64).reshape(1, 3))[0])

    def segments_free(self, starts: np.ndarray, ends: np.ndarray) -> np.ndarray:
        """Validity of segments ``starts[i] -> ends[i]``, shapes (n, 3) metres -> bool (n,)."""
        a = self._voxel(np.atleast_2d(starts))
        b = self._voxel(np.atleast_2d(ends))
        ok = np.all(np.isfinite(a), axis=1) & np.all(np.isfinite(b), axis=1)
        result = np.zeros(len(a), dtype=bool)
        result[ok] = traversal.segments_free(self.blocked, a[ok], b[ok])
        return result

    def segment_free(self, start: np.ndarray, end: np.ndarray) -> bool:
        """Validity of one segment between two points, shape (3,) each, metres."""
        return bool(self.segments_free(np.reshape(start, (1, 3)), np.reshape(end, (1, 3)))[0])

    def path_free(self, path: np.ndarray) -> bool:
        """Whether every segment of a polyline, shape (k, 3) metres, is free."""
        path = np.asarray(path, dtype=np.float64)
        if len(path) == 1:
            return self.point_free(path[0])
        return bool(np.all(self.segments_free(path[:-1], path[1:])))

    def segment_voxels(self, start: np.ndarray, end: np.ndarray) -> np.ndarray:
        """Sorted unique indices, shape (m, 3), of the voxels the segment passes through."""
        a, b = self._voxel(np.reshape(start, (1, 3)))[0], self._voxel(np.reshape(end, (1, 3)))[0]
        out = np.empty((traversal.record_capacity(a, b), 3), dtype=np.int64)
        count, _ = traversal.walk(self.blocked, a, b, out)
        return np.unique(out[:count], axis=0)
