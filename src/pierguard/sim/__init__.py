"""Fly it before the sea does: a BlueROV2 Heavy simulation, the safety protocol and telemetry logs.

``simulate(grid, Route.from_document(plan), navigation=Navigation.of())`` flies a plan or
mission through its map with Fossen's 6-DOF model (:mod:`~pierguard.sim.vehicle`),
line-of-sight guidance (:mod:`~pierguard.sim.guidance`) on the vehicle's own estimate
(:mod:`~pierguard.sim.navigation`, :mod:`~pierguard.sim.aiding`), seeded sensors,
injected faults, the safety monitor and ArduSub's failsafes (:mod:`~pierguard.sim.failsafe`);
:mod:`~pierguard.sim.montecarlo` flies many seeded runs; :mod:`~pierguard.sim.logs`
writes and reads the run's files.
"""

from pierguard.sim.current import Current
from pierguard.sim.faults import FAULTS, Fault
from pierguard.sim.navigation import Navigation
from pierguard.sim.run import Route, SimError, SimRun, simulate
from pierguard.sim.safety import SafetyLimits, SafetyMonitor
from pierguard.sim.vehicle import BLUEROV2_HEAVY, VehicleParams

__all__ = ["BLUEROV2_HEAVY", "FAULTS", "Current", "Fault", "Navigation", "Route", "SafetyLimits", "SafetyMonitor", "SimError",
           "SimRun", "VehicleParams", "simulate"]
