"""The simulation loop: a route flown by the guidance law, watched by the safety monitor, checked with the hull.

Physics advances by fixed classical Runge-Kutta steps of :data:`PHYSICS_STEP` (its
convergence is tested in ``tests/sim/test_vehicle.py``); guidance, control, sensors
and the monitor run at :data:`CONTROL_RATE`. Navigation is assumed ideal: the
controller sees the true state; the sensors feed the logs and the safety monitor.
The monitor treats the hull box grown by :data:`GUARD_MARGIN` reaching an obstacle as
a deviation: contact is imminent.
"""

from __future__ import annotations

import time as clock
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from pierguard.collision.safemap import SafeMap
from pierguard.errors import PierGuardError
from pierguard.mission.ardusub import FlightPlan
from pierguard.mission.geo import GeoOrigin
from pierguard.mission.mission import DEFAULT_SPEED
from pierguard.problems.problem import DEFAULT_CLEARANCE
from pierguard.progress import Progress
from pierguard.sim.battery import HOTEL_LOAD_W, drain, pack_figures
from pierguard.sim.current import Current
from pierguard.sim.escape import EscapeError, escape_route
from pierguard.sim.faults import SENSOR_FAULTS, Fault, external_wrench
from pierguard.sim.frames import enu_to_ned, heading_to_map_yaw, map_yaw_to_heading, ned_to_enu, rotation
from pierguard.sim.guidance import MAX_SPEED, Gains, LineOfSight, control
from pierguard.sim.hull import Contact, check_hull, hull_touches
from pierguard.sim.runner import MissionRunner
from pierguard.sim.safety import CommandLimiter, Event, SafetyLimits, SafetyMonitor
from pierguard.sim.sensors import Sensors, specific_force
from pierguard.sim.thrusters import FORWARD_LIMIT, REVERSE_LIMIT, allocate, allocation_inverse, electrical_power
from pierguard.sim.vehicle import BLUEROV2_HEAVY, STATE_SIZE, VehicleParams, derivative, holdable_current, rk4
from pierguard.world.grid import OccupancyGrid

PHYSICS_STEP = 0.01
"""s: Runge-Kutta step."""
CONTROL_RATE = 50.0
"""Hz: guidance, control, sensors and safety monitor."""
HEARTBEAT_RATE = 1.0
"""Hz: ground-station heartbeats (as QGroundControl sends them)."""
GUARD_MARGIN = 0.05
"""m: the safety monitor's margin around the hull box."""
ESCAPE_SPEED = 0.3
"""m/s: cruise speed of the emergency escape."""
MODES = ("mission", "escape", "done")
DEFAULT_GAINS = Gains()


class SimError(PierGuardError):
    """A route that cannot be flown as given."""


@dataclass(frozen=True)
class Route:
    """What the vehicle is to fly: waypoints (k, 3) in map metres, optional map yaw (k,), speed and clearance."""

    waypoints: np.ndarray
    yaw: np.ndarray | None = None
    speed: float = DEFAULT_SPEED
    clearance: float = DEFAULT_CLEARANCE
    name: str = "route"
    origin: GeoOrigin | None = None

    def __post_init__(self) -> None:
        points = np.array(self.waypoints, dtype=np.float64)
        if points.ndim != 2 or points.shape[1] != 3 or len(points) < 2:
            raise SimError(f"a route needs at least two 3D waypoints, got shape {points.shape}")
        if not np.all(np.isfinite(points)):
            raise SimError("the route's waypoints must be finite")
        if np.sum(np.linalg.norm(np.diff(points, axis=0), axis=1)) <= 1e-9:
            raise SimError("the route has zero length")
        if not (np.isfinite(self.speed) and 0 < self.speed <= MAX_SPEED):
            raise SimError(f"speed must lie in (0, {MAX_SPEED:g}] m/s, got {self.speed:g}")
        if self.yaw is not None:
            yaw = np.asarray(self.yaw, dtype=np.float64).reshape(-1)
            if yaw.shape != (len(points),) or not np.all(np.isfinite(yaw)):
                raise SimError(f"the route needs one finite yaw per waypoint ({len(points)}), got {yaw.size}")
            object.__setattr__(self, "yaw", yaw)
        object.__setattr__(self, "waypoints", points)

    @classmethod
    def from_document(cls, document: dict, speed: float = DEFAULT_SPEED) -> Route:
        """A route from a plan JSON (``path``) or a mission JSON (``waypoints`` and optional ``yaw``, radians).

        The clearance and geo origin come from the document where it records them.
        """
        if "waypoints" in document:
            points, yaw = document["waypoints"], document.get("yaw")
        elif document.get("status", "solved") == "solved" and document.get("path"):
            points, yaw = document["path"], None
        else:
            raise SimError(f"the plan holds no solved path (status {document.get('status')!r})")
        try:
            points = np.array(points, dtype=np.float64).reshape(-1, 3)
        except (TypeError, ValueError):
            raise SimError("the route's waypoints are not a list of [x, y, z] points") from None
        origin = GeoOrigin.from_dict(document["geo_origin"]) if document.get("geo_origin") else None
        clearance = float(document.get("clearance", DEFAULT_CLEARANCE))
        return cls(points, yaw, speed, clearance, str(document.get("planner", document.get("name", "route"))), origin)

    def check(self, grid: OccupancyGrid) -> None:
        """Refuse a route outside the map, above its surface, or failing the exact re-check at its clearance."""
        if not grid.contains(self.waypoints).all():
            raise SimError("the route reaches outside the map: it was made on another one")
        if np.any(self.waypoints[:, 2] > grid.surface_z):
            raise SimError(f"the route rises above the water surface (z = {grid.surface_z:g} m)")
        if not SafeMap(grid, self.clearance).path_free(self.waypoints):
            raise SimError(f"the route fails the exact collision re-check at its {self.clearance:g} m clearance; "
                           "it will not be flown")


@dataclass
class SimRun:
    """A finished simulation, all arrays at the control rate.

    Attributes
    ----------
    time : ndarray (n,)
    state : ndarray (n, 20)
        NED position, Euler angles, body velocities, thrusts (see :mod:`pierguard.sim.vehicle`).
    position : ndarray (n, 3)
        Map metres (east, north, up).
    cross_track : ndarray (n,)
        Distance, m, to the planned route.
    mode : ndarray (n,) of int
        Index into :data:`MODES`.
    imu : ndarray (n, 9)
        Specific force (3) m/s^2, angular rate (3) rad/s, pressure mbar, depth m, heading rad as read.
    events : list of Event
    outcome : str
        ``arrived``, ``surfaced``, ``stranded`` (no escape could be planned) or ``timeout``.
    contact : Contact or None
        The hull's first contact with the map.
    escape : ndarray (k, 3) or None
        The emergency route flown, map metres.
    stepped_out : bool
        Whether the escape starts with a step back out to the clearance (see :mod:`pierguard.sim.escape`).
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

    @cached_property
    def pack(self) -> dict:
        """The battery over the run (:func:`~pierguard.sim.battery.drain`): the thrusters' power and the hotel load."""
        return drain(self.time, electrical_power(self.state[:, 12:20]) + HOTEL_LOAD_W)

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
            **self.settings,
        }


VIDEO_SPACING = 0.25
"""m flown between the camera poses recorded while the video runs."""


class Camera:
    """The camera's flown poses: a still when the runner logs one, and every :data:`VIDEO_SPACING` metres while video
    records."""

    def __init__(self) -> None:
        self.seen_log = 0
        self.recording = False
        self.last = None
        self.started = 0.0
        self.video_s = 0.0
        self.rows: list[tuple[float, np.ndarray, float, float, str]] = []
        self.actions: list[tuple[float, str, int, tuple]] = []

    def record(self, runner: MissionRunner, t: float, position: np.ndarray, heading: float) -> None:
        """Take what the runner's camera does at time ``t`` with the vehicle at ``position`` (map metres)."""
        yaw = float(heading_to_map_yaw(heading))
        for _, kind, target in runner.log[self.seen_log:]:
            self.actions.append((t, kind, target, tuple(float(v) for v in position)))
            if kind == "still":
                self.rows.append((t, position.copy(), yaw, runner.current_tilt, "still"))
            elif kind == "video-start" and not self.recording:
                self.recording, self.last, self.started = True, None, t
            elif kind == "video-stop" and self.recording:
                self.rows.append((t, position.copy(), yaw, runner.current_tilt, "video"))  # the pass's last frame
                self.recording = False
                self.video_s += t - self.started
        self.seen_log = len(runner.log)
        if self.recording and (self.last is None or np.linalg.norm(position - self.last) >= VIDEO_SPACING):
            self.rows.append((t, position.copy(), yaw, runner.current_tilt, "video"))
            self.last = position.copy()

    def poses(self) -> dict:
        rows = self.rows
        return {"time": np.array([r[0] for r in rows]), "position": np.array([r[1] for r in rows]).reshape(-1, 3),
                "yaw": np.array([r[2] for r in rows]), "tilt": np.array([r[3] for r in rows]),
                "kind": np.array([r[4] for r in rows]), "video_s": self.video_s}


def check_holdable(current: Current, vehicle: VehicleParams = BLUEROV2_HEAVY) -> None:
    """Refuse a mean current stronger than the vehicle holds station against (:func:`holdable_current`)."""
    mean = np.asarray(current.mean)
    speed = float(np.linalg.norm(mean))
    if speed > 0 and speed > (limit := holdable_current(enu_to_ned(mean), vehicle)):
        raise SimError(f"--current {' '.join(f'{v:g}' for v in mean)}: {speed:.2f} m/s is beyond the {limit:.2f} m/s "
                       "the vehicle's thrusters hold station against at every heading in that direction")


def _load_kernels(model, x, inverse, gains, period) -> None:
    """Compile or load the loop's kernels before the clock starts (the real-time factor counts simulation only)."""
    zero3, zero6 = np.zeros(3), np.zeros(6)
    wrench, _ = control(model, x, zero3, 0.0, zero3, period, gains)
    command, _ = allocate(inverse, wrench, FORWARD_LIMIT, REVERSE_LIMIT)
    rk4(model, x, command, zero6, zero3, zero3, PHYSICS_STEP, 1, 1.0)
    rotation(0.0, 0.0, 0.0)


def simulate(grid: OccupancyGrid, route: Route, *, current: Current | None = None, faults: tuple[Fault, ...] = (),
             rng: np.random.Generator | int | None = 0, limits: SafetyLimits | None = None,
             vehicle: VehicleParams = BLUEROV2_HEAVY, gains: Gains = DEFAULT_GAINS, max_time: float | None = None,
             progress: Progress | None = None, plan: FlightPlan | None = None, radius: float = 0.5) -> SimRun:
    """Fly ``route`` through ``grid`` and return the run.

    Parameters
    ----------
    grid : OccupancyGrid
        The raw map the route was planned on.
    route : Route
        Checked with :meth:`Route.check` first.
    current : Current, optional
        Water current (default: none).
    faults : tuple of Fault
        Faults to inject.
    rng : Generator or int
        Seed of the current's disturbance and the sensors' noise.
    limits : SafetyLimits, optional
    max_time : float, optional
        Simulated seconds before giving up (default: three times the route's duration plus 60 s).
    progress : callable, optional
        ``progress("simulate", seconds_done, seconds_total)``.
    plan : FlightPlan, optional
        The mission's items as ArduSub runs them (:func:`pierguard.mission.ardusub.interpret`): flown by
        :class:`~pierguard.sim.runner.MissionRunner` (stops, holds, regions of interest, camera actions) from the
        route's first waypoint; ``route`` holds its targets for the checks. Without it the route is flown through.
    radius : float
        Acceptance radius, m, of the plan's waypoints (``WPNAV_RADIUS``).
    """
    route.check(grid)
    rng = np.random.default_rng(rng)
    current = current or Current(gust_std=0.0)
    check_holdable(current, vehicle)
    limits = limits or SafetyLimits()
    model = vehicle.model()
    inverse = allocation_inverse(vehicle.allocation)
    waypoints = enu_to_ned(route.waypoints)
    length = float(np.sum(np.linalg.norm(np.diff(route.waypoints, axis=0), axis=1)))
    escape_allowance = 2.0 * (sum(grid.shape) * grid.resolution) / ESCAPE_SPEED + 60.0
    max_time = float(max_time) if max_time is not None else 3.0 * length / route.speed + 60.0
    if plan is not None:
        guidance = MissionRunner(plan, waypoints[0], route.speed, radius)
        max_time = max_time if max_time is not None else 3.0 * length / route.speed + 60.0 + float(plan.hold.sum())
    else:
        guidance = LineOfSight(waypoints, route.speed, None if route.yaw is None else map_yaw_to_heading(route.yaw),
                               acceptance=0.2)
    runner = guidance if plan is not None else None
    camera = Camera()
    period = 1.0 / CONTROL_RATE
    substeps = int(round(period / PHYSICS_STEP))
    capacity = int(np.ceil((max_time + escape_allowance) / period)) + 2
    currents, current_rates = current.series(capacity, period, rng)
    sensors = Sensors(CONTROL_RATE, rng, vehicle.water_density)
    for fault in faults:
        if fault.kind in SENSOR_FAULTS:
            which, kind = SENSOR_FAULTS[fault.kind]
            sensors.faults[which] = (kind, fault.time)
    comm_loss = min((f.time for f in faults if f.kind == "comm-loss"), default=np.inf)
    lo, hi = grid.bounds
    monitor = SafetyMonitor(limits, depth_range=(grid.surface_z - hi[2] - 1.0, grid.surface_z - lo[2] + 1.0))
    limiter = CommandLimiter(MAX_SPEED)

    x = np.zeros(STATE_SIZE)
    x[:3] = waypoints[0]
    x[5] = guidance.yaw
    integral = np.zeros(3)
    times = np.empty(capacity)
    states = np.empty((capacity, STATE_SIZE))
    track = np.empty(capacity)
    modes = np.empty(capacity, dtype=np.int64)
    imu = np.empty((capacity, 9))
    events: list[Event] = []
    escape, stepped = None, False
    outcome = "timeout"
    energy = 0.0
    mode = 0
    command = np.zeros(8)
    external = np.zeros(6)
    deadline = max_time
    nominal = int(np.ceil(length / route.speed))
    _load_kernels(model, x, inverse, gains, period)
    started = clock.perf_counter()
    n = 0
    for n in range(capacity):
        t = n * period
        R = rotation(x[3], x[4], x[5])
        rates = derivative(model, x, command, external, currents[n], current_rates[n], 1.0)
        force = specific_force(rates[6:9], x[6:9], x[9:12], R)
        reading = sensors.sample(t, force, x[9:12], grid.surface_z + x[2], x[5])
        if t < comm_loss and t - monitor.last_heartbeat >= 1.0 / HEARTBEAT_RATE - 1e-9:
            monitor.heartbeat(t)
        position = ned_to_enu(x[:3])
        deviation = guidance.cross_track(x[:3]) if mode == 0 else 0.0
        times[n], states[n], track[n], modes[n] = t, x, deviation if mode == 0 else np.nan, mode
        imu[n] = np.r_[reading.accel, reading.gyro, reading.pressure, reading.depth, reading.heading]
        inside = mode == 0 and hull_touches(grid, position, R, GUARD_MARGIN)
        if mode == 0 and (event := monitor.update(t, reading, x[3:5], deviation, position, inside)) is not None:
            events.append(Event(t, f"trigger:{event.kind}", event.message, event.position))
            try:
                escape, stepped = escape_route(grid, position, route.clearance)
            except EscapeError as exc:
                events.append(Event(t, "escape-failed", str(exc), tuple(position)))
                outcome = "stranded"
                break
            how = "stepping out to the clearance, then " if stepped else ""
            events.append(Event(t, "escape", f"surfacing: {how}{len(escape)} waypoints to open water", tuple(position)))
            if np.sum(np.linalg.norm(np.diff(escape, axis=0), axis=1)) < 1e-9:
                outcome = "surfaced"  # already at the top of open water
                break
            guidance = LineOfSight(enu_to_ned(escape), ESCAPE_SPEED, acceptance=0.2)
            guidance.command = np.zeros(3)
            mode = 1
            deadline = t + escape_allowance
        if t >= deadline:
            break
        desired, yaw, finished = guidance.step(x[:3], period)
        if runner is not None and mode == 0:
            camera.record(runner, t, position, float(x[5]))
        if finished:
            outcome = "arrived" if mode == 0 else "surfaced"
            modes[n] = 2
            break
        desired, message = limiter.speed(desired)
        if message:
            events.append(Event(t, "clamp", message, tuple(position)))
        held = integral
        wrench, integral = control(model, x, desired, yaw, integral, period, gains)
        command, scale = allocate(inverse, wrench, FORWARD_LIMIT, REVERSE_LIMIT)
        if scale < 1.0:
            integral = held  # anti-windup: no integration while the thrusters saturate
        if (message := limiter.thrust(scale)) is not None:
            events.append(Event(t, "clamp", message, tuple(position)))
        external = external_wrench(faults, t)
        x = rk4(model, x, command, external, currents[n], current_rates[n], PHYSICS_STEP, substeps, 1.0)
        energy += float(electrical_power(x[12:20])) * period
        if progress is not None and n % 250 == 0:
            progress("simulate", min(int(t), nominal), nominal)
    wall = clock.perf_counter() - started
    if progress is not None:
        progress("simulate", nominal, nominal)
    count = n + 1
    state = states[:count]
    positions = ned_to_enu(state[:, :3])
    rotations = np.array([rotation(*s[3:6]) for s in state])
    contact = check_hull(grid, times[:count], positions, rotations)
    if contact is not None:
        where = ", ".join(f"{v:.2f}" for v in contact.position)
        what = "left the map" if contact.outside else f"touched blocked voxel {contact.voxel}"
        events.append(Event(contact.time, "contact", f"the hull {what} at ({where}) m", tuple(contact.position)))
    events.sort(key=lambda e: e.time)
    settings = {"current": list(current.mean), "faults": [str(f) for f in faults], "clearance": route.clearance,
                "speed": route.speed, "surface_z": grid.surface_z}
    for when, kind, target, where in camera.actions:
        events.append(Event(when, f"camera:{kind}", f"{kind} as the item of target {target} starts", where))
    events.sort(key=lambda e: e.time)
    return SimRun(times[:count].copy(), state.copy(), positions, track[:count].copy(), modes[:count].copy(),
                  imu[:count].copy(), events, outcome, contact, route, escape, stepped, energy, wall, settings,
                  camera.poses())


def escape_is_safe(run: SimRun, grid: OccupancyGrid) -> bool:
    """Whether the run's escape route passes the exact re-check: every segment at the route's clearance,
    except a first step out to it, which must touch no blocked voxel."""
    if run.escape is None:
        return False
    checker = SafeMap(grid, run.route.clearance)
    if not run.stepped_out:
        return checker.path_free(run.escape)
    return SafeMap(grid, 0.0).segment_free(run.escape[0], run.escape[1]) and checker.path_free(run.escape[1:])
