"""The BlueROV2's battery: Blue Robotics' 14.8 V 18 Ah Li-ion pack (four cells in series), drained by the thrusters'
electrical power and the hotel load (electronics and lights).

The pack's rest voltage is taken linear in its charge between the cells' empty and full
voltages, and sags under load by the current times an internal resistance; the current
is the power over that voltage, so the charge drawn grows faster as the pack empties.
"""

from __future__ import annotations

import numpy as np

CAPACITY_AH = 18.0
"""Ah: Blue Robotics' 14.8 V 18 Ah Li-ion pack."""
CELLS = 4
CELL_VOLTS = (3.0, 4.2)
"""V per Li-ion cell empty and full."""
PACK_RESISTANCE = 0.03
"""Ohm: an assumed internal resistance of the pack."""
HOTEL_LOAD_W = 40.0
"""W: two Lumen lights at their rated 15 W each (Blue Robotics) and the electronics (flight controller, onboard
computer, camera, tether interface; an assumed 10 W), drawn the whole run."""
USABLE_SHARE = 0.8
"""Share of the pack's charge a mission may use: the rest is the reserve to recover the vehicle."""


def pack_energy_wh() -> float:
    """Wh the pack holds from full to empty under the linear rest-voltage model."""
    return CAPACITY_AH * CELLS * float(np.mean(CELL_VOLTS))


def rest_voltage(used_ah: float) -> float:
    """V: the pack's rest voltage with ``used_ah`` drawn from full (linear in the charge left)."""
    charge = max(1.0 - used_ah / CAPACITY_AH, 0.0)
    return CELLS * (CELL_VOLTS[0] + (CELL_VOLTS[1] - CELL_VOLTS[0]) * charge)


class Pack:
    """The pack drained step by step, as the simulation loop draws on it: :meth:`draw` returns the voltage under load
    that the thrusters see (the same model as :func:`drain`)."""

    def __init__(self) -> None:
        self.used_ah = 0.0
        self.voltage = rest_voltage(0.0)

    def draw(self, power: float, dt: float) -> float:
        rest = rest_voltage(self.used_ah)
        current = power / rest
        self.voltage = rest - current * PACK_RESISTANCE
        self.used_ah += current * dt / 3600.0
        return self.voltage


def drain(time: np.ndarray, power: np.ndarray) -> dict:
    """The pack over a run drawing ``power`` (n,) W at ``time`` (n,) s, from full.

    Returns
    -------
    dict
        ``voltage`` (n,) V, ``current`` (n,) A, ``used_ah`` (n,) charge drawn, ``energy_wh`` (n,) energy drawn and
        ``charge`` (n,) state of charge, 0..1.
    """
    steps = np.diff(time)
    n = len(power)
    used, energy, voltage, current = (np.zeros(n) for _ in range(4))
    for i in range(n):  # the charge drawn so far sets the rest voltage, the voltage the current for the power
        if i:
            used[i] = used[i - 1] + current[i - 1] * steps[i - 1] / 3600.0
            energy[i] = energy[i - 1] + power[i - 1] * steps[i - 1] / 3600.0
        rest = rest_voltage(used[i])
        current[i] = power[i] / rest
        voltage[i] = rest - current[i] * PACK_RESISTANCE
    charge = np.clip(1.0 - used / CAPACITY_AH, 0.0, 1.0)
    return {"voltage": voltage, "current": current, "used_ah": used, "energy_wh": energy, "charge": charge}


def battery_summary(time: np.ndarray, thrust_power: np.ndarray) -> dict:
    """JSON-ready battery figures of a run whose thrusters drew ``thrust_power`` (n,) W at ``time`` (n,) s."""
    return pack_figures(time, drain(time, thrust_power + HOTEL_LOAD_W))


def pack_figures(time: np.ndarray, pack: dict) -> dict:
    """JSON-ready figures of a pack :func:`drain` gave over ``time`` (n,) s (the hotel load drawn throughout)."""
    duration = float(time[-1] - time[0]) if len(time) else 0.0
    end = float(pack["charge"][-1]) if len(time) else 1.0
    return {"hotel_energy_wh": round(HOTEL_LOAD_W * duration / 3600.0, 4),
            "battery_energy_wh": round(float(pack["energy_wh"][-1]) if len(time) else 0.0, 4),
            "battery_charge_end": round(end, 4),
            "battery_exceeded": bool(1.0 - end > USABLE_SHARE)}
