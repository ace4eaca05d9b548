"""Guidance and control: a line-of-sight velocity law along the route, and PID-type attitude and velocity loops.

Guidance is Fossen's lookahead-based line-of-sight law applied to the velocity of a
holonomic vehicle (Fossen 2021, Sec. 12.4; Breivik & Fossen 2009): on the active leg
with unit tangent ``t`` and cross-track vector ``e`` (from the leg to the vehicle),
the desired velocity is ``U (D t - e) / sqrt(D^2 + |e|^2)`` with lookahead ``D``. The
speed ``U`` obeys the cruise speed, an acceleration limit and a slow-down before each
corner and the last waypoint. The controller turns the desired NED velocity and
heading into a body wrench: feed-forward of damping and restoring forces plus
proportional-integral velocity feedback (integral in NED, so it cancels a steady
current), PD roll/pitch stabilisation, PD heading control (the loops ArduSub's
position and attitude controllers close; gains here are this module's own).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numba import njit

from pierguard.sim.frames import rotation
from pierguard.sim.vehicle import ATTITUDE, TWIST

DEFAULT_LOOKAHEAD = 0.5
"""m: lookahead distance ``D`` of the line-of-sight law."""
DEFAULT_ACCELERATION = 0.25
"""m/s^2: acceleration limit of the guidance speed profile."""
MAX_SPEED = 1.0
"""m/s: the fastest cruise speed accepted (the BlueROV2 Heavy reaches about 1.5 m/s)."""
CORNER_SPEED_SHARE = 0.2
"""Share of the cruise speed kept through a right-angle (or sharper) corner."""


class Gains(NamedTuple):
    """Controller gains: velocity loop (1/s, 1/s^2), attitude loops (natural frequencies rad/s, damping ratio)."""

    velocity: float = 3.0
    velocity_integral: float = 3.0
    integral_limit: float = 3.0
    tilt_frequency: float = 8.0
    yaw_frequency: float = 1.5
    damping_ratio: float = 1.0


@njit(cache=True)
def control(model, x, v_desired, yaw_desired, integral, dt, gains):
    """Body wrench (6,) N, N m for a desired NED velocity (3,) and heading, and the updated NED velocity integral (3,).

    ``integral`` (3,) accumulates the NED velocity error in metres, clamped to ``gains.integral_limit``.
    """
    roll, pitch, yaw = x[ATTITUDE]
    nu = x[TWIST]
    R = rotation(roll, pitch, yaw)
    error_ned = v_desired - R @ nu[:3]
    integral = np.minimum(np.maximum(integral + error_ned * dt, -gains.integral_limit), gains.integral_limit)
    v_body = R.T @ v_desired
    error_body = R.T @ error_ned
    push_body = R.T @ integral
    mass = model.mass + model.added
    inertia = model.inertia + model.added[3:]
    sr, cr, sp, cp = np.sin(roll), np.cos(roll), np.sin(pitch), np.cos(pitch)
    W, B = model.weight, model.buoyancy
    wrench = np.empty(6)
    for i in range(3):
        drag = (model.linear[i] + model.quadratic[i] * abs(v_body[i])) * v_body[i]
        wrench[i] = drag + mass[i] * (gains.velocity * error_body[i] + gains.velocity_integral * push_body[i])
    # Cancel the net weight (restoring force g[:3] of Fossen eq. 4.6).
    wrench[0] += (W - B) * sp
    wrench[1] += -(W - B) * cp * sr
    wrench[2] += -(W - B) * cp * cr
    wt, wy = gains.tilt_frequency, gains.yaw_frequency
    z = gains.damping_ratio
    wrench[3] = inertia[0] * (-wt * wt * roll - 2 * z * wt * nu[3])
    wrench[4] = inertia[1] * (-wt * wt * pitch - 2 * z * wt * nu[4])
    yaw_error = (yaw_desired - yaw + np.pi) % (2 * np.pi) - np.pi
    wrench[5] = inertia[2] * (wy * wy * yaw_error - 2 * z * wy * nu[5])
    return wrench, integral


class Legs(NamedTuple):
    """A polyline route's legs as the compiled guidance takes them."""

    waypoints: np.ndarray
    """NED points (k, 3)."""
    tangents: np.ndarray
    """Unit directions (k - 1, 3) of the legs."""
    lengths: np.ndarray
    """m (k - 1,)."""
    corner_speed: np.ndarray
    """m/s (k - 1,): the speed kept through the corner at each leg's end (0 at the last)."""


class Profile(NamedTuple):
    """The speed profile of :class:`LineOfSight`: its cruise speed and limits (see its parameters)."""

    speed: float
    acceptance: float
    lookahead: float
    acceleration: float
    lag: float


PROFILE_DTYPE = np.dtype([(name, np.float64) for name in Profile._fields])
"""A :class:`Profile` as the compiled guidance takes it: a record array (1,) (an array argument is typed faster than
a tuple)."""


@dataclass
class LineOfSight:
    """Line-of-sight guidance along a polyline route (NED metres) with a speed profile.

    Parameters
    ----------
    waypoints : ndarray, shape (k, 3)
        NED route, ``k >= 2``.
    speed : float
        Cruise speed, m/s.
    headings : ndarray, shape (k,), optional
        Heading (clockwise from north, radians) to hold on the leg towards each waypoint;
        by default the leg's own direction.
    acceptance : float
        Distance, m, within which the last waypoint counts as reached.
    lag : float
        Time constant, s, of the velocity loop: the slow-down before a corner starts
        ``lag`` times the commanded speed earlier, the distance the vehicle runs on
        while its speed follows the command.
    """

    waypoints: np.ndarray
    speed: float
    headings: np.ndarray | None = None
    acceptance: float = 0.2
    lookahead: float = DEFAULT_LOOKAHEAD
    acceleration: float = DEFAULT_ACCELERATION
    lag: float = 1.0 / Gains().velocity

    def __post_init__(self) -> None:
        self.waypoints = np.asarray(self.waypoints, dtype=np.float64)
        keep = np.r_[True, np.linalg.norm(np.diff(self.waypoints, axis=0), axis=1) > 1e-9]
        if self.headings is not None:
            self.headings = np.asarray(self.headings, dtype=np.float64)[keep]
        self.waypoints = self.waypoints[keep]
        legs = np.diff(self.waypoints, axis=0)
        self.lengths = np.linalg.norm(legs, axis=1)
        self.tangents = legs / self.lengths[:, None]
        self.remaining = np.r_[np.cumsum(self.lengths[::-1])[::-1], 0.0]
        turns = np.arccos(np.clip(np.sum(self.tangents[:-1] * self.tangents[1:], axis=1), -1, 1))
        share = np.clip(1 - (1 - CORNER_SPEED_SHARE) * turns / (np.pi / 2), CORNER_SPEED_SHARE, 1.0)
        self.corner_speed = np.r_[share * self.speed, 0.0]
        self.leg = 0
        self.command = np.zeros(3)
        self.yaw = self._leg_heading(0, 0.0)
        self.legs = Legs(self.waypoints, self.tangents, self.lengths, self.corner_speed)
        self.profile = np.array([Profile(self.speed, self.acceptance, self.lookahead, self.acceleration, self.lag)],
                                dtype=PROFILE_DTYPE)

    def _leg_heading(self, leg: int, current: float) -> float:
        if self.headings is not None:
            return float(self.headings[leg + 1])
        t = self.tangents[leg]
        return float(np.arctan2(t[1], t[0])) if np.hypot(t[0], t[1]) > 0.2 else current

    def cross_track(self, position: np.ndarray) -> float:
        """Distance (m) from ``position`` (3,) NED to the nearest point of the whole route."""
        return cross_track(self.waypoints, self.tangents, self.lengths, np.asarray(position, dtype=np.float64))

    def step(self, position: np.ndarray, dt: float) -> tuple[np.ndarray, float, bool]:
        """Desired NED velocity (3,), heading and whether the route is finished, for the vehicle at ``position``."""
        self.leg, done = los_command(self.legs, self.profile, self.leg, np.asarray(position, dtype=np.float64),
                                     self.command, dt)
        if done:
            return self.command.copy(), self.yaw, True
        self.yaw = self._leg_heading(self.leg, self.yaw)
        return self.command.copy(), self.yaw, False


@njit(cache=True)
def cross_track(waypoints, tangents, lengths, position):
    """Distance (m) from ``position`` (3,) to the nearest point of the polyline ``waypoints`` (k, 3)."""
    best = np.inf
    for i in range(lengths.shape[0]):
        d = position - waypoints[i]
        s = min(max(d[0] * tangents[i, 0] + d[1] * tangents[i, 1] + d[2] * tangents[i, 2], 0.0), lengths[i])
        e = d - s * tangents[i]
        best = min(best, e[0] * e[0] + e[1] * e[1] + e[2] * e[2])
    return np.sqrt(best)


@njit(cache=True)
def los_command(legs, profile, leg, position, command, dt):
    """One step of :class:`LineOfSight` along ``legs`` (:class:`Legs`) under ``profile`` (a :data:`PROFILE_DTYPE`
    record array (1,)) from leg ``leg``: updates ``command`` (3,) in place; returns the leg and whether it finished."""
    waypoints, tangents, lengths, corner_speed = legs
    p = profile[0]
    speed, acceptance, lookahead, acceleration, lag = p.speed, p.acceptance, p.lookahead, p.acceleration, p.lag
    last_leg = lengths.shape[0] - 1
    while True:
        a, t, length = waypoints[leg], tangents[leg], lengths[leg]
        along = (position - a) @ t
        if along < length or leg == last_leg:
            break
        leg += 1
    last = leg == last_leg
    to_end = max(length - along, 0.0)
    if last and np.linalg.norm(position - waypoints[-1]) < acceptance:
        command[:] = 0.0
        return leg, True
    foot = a + min(max(along, 0.0), length) * t
    error = position - foot
    if last and along >= length:
        direction = waypoints[-1] - position
        lateral = np.linalg.norm(direction)
        direction = direction / max(lateral, 1e-9)
        to_end = lateral
    else:
        direction = lookahead * t - error
        direction = direction / np.linalg.norm(direction)
    brake = max(to_end - lag * np.linalg.norm(command), 0.0)
    limit = min(speed, np.sqrt(corner_speed[leg] ** 2 + 2 * acceleration * brake))
    if last:
        limit = min(limit, max(0.5 * to_end, 0.02))
    desired = limit * direction
    change = desired - command
    step = acceleration * dt
    norm = np.linalg.norm(change)
    if norm <= step:
        command[:] = desired
    else:
        command[:] = command + change * (step / norm)
    return leg, False
