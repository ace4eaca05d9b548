"""The simulation loop: a route flown by the guidance law on the vehicle's own estimate, watched by the safety
monitor, answered by the failsafe response, checked with the hull.

Physics advances by fixed classical Runge-Kutta steps of :data:`~pierguard.sim.step.PHYSICS_STEP` (its
convergence is tested in ``tests/sim/test_vehicle.py``); guidance, control, sensors,
navigation (:mod:`~pierguard.sim.navigation`) and the monitor run at
:data:`~pierguard.sim.step.CONTROL_RATE`. The controller and the monitor see the estimate, never the true
state (unless navigation is ``ideal``). The monitor treats the estimated hull box grown
by :data:`~pierguard.sim.step.GUARD_MARGIN` reaching an obstacle, or a predicted contact within the
monitor's horizon (:func:`~pierguard.sim.proximity.predicted_contact`), as a deviation.
After the first trigger the vehicle flies the response (:mod:`~pierguard.sim.failsafe`):
ArduSub's own, or the planned escape. The thrusters' limits follow the pack's voltage
under load (:func:`~pierguard.sim.thrusters.thrust_limits`, :class:`~pierguard.sim.battery.Pack`). The true hull is checked against the map at
every sample, so a contact ends the run when it happens, and the whole trajectory is
checked again, swept between samples, afterwards.
"""

from __future__ import annotations

import time as clock
from dataclasses import dataclass

import numpy as np

from pierguard.collision.safemap import SafeMap
from pierguard.mission.ardusub import FlightPlan
from pierguard.progress import Progress
from pierguard.sim.camera_log import VIDEO_SPACING, Camera
from pierguard.sim.current import Current
from pierguard.sim.failsafe import check_policy, companion_parameters, link_loss_actions
from pierguard.sim.faults import Fault, fault_effects
from pierguard.sim.frames import enu_to_ned, map_yaw_to_heading, ned_to_enu, rotation
from pierguard.sim.guidance import MAX_SPEED, Gains, LineOfSight, control
from pierguard.sim.hull import check_hull
from pierguard.sim.navigation import IDEAL, Navigation, NavigationSystem
from pierguard.sim.proximity import hull_clearance
from pierguard.sim.route import Route, SimError
from pierguard.sim.runner import MissionRunner
from pierguard.sim.safety import CommandLimiter, Event, SafetyLimits, SafetyMonitor
from pierguard.sim.sensors import Sensors
from pierguard.sim.simrun import MODES, SimRun
from pierguard.sim.step import (
    CONTROL_RATE,
    ESCAPE_SPEED,
    FAILSAFE_WATCH,
    GUARD_MARGIN,
    HEARTBEAT_RATE,
    PHYSICS_STEP,
    FlightState,
    Log,
    Setup,
    fly,
)
from pierguard.sim.thrusters import NOMINAL_VOLTS, allocate, allocation_inverse, electrical_power, thrust_limits
from pierguard.sim.vehicle import (
    ATTITUDE,
    BLUEROV2_HEAVY,
    POSITION,
    STATE_SIZE,
    VehicleParams,
    holdable_current,
    rk4,
    state_array,
)
from pierguard.world.grid import OccupancyGrid

__all__ = ["CONTROL_RATE", "ESCAPE_SPEED", "GUARD_MARGIN", "MODES", "PHYSICS_STEP", "VIDEO_SPACING", "Camera", "Route",
           "Scenario", "SimError", "SimRun", "escape_is_safe", "simulate"]

DEFAULT_GAINS = Gains()


@dataclass(frozen=True)
class Scenario:
    """What a route is flown in and with (the keywords of :func:`simulate` but the seed and progress)."""

    current: Current | None = None
    faults: tuple[Fault, ...] = ()
    limits: SafetyLimits | None = None
    vehicle: VehicleParams = BLUEROV2_HEAVY
    gains: Gains = DEFAULT_GAINS
    max_time: float | None = None
    plan: FlightPlan | None = None
    radius: float = 0.5
    navigation: Navigation = IDEAL
    response: str = "pierguard"
    parameters: dict | None = None


def check_holdable(current: Current, vehicle: VehicleParams = BLUEROV2_HEAVY) -> None:
    """Refuse a mean current stronger than the vehicle holds station against (:func:`holdable_current`)."""
    mean = np.asarray(current.mean)
    speed = float(np.linalg.norm(mean))
    if speed > 0 and speed > (limit := holdable_current(enu_to_ned(mean), vehicle)):
        raise SimError(f"--current {' '.join(f'{v:g}' for v in mean)}: {speed:.2f} m/s is beyond the {limit:.2f} m/s "
                       "the vehicle's thrusters hold station against at every heading in that direction")


def _load_kernels(setup: Setup, x: np.ndarray) -> None:
    """Compile or load the loop's kernels before the clock starts (the real-time factor counts simulation only)."""
    zero3, zero6 = np.zeros(3), np.zeros(6)
    wrench, _ = control(setup.model, x, zero3, 0.0, zero3, setup.period, setup.gains)
    command, _ = allocate(setup.inverse, wrench, *thrust_limits(NOMINAL_VOLTS))
    rk4(setup.model, x, command, zero6, zero3, zero3, PHYSICS_STEP, 1, 1.0)
    rotation(0.0, 0.0, 0.0)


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
    scenario = Scenario(current=current, faults=faults, limits=limits, vehicle=vehicle, gains=gains, max_time=max_time,
                        plan=plan, radius=radius, navigation=navigation, response=response, parameters=parameters)
    route.check(grid)
    rng = np.random.default_rng(rng)
    setup, flight, capacity = _set_up(grid, route, scenario, rng)
    nominal = int(np.ceil(_length(route) / route.speed))
    log = Log(capacity)
    _load_kernels(setup, flight.x)
    started = clock.perf_counter()
    report = None if progress is None else (
        lambda n: progress("simulate", min(int(n * setup.period), nominal), nominal))
    count = fly(setup, flight, log, report) + 1
    wall = clock.perf_counter() - started
    if progress is not None:
        progress("simulate", nominal, nominal)
    return _finish(setup, flight, log, count, wall, scenario)


def _length(route: Route) -> float:
    return float(np.sum(np.linalg.norm(np.diff(route.waypoints, axis=0), axis=1)))


def _set_up(grid: OccupancyGrid, route: Route, scenario: Scenario,
            rng: np.random.Generator) -> tuple[Setup, FlightState, int]:
    """The run's fixed set-up, its flight at the route's first waypoint and the log's capacity."""
    current = scenario.current or Current(gust_std=0.0)
    check_holdable(current, scenario.vehicle)
    parameters = dict(scenario.parameters or {})
    if check_policy(scenario.response) == "pierguard":
        parameters = companion_parameters(parameters)
    waypoints = enu_to_ned(route.waypoints)
    escape_allowance = 2.0 * (sum(grid.shape) * grid.resolution) / ESCAPE_SPEED + 60.0 + FAILSAFE_WATCH
    max_time = float(scenario.max_time) if scenario.max_time is not None else 3.0 * _length(route) / route.speed + 60.0
    plan = scenario.plan
    if plan is not None:
        guidance = MissionRunner(plan, waypoints[0], route.speed, scenario.radius)
        max_time += float(plan.hold.sum())
    else:
        guidance = LineOfSight(waypoints, route.speed, None if route.yaw is None else map_yaw_to_heading(route.yaw),
                               acceptance=0.2)
    period = 1.0 / CONTROL_RATE
    capacity = int(np.ceil((max_time + escape_allowance) / period)) + 2
    currents, current_rates = current.series(capacity, period, rng)
    sensors = Sensors(CONTROL_RATE, rng, scenario.vehicle.water_density)
    faults = scenario.faults
    effects = fault_effects(tuple(faults))
    sensors.faults.update(effects.sensors)
    comm_loss = effects.comm_loss
    lo, hi = grid.bounds
    limits = scenario.limits or SafetyLimits()
    monitor = SafetyMonitor(limits, depth_range=(grid.surface_z - hi[2] - 1.0, grid.surface_z - lo[2] + 1.0))
    x = np.zeros(STATE_SIZE)
    x[POSITION], x[ATTITUDE][2] = waypoints[0], guidance.yaw
    topside = np.array([route.waypoints[0, 0], route.waypoints[0, 1], grid.surface_z - 0.5])
    nav = NavigationSystem(scenario.navigation, grid, x, topside, CONTROL_RATE, rng)
    setup = Setup(grid, route, faults, limits, scenario.vehicle.model(), allocation_inverse(scenario.vehicle.allocation),
                  scenario.gains, parameters, scenario.response,
                  min(float(parameters.get("WPNAV_SPEED_UP", 250.0)) / 100.0, MAX_SPEED), currents, current_rates,
                  sensors, nav, monitor, CommandLimiter(MAX_SPEED), Camera(), guidance if plan is not None else None,
                  comm_loss, escape_allowance, grid.surface_z)
    link = link_loss_actions(comm_loss, np.ceil(comm_loss * HEARTBEAT_RATE - 1e-9) / HEARTBEAT_RATE - 1.0 / HEARTBEAT_RATE,
                             parameters) if scenario.response == "ardusub" and np.isfinite(comm_loss) else []
    return setup, FlightState(x, guidance, max_time, waypoints[-1], link), capacity


def _finish(setup: Setup, flight: FlightState, log: Log, count: int, wall: float, scenario: Scenario) -> SimRun:
    """The run of the first ``count`` samples: the whole trajectory checked again, swept between samples."""
    grid, route, events = setup.grid, setup.route, flight.events
    states = log.states[:count]
    energy = float(np.sum(electrical_power(states["thrust"][1:]))) * setup.period
    positions = ned_to_enu(states["position"])
    rotations = np.array([rotation(*angles) for angles in states["attitude"]])
    contact = check_hull(grid, log.times[:count], positions, rotations) or flight.contact
    outcome = flight.outcome
    if contact is not None:
        where = ", ".join(f"{v:.2f}" for v in contact.position)
        what = "left the map" if contact.outside else f"touched blocked voxel {contact.voxel}"
        events.append(Event(contact.time, "contact", f"the hull {what} at ({where}) m", tuple(contact.position)))
        outcome = "contact"
    for record in flight.failsafes:
        record["outcome"] = outcome
    failsafe = flight.acting if flight.acting is not None else (flight.failsafes[0] if flight.failsafes else None)
    current = scenario.current or Current(gust_std=0.0)
    settings = {"current": list(current.mean), "faults": [str(f) for f in setup.faults], "clearance": route.clearance,
                "speed": route.speed, "surface_z": setup.surface_z, "response": setup.response}
    for when, kind, target, where in setup.camera.actions:
        events.append(Event(when, f"camera:{kind}", f"{kind} as the item of target {target} starts", where))
    events.sort(key=lambda e: e.time)
    return SimRun(log.times[:count].copy(), state_array(states).copy(), positions, log.track[:count].copy(),
                  log.modes[:count].copy(), log.imu[:count].copy(), events, outcome, contact, route, flight.escape,
                  flight.stepped, energy, wall, settings, setup.camera.poses(), log.estimates[:count].copy(), failsafe,
                  {**setup.nav.nav.to_dict(), **setup.nav.figures()}, flight.failsafes, hull_clearance(grid, positions))


def escape_is_safe(run: SimRun, grid: OccupancyGrid) -> bool:
    """Whether the run's escape route passes the exact re-check: every segment at the route's clearance,
    except a first step out to it, which must touch no blocked voxel."""
    if run.escape is None:
        return False
    checker = SafeMap(grid, run.route.clearance)
    if not run.stepped_out:
        return checker.path_free(run.escape)
    return SafeMap(grid, 0.0).segment_free(run.escape[0], run.escape[1]) and checker.path_free(run.escape[1:])
