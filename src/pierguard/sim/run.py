"""The simulation loop: a route flown by the guidance law on the vehicle's own estimate, watched by the safety
monitor, answered by the failsafe response, checked with the hull.

Physics advances by fixed classical Runge-Kutta steps of :data:`PHYSICS_STEP` (its
convergence is tested in ``tests/sim/test_vehicle.py``); guidance, control, sensors,
navigation (:mod:`~pierguard.sim.navigation`) and the monitor run at
:data:`CONTROL_RATE`. The controller and the monitor see the estimate, never the true
state (unless navigation is ``ideal``). The monitor treats the estimated hull box grown
by :data:`GUARD_MARGIN` reaching an obstacle, or a predicted contact within the
monitor's horizon (:func:`~pierguard.sim.proximity.predicted_contact`), as a deviation.
After the first trigger the vehicle flies the response (:mod:`~pierguard.sim.failsafe`):
ArduSub's own, or the planned escape. The thrusters' limits follow the pack's voltage
under load (:func:`~pierguard.sim.thrusters.thrust_limits`, :class:`~pierguard.sim.battery.Pack`). The true hull is checked against the map at
every sample, so a contact ends the run when it happens, and the whole trajectory is
checked again, swept between samples, afterwards.
"""

from __future__ import annotations

import time as clock

import numpy as np

from pierguard.collision.safemap import SafeMap
from pierguard.mission.ardusub import FlightPlan
from pierguard.progress import Progress
from pierguard.sim.battery import HOTEL_LOAD_W, Pack
from pierguard.sim.camera_log import VIDEO_SPACING, Camera
from pierguard.sim.current import Current
from pierguard.sim.escape import EscapeError, escape_route
from pierguard.sim.failsafe import (
    CONTINUE,
    CRASH_ANGLE,
    DEPTH_HOLD,
    DISARM,
    ESCAPE,
    MANUAL,
    SURFACE,
    check_policy,
    companion_parameters,
    link_loss_actions,
    response_to,
)
from pierguard.sim.faults import SENSOR_FAULTS, Fault, external_wrench
from pierguard.sim.frames import enu_to_ned, map_yaw_to_heading, ned_to_enu, rotation
from pierguard.sim.guidance import MAX_SPEED, Gains, LineOfSight, control
from pierguard.sim.hull import HALF_EXTENTS, Contact, check_hull, hull_touches
from pierguard.sim.navigation import IDEAL, Navigation, NavigationSystem
from pierguard.sim.proximity import hull_clearance, predicted_contact
from pierguard.sim.route import Route, SimError
from pierguard.sim.runner import MissionRunner
from pierguard.sim.safety import CommandLimiter, Event, SafetyLimits, SafetyMonitor
from pierguard.sim.sensors import Sensors, specific_force
from pierguard.sim.simrun import MODES, SimRun
from pierguard.sim.thrusters import NOMINAL_VOLTS, allocate, allocation_inverse, electrical_power, thrust_limits
from pierguard.sim.vehicle import BLUEROV2_HEAVY, STATE_SIZE, VehicleParams, derivative, holdable_current, rk4
from pierguard.world.grid import OccupancyGrid

__all__ = ["CONTROL_RATE", "GUARD_MARGIN", "MODES", "PHYSICS_STEP", "VIDEO_SPACING", "Camera", "Route", "SimError",
           "SimRun", "escape_is_safe", "simulate"]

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
DEFAULT_GAINS = Gains()
DONE = MODES.index("done")
ACTION_MODES = {DISARM: "disarmed", MANUAL: "manual", SURFACE: "surface", DEPTH_HOLD: "depth-hold"}
_HULL_REACH = float(np.linalg.norm(HALF_EXTENTS))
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
    command, _ = allocate(inverse, wrench, *thrust_limits(NOMINAL_VOLTS))
    rk4(model, x, command, zero6, zero3, zero3, PHYSICS_STEP, 1, 1.0)
    rotation(0.0, 0.0, 0.0)


def _failsafe_velocity(action: str, est: np.ndarray, hold_z: float, climb: float) -> np.ndarray:
    """NED velocity (3,) ArduSub's SURFACE or depth hold asks for: its own estimate horizontally (no horizontal
    thrust but the drag's feed-forward, removed by the caller), vertical from the mode."""
    R = rotation(*est[3:6])
    velocity = R @ est[6:9]
    if action == SURFACE:
        velocity[2] = -climb
    else:
        velocity[2] = float(np.clip(HOLD_GAIN * (hold_z - est[2]), -MAX_HOLD_RATE, MAX_HOLD_RATE))
    return velocity


def _persists(condition: str, est: np.ndarray, nav: NavigationSystem, limits: SafetyLimits) -> bool:
    """Whether the firmware's condition for a pending failsafe still holds (see :class:`~pierguard.sim.failsafe.Response`)."""
    if condition == "crash":
        return max(abs(float(est[3])), abs(float(est[4]))) > CRASH_ANGLE
    estimator = nav.estimator
    return estimator is not None and (not estimator.healthy or estimator.horizontal_sigma > limits.max_position_sigma)


def simulate(grid: OccupancyGrid, route: Route, *, current: Current | None = None, faults: tuple[Fault, ...] = (),
             rng: np.random.Generator | int | None = 0, limits: SafetyLimits | None = None,
             vehicle: VehicleParams = BLUEROV2_HEAVY, gains: Gains = DEFAULT_GAINS, max_time: float | None = None,
             progress: Progress | None = None, plan: FlightPlan | None = None, radius: float = 0.5,
             navigation: Navigation = IDEAL, response: str = "pierguard",
             parameters: dict | None = None) -> SimRun:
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
        Seed of the current's disturbance, the sensors' noise and the DVL's scale error.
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
    navigation : Navigation
        What the controller and monitor know of the state (default: the truth).
    response : str
        After a trigger: ``ardusub`` (the firmware's failsafe under ``parameters``) or ``pierguard`` (the planned
        escape), see :mod:`pierguard.sim.failsafe`.
    parameters : dict, optional
        ArduSub parameters, name -> value (ArduSub's defaults for the rest).
    """
    route.check(grid)
    rng = np.random.default_rng(rng)
    current = current or Current(gust_std=0.0)
    check_holdable(current, vehicle)
    limits = limits or SafetyLimits()
    parameters = dict(parameters or {})
    if check_policy(response) == "pierguard":
        parameters = companion_parameters(parameters)
    climb = min(float(parameters.get("WPNAV_SPEED_UP", 250.0)) / 100.0, MAX_SPEED)
    model = vehicle.model()
    inverse = allocation_inverse(vehicle.allocation)
    waypoints = enu_to_ned(route.waypoints)
    length = float(np.sum(np.linalg.norm(np.diff(route.waypoints, axis=0), axis=1)))
    escape_allowance = 2.0 * (sum(grid.shape) * grid.resolution) / ESCAPE_SPEED + 60.0 + FAILSAFE_WATCH
    max_time = float(max_time) if max_time is not None else 3.0 * length / route.speed + 60.0
    if plan is not None:
        guidance = MissionRunner(plan, waypoints[0], route.speed, radius)
        max_time += float(plan.hold.sum())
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
    surface_z = grid.surface_z
    monitor = SafetyMonitor(limits, depth_range=(surface_z - hi[2] - 1.0, surface_z - lo[2] + 1.0))
    limiter = CommandLimiter(MAX_SPEED)

    x = np.zeros(STATE_SIZE)
    x[:3] = waypoints[0]
    x[5] = guidance.yaw
    topside = np.array([route.waypoints[0, 0], route.waypoints[0, 1], surface_z - 0.5])
    nav = NavigationSystem(navigation, grid, x, topside, CONTROL_RATE, rng)
    integral = np.zeros(3)
    times = np.empty(capacity)
    states = np.empty((capacity, STATE_SIZE))
    estimates = np.empty((capacity, 6))
    track = np.empty(capacity)
    modes = np.empty(capacity, dtype=np.int64)
    imu = np.empty((capacity, 9))
    events: list[Event] = []
    escape, stepped = None, False
    outcome = "timeout"
    mode = 0
    pack = Pack()
    forward, reverse = thrust_limits(pack.voltage)
    command = np.zeros(8)
    external = np.zeros(6)
    deadline = max_time
    pending = None
    failsafes: list[dict] = []
    acting = None
    end_point = waypoints[-1]
    link = link_loss_actions(comm_loss, np.ceil(comm_loss * HEARTBEAT_RATE - 1e-9) / HEARTBEAT_RATE - 1.0 / HEARTBEAT_RATE,
                             parameters) if response == "ardusub" and np.isfinite(comm_loss) else []
    hold_z = hold_yaw = 0.0
    contact_now: Contact | None = None
    previous = None
    nominal = int(np.ceil(length / route.speed))
    _load_kernels(model, x, inverse, gains, period)
    started = clock.perf_counter()
    n = 0
    for n in range(capacity):
        t = n * period
        R = rotation(x[3], x[4], x[5])
        rates = derivative(model, x, command, external, currents[n], current_rates[n], 1.0)
        force = specific_force(rates[6:9], x[6:9], x[9:12], R)
        reading = sensors.sample(t, force, x[9:12], surface_z + x[2], x[5])
        est = nav.step(t, x, R, reading)
        if t < comm_loss and t - monitor.last_heartbeat >= 1.0 / HEARTBEAT_RATE - 1e-9:
            monitor.heartbeat(t)
        position = ned_to_enu(x[:3])
        est_position = ned_to_enu(est[:3])
        deviation = guidance.cross_track(est[:3]) if mode == 0 else 0.0
        times[n], states[n], track[n], modes[n] = t, x, deviation if mode == 0 else np.nan, mode
        estimates[n, :3], estimates[n, 3:] = est_position, est[3:6]
        row = imu[n]
        row[0:3], row[3:6], row[6], row[7], row[8] = reading.accel, reading.gyro, reading.pressure, reading.depth, \
            reading.heading
        pad = 0.0 if previous is None else (float(np.linalg.norm(position - previous[0]))
                                            + _HULL_REACH * float(np.max(np.abs(x[3:6] - previous[1]))))
        previous = (position, x[3:6].copy())
        if hull_touches(grid, position, R, min(pad, 0.5)):  # the true hull, swept since the last sample
            window = slice(max(n - 1, 0), n + 1)
            contact_now = check_hull(grid, times[window], ned_to_enu(states[window, :3]),
                                     np.array([rotation(*s[3:6]) for s in states[window]]))
            if contact_now is not None:
                outcome = "contact"
                break
        if mode in (0, DONE) and monitor.triggered is None:
            R_est = rotation(*est[3:6])
            contact_in = predicted_contact(grid, est_position, R_est, ned_to_enu(R_est @ est[6:9]),
                                           limits.contact_horizon, GUARD_MARGIN) if mode == 0 else np.inf
            inside = contact_in == 0.0
            sigma = nav.estimator.horizontal_sigma if nav.estimator is not None else 0.0
            if (event := monitor.update(t, reading, est[3:5], deviation, position, inside,
                                        contact_in if contact_in > 0 else np.inf, sigma)):
                events.append(Event(t, f"trigger:{event.kind}", event.message, event.position))
                chosen = response_to(response, event.kind, monitor.reason, parameters)
                record = {"trigger": event.kind, "reason": monitor.reason, "time": round(t, 4), **chosen.to_dict()}
                failsafes.append(record)
                how = "" if chosen.parameter is None else f" ({chosen.parameter} = {chosen.value:g})"
                events.append(Event(t, "failsafe", f"{chosen.action}{how} after {chosen.delay:g} s", event.position))
                if chosen.action == CONTINUE:
                    monitor.resume()  # flown through: every other trigger still watched
                elif pending is None:
                    pending = (t + chosen.delay, chosen, record)
        if pending is not None and pending[1].persist is not None and not _persists(pending[1].persist, est, nav, limits):
            events.append(Event(t, "failsafe-cleared", f"{pending[1].parameter}: the condition cleared within "
                                f"{pending[1].delay:g} s", tuple(position)))
            pending[2]["action"] = CONTINUE
            pending = None
            monitor.resume()
        if link and t + 1e-9 >= link[0][0] and MODES[mode] not in ("disarmed", "escape"):
            _, chosen = link.pop(0)
            record = {"trigger": "link", "reason": "heartbeat", "time": round(t, 4), **chosen.to_dict()}
            failsafes.append(record)
            events.append(Event(t, "failsafe", f"{chosen.action} ({chosen.parameter} = {chosen.value:g}): the link is "
                                "lost", tuple(position)))
            pending = (t, chosen, record)
        if pending is not None and t + 1e-9 >= pending[0]:
            _, chosen, record = pending
            pending = None
            acting = record
            if chosen.action == ESCAPE:
                try:
                    escape, stepped = escape_route(grid, est_position, route.clearance)
                except EscapeError as exc:
                    events.append(Event(t, "escape-failed", str(exc), tuple(position)))
                    outcome = "stranded"
                    break
                how = "stepping out to the clearance, then " if stepped else ""
                events.append(Event(t, "escape", f"surfacing: {how}{len(escape)} waypoints to open water",
                                    tuple(position)))
                if np.sum(np.linalg.norm(np.diff(escape, axis=0), axis=1)) < 1e-9:
                    outcome = "surfaced"  # already at the top of open water
                    break
                guidance = LineOfSight(enu_to_ned(escape), ESCAPE_SPEED, acceptance=0.2)
                guidance.command = np.zeros(3)
                mode = MODES.index("escape")
                deadline = t + escape_allowance
            elif chosen.action in ACTION_MODES:
                if MODES[mode] not in ("disarmed", "manual") or chosen.action == DISARM:
                    mode = MODES.index(ACTION_MODES[chosen.action])
                    hold_z, hold_yaw = float(est[2]), float(est[5])
                    deadline = t + FAILSAFE_WATCH
                    events.append(Event(t, f"mode:{MODES[mode]}", f"ArduSub: {MODES[mode]}", tuple(position)))
        if MODES[mode] in ("disarmed", "manual", "surface") and x[2] + surface_z <= SURFACED:
            outcome = "surfaced"
            break
        if t >= deadline:
            outcome = {"depth-hold": "held", "disarmed": "adrift", "manual": "adrift",
                       "surface": "adrift"}.get(MODES[mode], outcome)
            break
        external = external_wrench(faults, t)
        if MODES[mode] in ("disarmed", "manual"):
            command = np.zeros(8)  # no thrust: the vehicle floats
        elif MODES[mode] in ("surface", "depth-hold", "done"):
            if MODES[mode] == "done":  # AUTO's end: hold the last waypoint while a failsafe is still to come
                velocity = np.clip(HOLD_GAIN * (end_point - est[:3]), -MAX_HOLD_RATE, MAX_HOLD_RATE)
                wrench, integral = control(model, est, velocity, hold_yaw, integral, period, gains)
            else:
                velocity = _failsafe_velocity(SURFACE if MODES[mode] == "surface" else DEPTH_HOLD, est, hold_z, climb)
                wrench, integral = control(model, est, velocity, hold_yaw, integral, period, gains)
                wrench[0] = wrench[1] = 0.0  # no pilot input: no surge or sway
            command, _ = allocate(inverse, wrench, forward, reverse)
        else:
            desired, yaw, finished = guidance.step(est[:3], period)
            if runner is not None and mode == 0:
                camera.record(runner, t, position, float(x[5]))
            if finished:
                outcome = "arrived" if mode == 0 else "surfaced"
                if mode == 0 and (pending is not None or (link and link[0][0] <= deadline)):
                    mode, end_point, hold_yaw = DONE, est[:3].copy(), float(est[5])
                else:
                    modes[n] = DONE
                    break
            desired, message = limiter.speed(desired)
            if message:
                events.append(Event(t, "clamp", message, tuple(position)))
            held = integral
            wrench, integral = control(model, est, desired, yaw, integral, period, gains)
            command, scale = allocate(inverse, wrench, forward, reverse)
            if scale < 1.0:
                integral = held  # anti-windup: no integration while the thrusters saturate
            if (message := limiter.thrust(scale)) is not None:
                events.append(Event(t, "clamp", message, tuple(position)))
        if MODES[mode] == "done" and pending is None and not (link and link[0][0] <= deadline):
            break
        x = rk4(model, x, command, external, currents[n], current_rates[n], PHYSICS_STEP, substeps, 1.0)
        forward, reverse = thrust_limits(pack.draw(float(electrical_power(x[12:20])) + HOTEL_LOAD_W, period))
        if progress is not None and n % 250 == 0:
            progress("simulate", min(int(t), nominal), nominal)
    wall = clock.perf_counter() - started
    if progress is not None:
        progress("simulate", nominal, nominal)
    count = n + 1
    state = states[:count]
    energy = float(np.sum(electrical_power(state[1:, 12:20]))) * period
    positions = ned_to_enu(state[:, :3])
    rotations = np.array([rotation(*s[3:6]) for s in state])
    contact = check_hull(grid, times[:count], positions, rotations) or contact_now
    if contact is not None:
        where = ", ".join(f"{v:.2f}" for v in contact.position)
        what = "left the map" if contact.outside else f"touched blocked voxel {contact.voxel}"
        events.append(Event(contact.time, "contact", f"the hull {what} at ({where}) m", tuple(contact.position)))
        outcome = "contact"
    for record in failsafes:
        record["outcome"] = outcome
    failsafe = acting if acting is not None else (failsafes[0] if failsafes else None)
    settings = {"current": list(current.mean), "faults": [str(f) for f in faults], "clearance": route.clearance,
                "speed": route.speed, "surface_z": surface_z, "response": response}
    for when, kind, target, where in camera.actions:
        events.append(Event(when, f"camera:{kind}", f"{kind} as the item of target {target} starts", where))
    events.sort(key=lambda e: e.time)
    return SimRun(times[:count].copy(), state.copy(), positions, track[:count].copy(), modes[:count].copy(),
                  imu[:count].copy(), events, outcome, contact, route, escape, stepped, energy, wall, settings,
                  camera.poses(), estimates[:count].copy(), failsafe, {**navigation.to_dict(), **nav.figures()},
                  failsafes,
                  hull_clearance(grid, positions))


def escape_is_safe(run: SimRun, grid: OccupancyGrid) -> bool:
    """Whether the run's escape route passes the exact re-check: every segment at the route's clearance,
    except a first step out to it, which must touch no blocked voxel."""
    if run.escape is None:
        return False
    checker = SafeMap(grid, run.route.clearance)
    if not run.stepped_out:
        return checker.path_free(run.escape)
    return SafeMap(grid, 0.0).segment_free(run.escape[0], run.escape[1]) and checker.path_free(run.escape[1:])
