"""Geo-referencing: a map's local frame (x east, y north, z up, metres) and WGS84.

A :class:`GeoOrigin` ties the map frame's ``(0, 0)`` to a latitude and longitude and
names the map height ``surface_z`` of the vertical datum (the water surface): depth
is ``surface_z - z`` and the altitude a mission carries (ArduSub's frame 3, relative
to home at the surface) is ``z - surface_z``, negative under water. Horizontal
conversion is local East-North-Up about the origin (pymap3d, WGS84 ellipsoid).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pierguard.errors import PierGuardError


class GeoError(PierGuardError):
    """A geo origin is missing or out of range."""


@dataclass(frozen=True)
class GeoOrigin:
    """WGS84 position of the map frame's origin and the height of the surface datum.

    Parameters
    ----------
    latitude, longitude : float
        Degrees, of the map point ``(0, 0)``.
    surface_z : float
        Map ``z`` (metres) of the water surface.
    """

    latitude: float
    longitude: float
    surface_z: float = 0.0

    def __post_init__(self) -> None:
        if not (math.isfinite(self.latitude) and -90.0 < self.latitude < 90.0):
            raise GeoError(f"latitude must lie strictly between -90 and 90 degrees, got {self.latitude}")
        if not (math.isfinite(self.longitude) and -180.0 <= self.longitude <= 180.0):
            raise GeoError(f"longitude must lie between -180 and 180 degrees, got {self.longitude}")
        if not math.isfinite(self.surface_z):
            raise GeoError(f"surface_z must be finite, got {self.surface_z}")

    def to_dict(self) -> dict:
        return {"latitude": self.latitude, "longitude": self.longitude, "surface_z": self.surface_z}

    @classmethod
    def from_dict(cls, data: dict) -> GeoOrigin:
        try:
            return cls(float(data["latitude"]), float(data["longitude"]), float(data.get("surface_z", 0.0)))
        except (KeyError, TypeError, ValueError) as exc:
            raise GeoError(f"bad geo origin {data!r}: {exc}") from None


def to_geodetic(points: np.ndarray, origin: GeoOrigin) -> np.ndarray:
    """Map points (k, 3) in metres to (k, 3) latitude, longitude (degrees) and altitude ``z - surface_z``."""
    import pymap3d

    points = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    up = points[:, 2] - origin.surface_z
    lat, lon, _ = pymap3d.enu2geodetic(points[:, 0], points[:, 1], up, origin.latitude, origin.longitude, 0.0)
    return np.column_stack([lat, lon, up])


def from_geodetic(geodetic: np.ndarray, origin: GeoOrigin) -> np.ndarray:
    """Inverse of :func:`to_geodetic`: (k, 3) latitude, longitude, altitude to map metres.

    The altitude stands in for the ellipsoidal height, which differs by about
    ``d^2 / 2R`` at a distance ``d`` from the origin; the horizontal error this leaves
    is about ``d^3 / 2R^2``, 12 micrometres at 1 km.
    """
    import pymap3d

    geodetic = np.asarray(geodetic, dtype=np.float64).reshape(-1, 3)
    lat, lon, up = geodetic.T
    east, north, _ = pymap3d.geodetic2enu(lat, lon, up, origin.latitude, origin.longitude, 0.0)
    return np.column_stack([east, north, up + origin.surface_z])
