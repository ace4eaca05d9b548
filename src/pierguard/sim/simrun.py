"""A finished simulation: its arrays at the control rate, its events and the figures it reports."""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from pierguard.sim.battery import HOTEL_LOAD_W, drain, pack_figures
from pierguard.sim.hull import Contact
from pierguard.sim.route import Route
from pierguard.sim.thrusters import electrical_power
from pierguard.sim.vehicle import state_records

MODES = ("mission", "escape", "done", "disarmed", "surface", "depth-hold", "manual")
"""What the vehicle flies at a sample: the mission, the planned escape, nothing (finished), or an ArduSub failsafe:
thrusters off, SURFACE, depth hold (ALT_HOLD), MANUAL with no pilot input."""


@dataclass
class SimRun:
    """A finished simulation, all arrays at the control rate.

    Attributes
    ----------
    time : ndarray (n,)
    state : ndarray (n, 20)
        NED position, Euler angles, body velocities, thrusts (:data:`~pierguard.sim.vehicle.STATE_FIELDS`; by name
        through :attr:`states`).
    position : ndarray (n, 3)
        Map metres (east, north, up).
    cross_track : ndarray (n,)
        Distance, m, to the planned route.
    mode : ndarray (n,) of int
        Index into :data:`MODES`.
    imu : ndarray (n,) of :data:`~pierguard.sim.sensors.IMU_DTYPE`
        The readings: ``accel`` (3) m/s^2, ``gyro`` (3) rad/s, ``pressure`` mbar, ``depth`` m, ``heading`` rad.
    events : list of Event
    outcome : str
        ``arrived``, ``surfaced``, ``held`` (a depth hold followed to its end), ``adrift`` (floating when the watch
        ended), ``contact`` (the hull touched the map), ``stranded`` (no escape could be planned) or ``timeout``.
    contact : Contact or None
        The hull's first contact with the map.
    escape : ndarray (k, 3) or None
        The emergency route flown, map metres.
    stepped_out : bool
        Whether the escape starts with a step back out to the clearance (see :mod:`pierguard.sim.escape`).
    estimate : ndarray (n, 6)
        What the vehicle believed: map position (3) and Euler angles (3) (the true ones under ideal navigation).
    clearance : ndarray (n,) or None
        The hull's clearance, m, at each sample (:func:`~pierguard.sim.proximity.hull_clearance`).
    failsafe : dict or None
        The response that acted (:class:`~pierguard.sim.failsafe.Response`, else the first) and the run's outcome.
    failsafes : list of dict
        Every trigger's (and the lost link's) response, in time order.
    camera : dict
        The flown camera poses (:meth:`Camera.poses`): ``time``, ``position`` (m, 3) map metres, ``yaw`` (map),
        ``tilt`` and ``kind`` (``still`` or ``video``), from the stills taken and every
        :data:`VIDEO_SPACING` metres flown while recording.
    """

    time: np.ndarray
    state: np.ndarray
    position: np.ndarray
    cross_track: np.ndarray
    mode: np.ndarray
    imu: np.ndarray
    events: list
    outcome: str
    contact: Contact | None
    route: Route
    escape: np.ndarray | None
    stepped_out: bool
    energy: float
    wall_time: float
    settings: dict = field(default_factory=dict)
    camera: dict = field(default_factory=dict)
    estimate: np.ndarray | None = None
    failsafe: dict | None = None
    navigation: dict = field(default_factory=dict)
    failsafes: list = field(default_factory=list)
    clearance: np.ndarray | None = None

    @property
    def states(self) -> np.ndarray:
        """:attr:`state` as records (n,) of :data:`~pierguard.sim.vehicle.STATE_DTYPE` (a view: ``position``,
        ``attitude``, ``velocity``, ``rates``, ``thrust``)."""
        return state_records(self.state)

    @cached_property
    def pack(self) -> dict:
        """The battery over the run (:func:`~pierguard.sim.battery.drain`): the thrusters' power and the hotel load."""
        return drain(self.time, electrical_power(self.states["thrust"]) + HOTEL_LOAD_W)

    @property
    def duration(self) -> float:
        return float(self.time[-1]) if len(self.time) else 0.0

    def summary(self) -> dict:
        """JSON-ready figures of the run."""
        mission = self.mode == 0
        track = self.cross_track[mission] if np.any(mission) else self.cross_track
        trigger = next((e for e in self.events if e.kind.startswith("trigger:")), None)
        return {
            "outcome": self.outcome,
            "duration_s": round(self.duration, 3),
            "cross_track_rms_m": round(float(np.sqrt(np.mean(track**2))), 4),
            "cross_track_max_m": round(float(np.max(track)), 4),
            "energy_wh": round(self.energy / 3600.0, 4),
            **pack_figures(self.time, self.pack),
            "hull_contact": None if self.contact is None else {
                "time": round(self.contact.time, 3), "position": [round(float(v), 3) for v in self.contact.position],
                "voxel": list(self.contact.voxel), "outside_map": self.contact.outside},
            "trigger": None if trigger is None else trigger.to_dict(),
            "final_position": [round(float(v), 4) for v in self.position[-1]],
            "stills": int(np.count_nonzero(np.asarray(self.camera.get("kind", [])) == "still")),
            "video_s": round(float(self.camera.get("video_s", 0.0)), 2),
            "real_time_factor": round(self.duration / max(self.wall_time, 1e-9), 1),
            **self.navigation_figures(),
            "failsafe": self.failsafe,
            "failsafes": self.failsafes,
            **self.settings,
        }

    @cached_property
    def position_error(self) -> np.ndarray:
        """m (n,): distance from the estimated to the true position."""
        if self.estimate is None:
            return np.zeros(len(self.time))
        return np.linalg.norm(self.estimate[:, :3] - self.position, axis=1)

    def navigation_figures(self) -> dict:
        error = self.position_error
        clearance = self.clearance if self.clearance is not None else np.empty(0)
        return {**self.navigation,
                "position_error_rms_m": round(float(np.sqrt(np.mean(error**2))), 4) if len(error) else 0.0,
                "position_error_max_m": round(float(np.max(error)), 4) if len(error) else 0.0,
                "min_hull_clearance_m": round(float(np.min(clearance)), 4) if len(clearance) else None}
