"""The aiding sensors of a BlueROV2 under a pier: a Doppler velocity log with bottom lock, and an acoustic USBL fix.

DVL (Water Linked DVL A50, published figures): four beams, 0.05-50 m altitude, ping
rate by range mode (15 Hz below 0.6 m, 10 Hz to 3 m, 5 Hz to 14 m, 3 Hz beyond),
long-term accuracy 1 % (standard edition; taken here as the 2-sigma bound of a scale
error drawn once per run). The beams' tilt from the vertical
(:data:`BEAM_TILT`) is this module's assumption, as are the per-ping noise and the
rules of lock: each beam is a ray through the map; it returns from the seabed when it
first meets the ground within range at an incidence below :data:`INCIDENCE_LIMIT`
(a beam leaving the map's side meets the seabed beyond it); a beam that first meets a
pile, a wall or anything standing above the local seabed returns from a stationary
target, valid unless nearer than :data:`NEAR_STRUCTURE` (the structure's echo swamps
it); a velocity needs :data:`BEAMS_NEEDED` valid beams. The scale error of a
run (the 1 % accuracy) is drawn once per run and is what makes dead reckoning drift.

USBL (an acoustic fix from a transceiver hung at the surface where the mission starts,
as Water Linked's Underwater GPS is deployed): a fix every :attr:`UsblSpec.period` s,
:attr:`UsblSpec.latency` s old when it arrives, noise growing with the slant range, and
none while the straight acoustic path is blocked by the structure (a shadow). These
figures are assumptions of the order that USBL makers state, not a datasheet's.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit
from scipy import ndimage

from pierguard.errors import PierGuardError
from pierguard.sim.frames import ned_to_enu
from pierguard.world.grid import OccupancyGrid

BEAM_TILT = np.deg2rad(22.5)
"""rad: each DVL beam's tilt from the body's down axis (assumed)."""
BEAM_AZIMUTHS = np.deg2rad([45.0, 135.0, 225.0, 315.0])
INCIDENCE_LIMIT = np.deg2rad(50.0)
"""rad: beyond this angle between a beam and the seabed's vertical the echo is lost (assumed)."""
BEAMS_NEEDED = 3
NEAR_STRUCTURE = 1.0
"""m: a beam meeting structure nearer than this along the beam is lost (assumed)."""
STANDING = 0.5
"""m: ground standing more than this above the lowest ground within :data:`NEIGHBOURHOOD` is structure, not seabed."""
NEIGHBOURHOOD = 1.0


@dataclass(frozen=True)
class DvlSpec:
    """A DVL: altitude range (m), scale accuracy (1-sigma share of the speed), per-ping noise (m/s)."""

    name: str
    min_altitude: float = 0.05
    max_altitude: float = 50.0
    scale_sigma: float = 0.005
    noise: float = 0.003

    def rate(self, altitude: float) -> float:
        """Hz: the ping rate at ``altitude`` (Water Linked's range modes)."""
        return 15.0 if altitude < 0.6 else 10.0 if altitude < 3.0 else 5.0 if altitude < 14.0 else 3.0


@dataclass(frozen=True)
class UsblSpec:
    """A USBL: period between fixes (s), latency (s), noise ``base + share * slant range`` (m, 1-sigma)."""

    name: str
    period: float = 1.0
    latency: float = 0.5
    base_noise: float = 0.1
    range_share: float = 0.01


DVLS = {"a50": DvlSpec("a50")}
"""DVL name -> spec (the registry ``--dvl`` lists)."""
USBLS = {"ugps": UsblSpec("ugps")}
"""USBL name -> spec (the registry ``--usbl`` lists)."""


def _fitted(registry: dict, option: str, name: str | None):
    """The spec ``name`` of ``registry`` (None for ``none``: not fitted); an unknown name is refused for ``option``."""
    if name in (None, "none"):
        return None
    if name not in registry:
        raise PierGuardError(f"{option} {name!r}: choose one of {', '.join([*registry, 'none'])}")
    return registry[name]


def dvl_spec(name: str | None) -> DvlSpec | None:
    return _fitted(DVLS, "--dvl", name)


def usbl_spec(name: str | None) -> UsblSpec | None:
    return _fitted(USBLS, "--usbl", name)


def seabed_map(occupancy: np.ndarray, resolution: float) -> tuple[np.ndarray, np.ndarray]:
    """Per column (nx, ny): the ground's top layer (first free index from the bottom) and whether that ground is seabed
    (no higher than :data:`STANDING` above the lowest ground within :data:`NEIGHBOURHOOD`)."""
    nz = occupancy.shape[2]
    top = np.where(occupancy.all(axis=2), nz, np.argmin(occupancy, axis=2)).astype(np.int64)
    reach = 2 * int(np.ceil(NEIGHBOURHOOD / resolution)) + 1
    lowest = ndimage.minimum_filter(top, size=reach, mode="nearest")
    return top, (top - lowest) * resolution <= STANDING + 1e-9


@njit(cache=True)
def cast_beam(occupancy, origin, resolution, ground_top, seabed, start, direction, max_range):
    """Range (m) along a unit ``direction`` (3,) from ``start`` (3,) map metres to the first blocked voxel, and what
    it is: 1 seabed, 2 clutter, 0 nothing within ``max_range`` or the map."""
    nx, ny, nz = occupancy.shape
    step = 0.25 * resolution
    travelled = 0.0
    while travelled <= max_range:
        p = start + travelled * direction
        i = int(np.floor((p[0] - origin[0]) / resolution))
        j = int(np.floor((p[1] - origin[1]) / resolution))
        k = int(np.floor((p[2] - origin[2]) / resolution))
        if i < 0 or j < 0 or k < 0 or i >= nx or j >= ny or k >= nz:
            return travelled, 0
        if occupancy[i, j, k]:
            return travelled, 1 if (seabed[i, j] and k < ground_top[i, j]) else 2
        travelled += step
    return max_range, 0


class Dvl:
    """A DVL fitted to the vehicle, on ``grid``, drawing its noise and its run's scale error from ``rng``."""

    def __init__(self, spec: DvlSpec, grid: OccupancyGrid, rng: np.random.Generator) -> None:
        self.spec, self.grid, self.rng = spec, grid, rng
        self.top, self.seabed = seabed_map(grid.occupancy, grid.resolution)
        self.scale = 1.0 + spec.scale_sigma * float(rng.standard_normal())
        self.next_time = 0.0
        self.altitude = 1.0
        self.locked = True
        self.pings = self.lost = 0

    def beams(self, rotation_ned: np.ndarray) -> np.ndarray:
        """Unit beam directions (4, 3) in map axes (east, north, up) for a body-to-NED rotation (3, 3)."""
        s, c = np.sin(BEAM_TILT), np.cos(BEAM_TILT)
        body = np.column_stack([s * np.cos(BEAM_AZIMUTHS), s * np.sin(BEAM_AZIMUTHS), np.full(4, c)])
        return ned_to_enu(body @ rotation_ned.T)

    def sample(self, t: float, position: np.ndarray, rotation_ned: np.ndarray, velocity_body: np.ndarray):
        """The body-frame velocity (3,) the DVL reports at ``t``, or None (no ping due, or no bottom lock)."""
        if t + 1e-9 < self.next_time:
            return None
        self.next_time = t + 1.0 / self.spec.rate(self.altitude)
        self.pings += 1
        spec, grid = self.spec, self.grid
        returns, altitudes = 0, []
        for direction in self.beams(rotation_ned):
            reach = spec.max_altitude / max(-direction[2], 1e-3)
            distance, kind = cast_beam(grid.occupancy, grid.origin, grid.resolution, self.top, self.seabed,
                                       np.asarray(position, dtype=np.float64), direction, reach)
            altitude = distance * -direction[2]
            incidence = np.arccos(np.clip(-direction[2], -1.0, 1.0))
            if incidence > INCIDENCE_LIMIT or altitude < spec.min_altitude:
                continue
            if kind == 1:
                returns += 1
                altitudes.append(altitude)
            elif kind == 0 and distance < reach:  # the seabed beyond the map's side: a return, of unknown altitude
                returns += 1
            elif kind == 2 and distance >= NEAR_STRUCTURE:
                returns += 1
        self.locked = returns >= BEAMS_NEEDED
        if not self.locked:
            self.lost += 1
            return None
        self.altitude = float(np.mean(altitudes)) if altitudes else self.altitude
        return self.scale * np.asarray(velocity_body) + spec.noise * self.rng.standard_normal(3)


class Usbl:
    """A USBL fix of the vehicle from a transceiver at ``topside`` (3,) map metres, on ``grid``."""

    def __init__(self, spec: UsblSpec, grid: OccupancyGrid, topside: np.ndarray, rng: np.random.Generator) -> None:
        from pierguard.collision.safemap import SafeMap

        self.spec, self.rng = spec, rng
        self.topside = np.asarray(topside, dtype=np.float64)
        self.raw = SafeMap(grid, 0.0)
        self.queue: list[tuple[float, np.ndarray]] = []
        self.next_time = 0.0
        self.fixes = self.shadowed = 0

    def sample(self, t: float, position: np.ndarray):
        """The fix (map metres, (3,)) that arrives at ``t`` and the time it was taken, or None."""
        if t + 1e-9 >= self.next_time:
            self.next_time = t + self.spec.period
            if self.raw.segment_free(self.topside, np.asarray(position, dtype=np.float64)):
                sigma = self.spec.base_noise + self.spec.range_share * float(np.linalg.norm(position - self.topside))
                self.queue.append((t, np.asarray(position) + sigma * self.rng.standard_normal(3)))
                self.fixes += 1
            else:
                self.shadowed += 1
        if self.queue and t + 1e-9 >= self.queue[0][0] + self.spec.latency:
            taken, fix = self.queue.pop(0)
            return taken, fix
        return None

    def sigma(self, fix: np.ndarray) -> float:
        return self.spec.base_noise + self.spec.range_share * float(np.linalg.norm(fix - self.topside))
