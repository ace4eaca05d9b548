"""The voxel world: a boolean occupancy grid placed in metres.

Axis order is ``(x, y, z)`` with ``z`` up: index ``k = 0`` is the seabed layer and
the last ``k`` is at the water surface, under the pier deck. Voxel ``(i, j, k)``
spans ``origin + resolution * [i, i+1) x [j, j+1) x [k, k+1)`` and has its centre
at ``origin + resolution * (i + 0.5, j + 0.5, k + 0.5)``.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy import ndimage

from pierguard.errors import InputError
from pierguard.limits import check_memory
from pierguard.world.inflation import BYTES_PER_VOXEL as INFLATION_KERNEL_BYTES
from pierguard.world.inflation import inflate_cubes

GRID_BYTES_PER_VOXEL = 2
"""Peak bytes a voxel costs while a map is built or read (the grid and one temporary)."""
INFLATION_BYTES_PER_VOXEL = INFLATION_KERNEL_BYTES
"""Peak bytes a voxel costs while inflating (:data:`pierguard.world.inflation.BYTES_PER_VOXEL`)."""


def check_grid_size(shape, what: str = "the map", bytes_per_voxel: float = GRID_BYTES_PER_VOXEL,
                    max_memory_mb: float | None = None) -> None:
    """Refuse a grid of ``shape`` voxels whose memory would exceed the cap (:mod:`pierguard.limits`)."""
    voxels = float(np.prod(np.asarray(shape, dtype=np.float64)))
    dims = " x ".join(str(int(n)) for n in shape)
    check_memory(voxels * bytes_per_voxel, f"{what} ({dims} = {voxels:,.0f} voxels)", max_memory_mb)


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
            raise InputError(f"occupancy must be a non-empty 3-D array, got shape {occ.shape}")
        if occ.dtype != np.bool_:
            raise InputError(f"occupancy must be boolean, got dtype {occ.dtype}")
        res = float(self.resolution)
        if not np.isfinite(res) or res <= 0:
            raise InputError(f"resolution must be a positive number of metres, got {self.resolution}")
        origin = np.array(self.origin, dtype=np.float64).reshape(-1)
        if origin.shape != (3,) or not np.all(np.isfinite(origin)):
            raise InputError(f"origin must be three finite numbers, got {self.origin}")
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

    def fingerprint(self) -> str:
        """SHA-256 (first 16 hex digits) of the voxels, resolution and origin: which map a plan was made on."""
        digest = hashlib.sha256(np.array(self.shape, dtype=np.int64).tobytes())
        digest.update(np.array([self.resolution, *self.origin], dtype=np.float64).tobytes())
        digest.update(np.packbits(self.occupancy.reshape(-1)).tobytes())
        return digest.hexdigest()[:16]

    @property
    def surface_z(self) -> float:
        """Map height in metres of the water surface: ``metadata["surface_z"]``, else the map's top."""
        value = self.metadata.get("surface_z")
        return float(self.bounds[1][2]) if value is None else float(value)

    def with_surface(self, surface_z: float) -> OccupancyGrid:
        """This map with the water surface at ``surface_z`` metres: every voxel reaching above it is blocked.

        Raises
        ------
        ValueError
            When ``surface_z`` is not finite or lies outside the map's height range.
        """
        lo, hi = self.bounds
        surface_z = float(surface_z)
        if not np.isfinite(surface_z) or not lo[2] < surface_z <= hi[2]:
            raise InputError(f"--surface-z {surface_z:g} m lies outside the map's height range {lo[2]:g} .. {hi[2]:g} m")
        tops = self.origin[2] + self.resolution * (np.arange(self.shape[2]) + 1)
        occupancy = self.occupancy.copy()
        occupancy[:, :, tops > surface_z + 1e-9 * self.resolution] = True
        return OccupancyGrid(occupancy, self.resolution, self.origin, {**self.metadata, "surface_z": surface_z})

    def crop(self, lo, shape, *, clearance: float) -> OccupancyGrid:
        """The box of ``shape`` voxels whose first voxel is ``lo``, left where it lies in the world.

        The crop's origin is this map's voxel ``lo`` corner, so a point keeps its
        coordinates. What lies beyond the crop is not lost to safety: every voxel of the
        crop whose cube comes within ``clearance`` of a blocked voxel beyond it is
        blocked too (the rule of :meth:`inflate`), and leaving the crop is forbidden like
        leaving any map, so a path planned on the crop with at most ``clearance`` keeps
        it from every blocked voxel of this map. ``metadata["crop"]`` records ``lo``,
        ``shape``, ``clearance`` and this map's fingerprint, ``metadata["clearance"]``
        the clearance (unless this map records a smaller one); the water surface is kept
        when it lies within the crop's height range.

        Parameters
        ----------
        lo : array_like of int, shape (3,)
            First voxel, ``>= 0``.
        shape : array_like of int, shape (3,)
            Voxels along x, y and z, ``>= 1``, with ``lo + shape <= self.shape``.
        clearance : float
            Metres, ``>= 0``: the largest clearance the crop will be planned with
            (0 for a point robot: then no voxel is added).

        Raises
        ------
        ValueError
            When the box is empty or does not lie inside the map, or for a bad clearance.
        """
        lo, size = (np.asarray(v, dtype=np.int64).reshape(-1) for v in (lo, shape))
        if lo.shape != (3,) or size.shape != (3,):
            raise InputError("a crop needs three voxel indices and three voxel counts")
        if np.any(lo < 0) or np.any(size < 1) or np.any(lo + size > np.array(self.shape)):
            dims = " x ".join(map(str, self.shape))
            raise InputError(f"crop {' '.join(map(str, size))} voxels from {' '.join(map(str, lo))} "
                             f"does not lie inside the {dims} map")
        clearance = float(clearance)
        if not np.isfinite(clearance) or clearance < 0:
            raise InputError(f"clearance must be a non-negative number of metres, got {clearance:g}")
        hi = lo + size
        occupancy = self.occupancy[lo[0]:hi[0], lo[1]:hi[1], lo[2]:hi[2]].copy()
        if clearance > 0:
            occupancy |= self._near_beyond(lo, hi, clearance)
        origin = self.origin + self.resolution * lo
        meta = {k: v for k, v in self.metadata.items() if k != "surface_z"}
        meta["crop"] = {"lo": lo.tolist(), "shape": size.tolist(), "clearance": clearance, "of": self.fingerprint()}
        meta["clearance"] = min(clearance, float(self.metadata.get("clearance", clearance)))
        if "surface_z" in self.metadata and origin[2] < self.surface_z <= self.origin[2] + self.resolution * hi[2]:
            meta["surface_z"] = self.surface_z
        return OccupancyGrid(occupancy, self.resolution, origin, meta)

    def _near_beyond(self, lo: np.ndarray, hi: np.ndarray, clearance: float) -> np.ndarray:
        """Voxels of the box ``[lo, hi)`` whose cube lies within ``clearance`` of a blocked voxel outside it."""
        reach = int(np.ceil(clearance / self.resolution)) + 1
        a, b = np.maximum(lo - reach, 0), np.minimum(hi + reach, np.array(self.shape))
        beyond = self.occupancy[a[0]:b[0], a[1]:b[1], a[2]:b[2]].copy()
        inner = tuple(slice(int(x), int(y)) for x, y in zip(lo - a, hi - a))
        beyond[inner] = False
        if not beyond.any():
            return np.zeros(tuple(hi - lo), dtype=bool)
        return inflate_cubes(beyond, clearance / self.resolution)[inner]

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

    def voxel_of(self, points: np.ndarray) -> np.ndarray:
        """Index of the voxel holding each point of the map, shape (..., 3), int64.

        As :meth:`world_to_index`, but a point on the map's upper faces gets the last voxel.
        """
        return np.minimum(self.world_to_index(points), np.array(self.shape) - 1)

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
        """Distance in metres from each voxel centre to the nearest blocked voxel's cube.

        Returns
        -------
        ndarray of float32, shape (nx, ny, nz)
            Zero inside obstacles, ``inf`` everywhere when nothing is blocked. The map's
            border is not an obstacle here: leaving the map is forbidden separately.
        """
        if not self.occupancy.any():
            return np.full(self.shape, np.inf, dtype=np.float32)
        # Centre to cube: per axis the gap is max(|d| - 1/2, 0) voxels.
        lattice = ndimage.distance_transform_edt(~self.occupancy, return_distances=False, return_indices=True)
        here = np.indices(self.shape)
        gap = np.maximum(np.abs(here - lattice) - 0.5, 0.0)
        field = self.resolution * np.sqrt(np.sum(gap**2, axis=0))
        field[self.occupancy] = 0.0
        return field.astype(np.float32)

    def inflate(self, radius: float) -> OccupancyGrid:
        """Block every voxel whose cube comes within ``radius`` metres of a blocked voxel's cube or of the map's outside.

        Rule and guarantee. Voxels ``u`` and ``v`` (integer indices) have closed cubes at
        distance ``resolution * sqrt(sum_a max(|u_a - v_a| - 1, 0)^2)``. The result blocks
        ``u`` exactly when that distance is below ``radius`` for some blocked ``v``
        (``radius = 0`` blocks nothing new). Everything outside the map counts as blocked:
        the voxels ``v`` beyond each face of the map are as blocked as any inside it, so a
        voxel ``i`` voxels from a face (0 for the outermost layer) is blocked when
        ``i * resolution < radius``. Proof that this keeps the clearance: a
        segment the checker accepts touches only voxels free in the result
        (:mod:`pierguard.collision.traversal`), so each of its points ``p`` lies in the
        closed cube of some free ``u``; for every blocked ``v``,
        ``dist(p, cube v) >= dist(cube u, cube v) >= radius``. Every point of an
        accepted path therefore keeps at least ``radius`` from every blocked cube, at any
        resolution and for clearances below one voxel too.

        Computation: the squared cube distance in voxel edges is an exact integer, found
        axis by axis and compared with ``(radius / resolution)^2``
        (:mod:`pierguard.world.inflation`).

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
            raise InputError(f"clearance must be a non-negative number of metres, got {radius:g}")
        diagonal = float(np.linalg.norm(np.asarray(self.shape, dtype=np.float64))) * self.resolution
        if radius > diagonal:  # outside the map is blocked too: no water would be left
            raise InputError(f"a clearance of {radius:g} m exceeds the map's own diagonal ({diagonal:.1f} m)")
        if radius == 0:
            inflated = self.occupancy
        else:
            check_grid_size(self.shape, "inflating the map", INFLATION_BYTES_PER_VOXEL)
            if self.occupancy.any():
                inflated = inflate_cubes(self.occupancy, radius / self.resolution)
            else:
                inflated = np.zeros(self.shape, dtype=bool)
            block_border(inflated, radius / self.resolution)
        meta = {**self.metadata, "inflation_radius": radius}
        return OccupancyGrid(inflated, self.resolution, self.origin, meta)


def block_border(occupancy: np.ndarray, radius: float) -> None:
    """Block, in place, the voxels whose cube lies within ``radius`` voxel edges of the map's outside.

    The outermost layer touches the outside (distance 0); layer ``i`` lies ``i`` edges
    from it, so the first ``i`` with ``i * i >= radius * radius`` stays as it was.
    """
    if radius <= 0:
        return
    layers = int(np.ceil(radius - 1e-12))
    while layers > 0 and (layers - 1) ** 2 >= radius * radius:
        layers -= 1
    for axis, n in enumerate(occupancy.shape):
        band = min(layers, n)
        index = [slice(None)] * 3
        index[axis] = slice(0, band)
        occupancy[tuple(index)] = True
        index[axis] = slice(n - band, n)
        occupancy[tuple(index)] = True
