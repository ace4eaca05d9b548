"""One control period of a run: sense, log, check the hull, watch and answer the safety monitor, steer, advance.

:func:`fly` steps a :class:`FlightState` (what changes along the run) under a :class:`Setup`
(what the run is flown with) and fills a :class:`Log`; :mod:`pierguard.sim.run` builds
them and turns the log into a :class:`~pierguard.sim.simrun.SimRun`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, NamedTuple

import numpy as np

from pierguard.sim.battery import HOTEL_LOAD_W, Pack
from pierguard.sim.camera_log import Camera
from pierguard.sim.escape import EscapeError, escape_route
from pierguard.sim.failsafe import (
    CONTINUE,
    CRASH_ANGLE,
    DEPTH_HOLD,
    DISARM,
    ESCAPE,
    MANUAL,
    SURFACE,
    Response,
    response_to,
)
from pierguard.sim.faults import external_wrench
from pierguard.sim.frames import enu_to_ned, ned_to_enu, rotation
from pierguard.sim.guidance import Gains, LineOfSight, control
from pierguard.sim.hull import HALF_EXTENTS, Contact, check_hull, hull_touches
from pierguard.sim.navigation import NavigationSystem
from pierguard.sim.proximity import predicted_contact
from pierguard.sim.route import Route
from pierguard.sim.runner import MissionRunner
from pierguard.sim.safety import CommandLimiter, Event, SafetyLimits, SafetyMonitor
from pierguard.sim.sensors import IMU_DTYPE, Reading, Sensors, specific_force
from pierguard.sim.simrun import MODES
from pierguard.sim.thrusters import allocate, electrical_power, thrust_limits
from pierguard.sim.vehicle import (
    ATTITUDE,
    POSITION,
    RATES,
    STATE_DTYPE,
    THRUST,
    VELOCITY,
    Model,
    derivative,
    rk4,
    state_array,
)
from pierguard.world.grid import OccupancyGrid

__all__ = ["CONTROL_RATE", "ESCAPE_SPEED", "FAILSAFE_WATCH", "GUARD_MARGIN", "HEARTBEAT_RATE", "PHYSICS_STEP",
           "FlightState", "Log", "Pending", "Sample", "Setup", "fly"]

PHYSICS_STEP = 0.01
"""s: Runge-Kutta step."""
CONTROL_RATE = 50.0
"""Hz: guidance, control, sensors, navigation and safety monitor."""
HEARTBEAT_RATE = 1.0
"""Hz: ground-station heartbeats (as QGroundControl sends them)."""
GUARD_MARGIN = 0.05
"""m: the safety monitor's margin around the hull box."""
ESCAPE_SPEED = 0.3
"""m/s: cruise speed of the emergency escape."""
FAILSAFE_WATCH = 120.0
"""s: how long a failsafe's float, climb or hold is followed before the run ends."""
SURFACED = 0.15
"""m: the hull centre this close under the surface has surfaced."""
HOLD_GAIN = 1.0
"""1/s: depth hold's climb rate per metre of depth error (at most ``MAX_HOLD_RATE``)."""
MAX_HOLD_RATE = 0.5
MISSION, ESCAPING, DONE = (MODES.index(name) for name in ("mission", "escape", "done"))
ACTION_MODES = {DISARM: "disarmed", MANUAL: "manual", SURFACE: "surface", DEPTH_HOLD: "depth-hold"}
"""The mode each of ArduSub's failsafe actions flies."""
ENDED_OUTCOMES = {"depth-hold": "held", "disarmed": "adrift", "manual": "adrift", "surface": "adrift"}
"""The outcome of a failsafe mode followed to the end of its watch."""
_HULL_REACH = float(np.linalg.norm(HALF_EXTENTS))


@dataclass
class Setup:
    """What a run is flown with, fixed from its start: the map, route, vehicle, sensors, monitor and response."""

    grid: OccupancyGrid
    route: Route
    faults: tuple
    limits: SafetyLimits
    model: Model
    inverse: np.ndarray
    """The thrust allocation's pseudo-inverse (8, 6)."""
    gains: Gains
    parameters: dict
    """ArduSub parameters, name -> value."""
    response: str
    climb: float
    """m/s: SURFACE's climb rate."""
    currents: np.ndarray
    """NED current (capacity, 3) m/s at each control period, and its rate in ``current_rates``."""
    current_rates: np.ndarray
    sensors: Sensors
    nav: NavigationSystem
    monitor: SafetyMonitor
    limiter: CommandLimiter
    camera: Camera
    runner: MissionRunner | None
    """The mission runner where a flight plan is flown (its camera actions are recorded)."""
    comm_loss: float
    """s: when the tether is lost (inf: never)."""
    escape_allowance: float
    """s: how long the planned escape may take."""
    surface_z: float
    """The map's height of the water surface, m."""
    period: float = 1.0 / CONTROL_RATE
    substeps: int = int(round(1.0 / CONTROL_RATE / PHYSICS_STEP))


class Pending(NamedTuple):
    """A failsafe response waiting for its delay, with its record in the run's list of failsafes."""

    due: float
    response: Response
    record: dict


@dataclass
class FlightState:
    """What changes along a run: the true state, the mode and what it flies by, and what has happened so far."""

    x: np.ndarray
    """The true state (20,) (:data:`~pierguard.sim.vehicle.STATE_FIELDS`)."""
    guidance: LineOfSight | MissionRunner
    deadline: float
    end_point: np.ndarray
    """NED point (3,) held at the mission's end while a failsafe is still to come."""
    link: list
    """The lost link's ``(time, Response)`` still to come, in time order."""
    mode: int = MISSION
    outcome: str = "timeout"
    pack: Pack = field(default_factory=Pack)
    limits: tuple[float, float] = (0.0, 0.0)
    """N: the thrusters' forward and reverse limits at the pack's voltage."""
    command: np.ndarray = field(default_factory=lambda: np.zeros(8))
    external: np.ndarray = field(default_factory=lambda: np.zeros(6))
    integral: np.ndarray = field(default_factory=lambda: np.zeros(3))
    pending: Pending | None = None
    acting: dict | None = None
    failsafes: list = field(default_factory=list)
    events: list = field(default_factory=list)
    escape: np.ndarray | None = None
    stepped: bool = False
    hold_z: float = 0.0
    hold_yaw: float = 0.0
    contact: Contact | None = None
    previous: tuple | None = None
    """The last sample's map position and Euler angles, for the hull's sweep."""

    def __post_init__(self) -> None:
        self.limits = thrust_limits(self.pack.voltage)

    @property
    def mode_name(self) -> str:
        return MODES[self.mode]

    def link_due_by(self, t: float) -> bool:
        """Whether the lost link's next response comes by ``t``."""
        return bool(self.link) and self.link[0][0] <= t


class Sample(NamedTuple):
    """What one control period sees."""

    t: float
    R: np.ndarray
    """The true body-to-NED rotation (3, 3)."""
    reading: Reading
    est: np.ndarray
    """The state (20,) the controller and monitor see (read by the named slices of
    :data:`~pierguard.sim.vehicle.STATE_FIELDS`, as the true one)."""
    position: np.ndarray
    """The true map position (3,)."""
    est_position: np.ndarray
    """The believed map position (3,)."""
    deviation: float
    """m: the believed cross-track error (0 off the mission)."""


class Log:
    """The run's samples at the control rate, up to ``capacity`` of them."""

    def __init__(self, capacity: int) -> None:
        self.times = np.empty(capacity)
        self.states = np.empty(capacity, STATE_DTYPE)
        self.estimates = np.empty((capacity, 6))
        """Believed map position (3) and Euler angles (3)."""
        self.track = np.empty(capacity)
        self.modes = np.empty(capacity, dtype=np.int64)
        self.imu = np.empty(capacity, IMU_DTYPE)
        self._flat = state_array(self.states)

    def __len__(self) -> int:
        return len(self.times)

    def record(self, n: int, flight: FlightState, sample: Sample) -> None:
        """Log sample ``n``."""
        self.times[n], self._flat[n], self.modes[n] = sample.t, flight.x, flight.mode
        self.track[n] = sample.deviation if flight.mode == MISSION else np.nan
        self.estimates[n, :3], self.estimates[n, 3:] = sample.est_position, sample.est[ATTITUDE]
        self.imu[n] = sample.reading.record()


def fly(setup: Setup, flight: FlightState, log: Log, progress: Callable[[int], None] | None = None) -> int:
    """Step ``flight`` until it ends or ``log`` is full; the index of the last sample logged.

    ``progress(n)`` is called every 250 periods."""
    n = 0
    for n in range(len(log)):
        sample = sense(setup, flight, n)
        log.record(n, flight, sample)
        if touched(setup, flight, log, n, sample) or answer(setup, flight, sample) or ended(setup, flight, sample.t):
            break
        flight.external = external_wrench(setup.faults, sample.t)
        if steer(setup, flight, log, n, sample):
            break
        advance(setup, flight, n)
        if progress is not None and n % 250 == 0:
            progress(n)
    return n


def sense(setup: Setup, flight: FlightState, n: int) -> Sample:
    """Period ``n``'s sensor reading and estimate (the heartbeat sent while the link holds)."""
    t = n * setup.period
    x, monitor = flight.x, setup.monitor
    R = rotation(*x[ATTITUDE])
    dx = derivative(setup.model, x, flight.command, flight.external, setup.currents[n], setup.current_rates[n], 1.0)
    force = specific_force(dx[VELOCITY], x[VELOCITY], x[RATES], R)
    reading = setup.sensors.sample(t, force, x[RATES], setup.surface_z + x[POSITION][2], x[ATTITUDE][2])
    est = setup.nav.step(t, x, R, reading)
    if t < setup.comm_loss and t - monitor.last_heartbeat >= 1.0 / HEARTBEAT_RATE - 1e-9:
        monitor.heartbeat(t)
    deviation = flight.guidance.cross_track(est[POSITION]) if flight.mode == MISSION else 0.0
    return Sample(t, R, reading, est, ned_to_enu(x[POSITION]), ned_to_enu(est[POSITION]), deviation)


def touched(setup: Setup, flight: FlightState, log: Log, n: int, sample: Sample) -> bool:
    """Whether the true hull, swept since the last sample, touched the map (the run's contact)."""
    attitude = flight.x[ATTITUDE]
    previous = flight.previous
    pad = 0.0 if previous is None else (float(np.linalg.norm(sample.position - previous[0]))
                                        + _HULL_REACH * float(np.max(np.abs(attitude - previous[1]))))
    flight.previous = (sample.position, attitude.copy())
    if not hull_touches(setup.grid, sample.position, sample.R, min(pad, 0.5)):
        return False
    window = log.states[max(n - 1, 0):n + 1]
    flight.contact = check_hull(setup.grid, log.times[max(n - 1, 0):n + 1], ned_to_enu(window["position"]),
                                np.array([rotation(*angles) for angles in window["attitude"]]))
    if flight.contact is None:
        return False
    flight.outcome = "contact"
    return True


def answer(setup: Setup, flight: FlightState, sample: Sample) -> bool:
    """Watch the monitor and the link, and act on a failsafe that is due; whether the run ends here."""
    if flight.mode in (MISSION, DONE) and setup.monitor.triggered is None:
        watch(setup, flight, sample)
    pending = flight.pending
    if pending is not None and pending.response.persist is not None and not _persists(setup, pending.response.persist,
                                                                                      sample.est):
        flight.events.append(Event(sample.t, "failsafe-cleared", f"{pending.response.parameter}: the condition "
                                   f"cleared within {pending.response.delay:g} s", tuple(sample.position)))
        pending.record["action"] = CONTINUE
        flight.pending = None
        setup.monitor.resume()
    t = sample.t
    if flight.link and t + 1e-9 >= flight.link[0][0] and flight.mode_name not in ("disarmed", "escape"):
        _, chosen = flight.link.pop(0)
        record = {"trigger": "link", "reason": "heartbeat", "time": round(t, 4), **chosen.to_dict()}
        flight.failsafes.append(record)
        flight.events.append(Event(t, "failsafe", f"{chosen.action} ({chosen.parameter} = {chosen.value:g}): the link "
                                   "is lost", tuple(sample.position)))
        flight.pending = Pending(t, chosen, record)
    if flight.pending is not None and t + 1e-9 >= flight.pending.due:
        return act(setup, flight, sample)
    return False


def watch(setup: Setup, flight: FlightState, sample: Sample) -> None:
    """One update of the safety monitor on the estimate; a trigger's response is recorded and, unless it is to
    fly on, left pending."""
    t, est, monitor = sample.t, sample.est, setup.monitor
    R_est = rotation(*est[ATTITUDE])
    contact_in = predicted_contact(setup.grid, sample.est_position, R_est, ned_to_enu(R_est @ est[VELOCITY]),
                                   setup.limits.contact_horizon, GUARD_MARGIN) if flight.mode == MISSION else np.inf
    inside = contact_in == 0.0
    sigma = setup.nav.estimator.horizontal_sigma if setup.nav.estimator is not None else 0.0
    event = monitor.update(t, sample.reading, est[ATTITUDE][:2], sample.deviation, sample.position, inside,
                           contact_in if contact_in > 0 else np.inf, sigma)
    if not event:
        return
    flight.events.append(Event(t, f"trigger:{event.kind}", event.message, event.position))
    chosen = response_to(setup.response, event.kind, monitor.reason, setup.parameters)
    record = {"trigger": event.kind, "reason": monitor.reason, "time": round(t, 4), **chosen.to_dict()}
    flight.failsafes.append(record)
    how = "" if chosen.parameter is None else f" ({chosen.parameter} = {chosen.value:g})"
    flight.events.append(Event(t, "failsafe", f"{chosen.action}{how} after {chosen.delay:g} s", event.position))
    if chosen.action == CONTINUE:
        monitor.resume()  # flown through: every other trigger still watched
    elif flight.pending is None:
        flight.pending = Pending(t + chosen.delay, chosen, record)


def _persists(setup: Setup, condition: str, est: np.ndarray) -> bool:
    """Whether the firmware's condition for a pending failsafe still holds
    (see :class:`~pierguard.sim.failsafe.Response`)."""
    if condition == "crash":
        roll, pitch, _ = est[ATTITUDE]
        return max(abs(float(roll)), abs(float(pitch))) > CRASH_ANGLE
    estimator = setup.nav.estimator
    return estimator is not None and (not estimator.healthy
                                      or estimator.horizontal_sigma > setup.limits.max_position_sigma)


def act(setup: Setup, flight: FlightState, sample: Sample) -> bool:
    """Fly the pending response from now: the planned escape or ArduSub's mode; whether the run ends here."""
    t, position = sample.t, tuple(sample.position)
    _, chosen, record = flight.pending
    flight.pending = None
    flight.acting = record
    if chosen.action == ESCAPE:
        try:
            flight.escape, flight.stepped = escape_route(setup.grid, sample.est_position, setup.route.clearance)
        except EscapeError as exc:
            flight.events.append(Event(t, "escape-failed", str(exc), position))
            flight.outcome = "stranded"
            return True
        how = "stepping out to the clearance, then " if flight.stepped else ""
        flight.events.append(Event(t, "escape", f"surfacing: {how}{len(flight.escape)} waypoints to open water",
                                   position))
        if np.sum(np.linalg.norm(np.diff(flight.escape, axis=0), axis=1)) < 1e-9:
            flight.outcome = "surfaced"  # already at the top of open water
            return True
        flight.guidance = LineOfSight(enu_to_ned(flight.escape), ESCAPE_SPEED, acceptance=0.2)
        flight.guidance.command = np.zeros(3)
        flight.mode = ESCAPING
        flight.deadline = t + setup.escape_allowance
    elif chosen.action in ACTION_MODES:
        if flight.mode_name not in ("disarmed", "manual") or chosen.action == DISARM:
            flight.mode = MODES.index(ACTION_MODES[chosen.action])
            flight.hold_z, flight.hold_yaw = float(sample.est[POSITION][2]), float(sample.est[ATTITUDE][2])
            flight.deadline = t + FAILSAFE_WATCH
            flight.events.append(Event(t, f"mode:{flight.mode_name}", f"ArduSub: {flight.mode_name}", position))
    return False


def ended(setup: Setup, flight: FlightState, t: float) -> bool:
    """Whether a floating or climbing vehicle has surfaced, or the run's time (or a failsafe's watch) is up."""
    if flight.mode_name in ("disarmed", "manual", "surface") and flight.x[POSITION][2] + setup.surface_z <= SURFACED:
        flight.outcome = "surfaced"
        return True
    if t >= flight.deadline:
        flight.outcome = ENDED_OUTCOMES.get(flight.mode_name, flight.outcome)
        return True
    return False


def steer(setup: Setup, flight: FlightState, log: Log, n: int, sample: Sample) -> bool:
    """The thrusters' command for this period; whether the run ends here (the route flown to its end)."""
    name = flight.mode_name
    if name in ("disarmed", "manual"):
        flight.command = np.zeros(8)  # no thrust: the vehicle floats
    elif name in ("surface", "depth-hold", "done"):
        flight.command, _ = allocate(setup.inverse, _hold_wrench(setup, flight, sample.est), *flight.limits)
    elif _follow(setup, flight, log, n, sample):
        return True
    return flight.mode == DONE and flight.pending is None and not flight.link_due_by(flight.deadline)


def _hold_wrench(setup: Setup, flight: FlightState, est: np.ndarray) -> np.ndarray:
    """The body wrench (6,) of AUTO's end (hold the last waypoint), SURFACE or depth hold (no surge or sway)."""
    if flight.mode == DONE:
        velocity = np.clip(HOLD_GAIN * (flight.end_point - est[POSITION]), -MAX_HOLD_RATE, MAX_HOLD_RATE)
        wrench, flight.integral = control(setup.model, est, velocity, flight.hold_yaw, flight.integral, setup.period,
                                          setup.gains)
        return wrench
    velocity = _failsafe_velocity(SURFACE if flight.mode_name == "surface" else DEPTH_HOLD, est, flight.hold_z,
                                  setup.climb)
    wrench, flight.integral = control(setup.model, est, velocity, flight.hold_yaw, flight.integral, setup.period,
                                      setup.gains)
    wrench[0] = wrench[1] = 0.0  # no pilot input: no surge or sway
    return wrench


def _failsafe_velocity(action: str, est: np.ndarray, hold_z: float, climb: float) -> np.ndarray:
    """NED velocity (3,) ArduSub's SURFACE or depth hold asks for: its own estimate horizontally (no horizontal
    thrust but the drag's feed-forward, removed by the caller), vertical from the mode."""
    R = rotation(*est[ATTITUDE])
    velocity = R @ est[VELOCITY]
    if action == SURFACE:
        velocity[2] = -climb
    else:
        velocity[2] = float(np.clip(HOLD_GAIN * (hold_z - est[POSITION][2]), -MAX_HOLD_RATE, MAX_HOLD_RATE))
    return velocity


def _follow(setup: Setup, flight: FlightState, log: Log, n: int, sample: Sample) -> bool:
    """Guidance along the mission or the escape, limited and allocated; whether the run ends at the route's end."""
    t, est, position = sample.t, sample.est, tuple(sample.position)
    desired, yaw, finished = flight.guidance.step(est[POSITION], setup.period)
    if setup.runner is not None and flight.mode == MISSION:
        setup.camera.record(setup.runner, t, sample.position, float(flight.x[ATTITUDE][2]))
    if finished:
        flight.outcome = "arrived" if flight.mode == MISSION else "surfaced"
        if flight.mode == MISSION and (flight.pending is not None or flight.link_due_by(flight.deadline)):
            flight.mode, flight.end_point, flight.hold_yaw = DONE, est[POSITION].copy(), float(est[ATTITUDE][2])
        else:
            log.modes[n] = DONE
            return True
    desired, message = setup.limiter.speed(desired)
    if message:
        flight.events.append(Event(t, "clamp", message, position))
    held = flight.integral
    wrench, flight.integral = control(setup.model, est, desired, yaw, flight.integral, setup.period, setup.gains)
    flight.command, scale = allocate(setup.inverse, wrench, *flight.limits)
    if scale < 1.0:
        flight.integral = held  # anti-windup: no integration while the thrusters saturate
    if (message := setup.limiter.thrust(scale)) is not None:
        flight.events.append(Event(t, "clamp", message, position))
    return False


def advance(setup: Setup, flight: FlightState, n: int) -> None:
    """The physics over one control period under this period's command, then the pack's draw over it."""
    flight.x = rk4(setup.model, flight.x, flight.command, flight.external, setup.currents[n], setup.current_rates[n],
                   PHYSICS_STEP, setup.substeps, 1.0)
    power = float(electrical_power(flight.x[THRUST])) + HOTEL_LOAD_W
    flight.limits = thrust_limits(flight.pack.draw(power, setup.period))
