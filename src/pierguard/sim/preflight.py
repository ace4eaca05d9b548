"""Before it flies: will the battery last? An upper estimate of a route's energy from the vehicle model.

The route is flown at its cruise speed against the current (the water speed is the
cruise speed plus the current's, a head current throughout) and every stop is held in
that current; the thrust for each is the steady wrench of Fossen's model at that water
speed (damping, added-mass Coriolis and net buoyancy, as
:func:`~pierguard.sim.vehicle.holdable_current` takes it), allocated to the eight
thrusters; the hotel load is drawn throughout. Each stop also costs the time to brake
and accelerate again at the guidance's acceleration limit. Where the thrusters cannot
deliver that water speed the vehicle goes slower, at full thrust. So the estimate is meant
to lie above what the flight draws (``tests/sim/test_battery.py`` checks it against
simulated flights), and a route over the pack's usable energy is refused before it flies.
"""

from __future__ import annotations

import numpy as np

from pierguard.sim.battery import HOTEL_LOAD_W, USABLE_SHARE, pack_energy_wh
from pierguard.sim.guidance import DEFAULT_ACCELERATION
from pierguard.sim.thrusters import NOMINAL_VOLTS, allocate, allocation_inverse, electrical_power, thrust_limits
from pierguard.sim.vehicle import BLUEROV2_HEAVY, VehicleParams, coriolis_added, restoring


def _steady(water_speed: float, vehicle: VehicleParams) -> tuple[float, bool]:
    model = vehicle.model()
    nu_r = np.zeros(6)
    nu_r[0] = water_speed
    tau = coriolis_added(model, nu_r) + (model.linear + model.quadratic * np.abs(nu_r)) * nu_r + restoring(model, 0, 0)
    thrust, _ = allocate(allocation_inverse(vehicle.allocation), tau, *thrust_limits(NOMINAL_VOLTS))
    delivered = bool(np.max(np.abs(model.allocation @ thrust - tau)) <= 1e-6 * (1.0 + np.max(np.abs(tau))))
    return float(electrical_power(thrust)), delivered


def steady_power(water_speed: float, vehicle: VehicleParams = BLUEROV2_HEAVY) -> float:
    """W the thrusters draw to move level at ``water_speed`` m/s through the water, surging (hold: the same against
    a current of that speed)."""
    return _steady(water_speed, vehicle)[0]


def top_water_speed(vehicle: VehicleParams = BLUEROV2_HEAVY) -> float:
    """m/s: the fastest level surge through the water the thrusters deliver at the nominal voltage (bisection)."""
    low, high = 0.0, 4.0
    for _ in range(40):
        middle = 0.5 * (low + high)
        low, high = (middle, high) if _steady(middle, vehicle)[1] else (low, middle)
    return low


def route_energy(length: float, speed: float, stops: int, hold_s: float, current_speed: float,
                 vehicle: VehicleParams = BLUEROV2_HEAVY) -> dict:
    """The estimate (see the module notes) for ``length`` m at ``speed`` m/s with ``stops`` stops, ``hold_s`` s held,
    in a current of ``current_speed`` m/s: JSON-ready ``duration_s``, ``energy_wh``, ``usable_wh`` and ``exceeds``."""
    water = min(speed + current_speed, top_water_speed(vehicle))  # a saturated vehicle flies slower, at full power
    ground = water - current_speed
    if ground <= 0.05:
        return {"duration_s": float("inf"), "energy_wh": float("inf"), "usable_wh": round(USABLE_SHARE * pack_energy_wh(), 2),
                "exceeds": True, "headway": False}
    cruise = length / ground + stops * speed / DEFAULT_ACCELERATION
    thrust = steady_power(water, vehicle) * cruise + steady_power(current_speed, vehicle) * hold_s
    duration = cruise + hold_s
    energy = (thrust + HOTEL_LOAD_W * duration) / 3600.0
    usable = USABLE_SHARE * pack_energy_wh()
    return {"duration_s": round(duration, 1), "energy_wh": round(energy, 2), "usable_wh": round(usable, 2),
            "exceeds": bool(energy > usable), "headway": True}


def flight_energy(route, plan, current_speed: float, vehicle: VehicleParams = BLUEROV2_HEAVY) -> dict:
    """:func:`route_energy` of a route (and, if given, its flight plan's stops and holds)."""
    points = plan.targets if plan is not None else route.waypoints
    length = float(np.sum(np.linalg.norm(np.diff(points, axis=0), axis=1)))
    stops = len(points) if plan is not None else 1
    hold = float(np.sum(plan.hold)) if plan is not None else 0.0
    return route_energy(length, route.speed, stops, hold, current_speed, vehicle)
