"""The pack model against its closed form, and the summary's flag when a run would draw into the reserve."""

import numpy as np
import pytest

from pierguard.sim.battery import (
    CAPACITY_AH,
    CELL_VOLTS,
    CELLS,
    HOTEL_LOAD_W,
    USABLE_SHARE,
    battery_summary,
    drain,
    pack_energy_wh,
)


def charge_drawn(power, seconds):
    """Ah drawn at constant power from full: V(Q) = CELLS (v0 + dv (1 - Q / C)), so the energy CELLS ((v0 + dv) Q -
    dv Q^2 / (2 C)) equals power x time; the smaller root of that quadratic."""
    v0, dv = CELL_VOLTS[0], CELL_VOLTS[1] - CELL_VOLTS[0]
    a, b, c = CELLS * dv / (2 * CAPACITY_AH), -CELLS * (v0 + dv), power * seconds / 3600.0
    return (-b - np.sqrt(b * b - 4 * a * c)) / (2 * a)


def test_the_charge_drawn_at_constant_power_follows_the_closed_form():
    time = np.arange(0.0, 3600.0 + 1e-9, 0.1)
    pack = drain(time, np.full(len(time), 150.0))
    assert pack["energy_wh"][-1] == pytest.approx(150.0 * time[-1] / 3600.0, rel=1e-9)
    assert pack["used_ah"][-1] == pytest.approx(charge_drawn(150.0, time[-1]), rel=1e-4)
    assert np.all(np.diff(pack["charge"]) < 0) and np.all(np.diff(pack["voltage"]) < 0)
    assert pack["voltage"][0] == pytest.approx(CELLS * CELL_VOLTS[1] - 150.0 / (CELLS * CELL_VOLTS[1]) * 0.03)
    assert charge_drawn(pack_energy_wh() * 3600.0, 1.0) == pytest.approx(CAPACITY_AH)  # all of it empties the pack


def test_a_run_into_the_reserve_is_flagged_with_the_hotel_load_counted():
    time = np.arange(0.0, 7200.0 + 1e-9, 1.0)
    light = battery_summary(time, np.full(len(time), 20.0))
    assert light["hotel_energy_wh"] == pytest.approx(2 * HOTEL_LOAD_W)
    assert light["battery_energy_wh"] == pytest.approx(2 * (20.0 + HOTEL_LOAD_W), rel=1e-3)
    assert not light["battery_exceeded"] and light["battery_charge_end"] > 1 - USABLE_SHARE
    heavy = battery_summary(time, np.full(len(time), 120.0))  # 320 Wh over two hours: more than the whole pack
    assert heavy["battery_exceeded"] and heavy["battery_charge_end"] < 1 - USABLE_SHARE


def test_the_pack_stepped_in_the_loop_follows_the_closed_form():
    from pierguard.sim.battery import PACK_RESISTANCE, Pack

    pack = Pack()
    for _ in range(int(3600 / 0.05)):
        volts = pack.draw(150.0, 0.05)
    used = charge_drawn(150.0, 3600.0)
    assert pack.used_ah == pytest.approx(used, rel=1e-4)
    rest = CELLS * (CELL_VOLTS[0] + (CELL_VOLTS[1] - CELL_VOLTS[0]) * (1 - used / CAPACITY_AH))
    assert volts == pytest.approx(rest - 150.0 / rest * PACK_RESISTANCE, rel=1e-4)


def test_thrust_limits_follow_the_supply_and_a_drained_pack_holds_less_current():
    from pierguard.sim.thrusters import FORWARD_LIMIT, KGF, REVERSE_LIMIT, thrust_limits
    from pierguard.sim.vehicle import holdable_current

    assert thrust_limits(16.0) == pytest.approx((FORWARD_LIMIT, REVERSE_LIMIT))
    assert thrust_limits(12.0) == pytest.approx((3.71 * KGF, 2.92 * KGF))
    north = np.array([1.0, 0.0, 0.0])
    assert holdable_current(north, volts=12.0) < holdable_current(north) < holdable_current(north, volts=16.0)


@pytest.mark.parametrize(("current", "within"), [((0.0, 0.0, 0.0), 1.6), ((-0.25, 0.0, 0.0), 2.0),
                                                 ((-0.5, 0.0, 0.0), 2.0), ((0.25, 0.0, 0.0), None),
                                                 ((0.0, -0.5, 0.0), None)])
def test_the_preflight_estimate_lies_above_what_the_flight_draws(current, within):
    """Above it always; close to it where the current is the head current the estimate assumes (or none)."""
    from sim.worlds import ROUTE, pier

    from pierguard.sim import Current, Route, simulate
    from pierguard.sim.preflight import flight_energy

    route = Route(ROUTE, clearance=0.5, speed=0.5)
    run = simulate(pier(), route, current=Current(current), rng=2)
    estimate = flight_energy(route, None, float(np.linalg.norm(current)))
    assert run.outcome == "arrived"
    drawn = run.summary()["battery_energy_wh"]
    assert drawn <= estimate["energy_wh"]
    if within is not None:
        assert estimate["energy_wh"] <= within * drawn and estimate["duration_s"] >= 0.9 * run.duration


def test_a_current_with_no_headway_is_found():
    from pierguard.sim.preflight import route_energy, top_water_speed

    assert 0.7 < top_water_speed() < 0.9  # the reverse limit of the aft thrusters binds (0.85 m/s at 16 V)
    assert route_energy(100.0, 0.5, 1, 0.0, 0.8)["headway"] is False
