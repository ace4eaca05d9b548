"""The vehicle model against hand-solved cases: energy, terminal speed, allocation, integration order."""

import numpy as np
import pytest

from pierguard.sim.frames import enu_to_ned, map_yaw_to_heading, ned_to_enu, rotation
from pierguard.sim.thrusters import (
    FORWARD_LIMIT,
    NOMINAL_VOLTS,
    REVERSE_LIMIT,
    allocate,
    allocation_inverse,
    allocation_matrix,
    thrust_limits,
)
from pierguard.sim.vehicle import (
    ATTITUDE,
    BLUEROV2_HEAVY,
    SEAWATER_DENSITY,
    STATE_DTYPE,
    STATE_SIZE,
    THRUST,
    VehicleParams,
    holdable_current,
    rk4,
    state_array,
    state_records,
)

ZERO3, ZERO6, ZERO8 = np.zeros(3), np.zeros(6), np.zeros(8)


def neutral(**changes) -> VehicleParams:
    """The BlueROV2 Heavy made neutrally buoyant with the CB at the CG (no restoring forces)."""
    return VehicleParams(volume=13.5 / SEAWATER_DENSITY, centre_of_buoyancy=(0.0, 0.0, 0.0), **changes)


def test_a_state_reads_and_writes_by_name_through_its_record_view():
    x = np.arange(20.0)
    record = state_records(x)
    assert record["attitude"].tolist() == [3.0, 4.0, 5.0] and record["thrust"].tolist() == list(range(12, 20))
    record["attitude"][2] = -1.0  # a view: the state itself changes
    assert x[5] == -1.0 and STATE_SIZE == 20 and x[ATTITUDE][2] == -1.0 and x[THRUST][0] == 12.0
    many = np.zeros(4, STATE_DTYPE)
    many["velocity"][2] = (1.0, 2.0, 3.0)
    flat = state_array(many)
    assert flat.shape == (4, 20) and flat[2, 6:9].tolist() == [1.0, 2.0, 3.0] and np.shares_memory(flat, many)
    assert np.shares_memory(state_records(flat), many)


def test_kinetic_energy_is_conserved_without_thrust_and_damping():
    params = neutral()
    model = params.model()
    mass = params.mass_matrix()
    x = np.zeros(STATE_SIZE)
    x[6:12] = [0.3, -0.2, 0.1, 0.4, -0.3, 0.5]
    energy = 0.5 * x[6:12] @ mass @ x[6:12]
    for _ in range(100):
        x = rk4(model, x, ZERO8, ZERO6, ZERO3, ZERO3, 0.01, 10, 0.0)
        assert 0.5 * x[6:12] @ mass @ x[6:12] == pytest.approx(energy, rel=1e-9)
    assert np.linalg.norm(x[:3]) > 1.0  # it did move


def test_constant_surge_force_settles_where_thrust_equals_damping():
    params = neutral()
    force = 20.0
    d1, d2 = params.linear_damping[0], params.quadratic_damping[0]
    expected = (-d1 + np.sqrt(d1 * d1 + 4 * d2 * force)) / (2 * d2)
    x = rk4(params.model(), np.zeros(STATE_SIZE), ZERO8, np.array([force, 0, 0, 0, 0, 0.0]), ZERO3, ZERO3, 0.01, 6000, 1.0)
    assert x[6] == pytest.approx(expected, abs=1e-9)
    np.testing.assert_allclose(x[7:12], 0.0, atol=1e-12)


def test_positive_buoyancy_rises_to_the_terminal_heave_speed():
    params = BLUEROV2_HEAVY
    net = params.buoyancy - params.weight
    d1, d2 = params.linear_damping[2], params.quadratic_damping[2]
    expected = (-d1 + np.sqrt(d1 * d1 + 4 * d2 * net)) / (2 * d2)
    x = rk4(params.model(), np.zeros(STATE_SIZE), ZERO8, ZERO6, ZERO3, ZERO3, 0.01, 6000, 1.0)
    assert net > 0
    assert -x[8] == pytest.approx(expected, abs=1e-9)  # NED: rising is negative w


def test_a_steady_current_carries_the_unpowered_vehicle_at_its_speed():
    current = np.array([0.3, -0.2, 0.0])
    model = neutral().model()
    half = rk4(model, np.zeros(STATE_SIZE), ZERO8, ZERO6, current, ZERO3, 0.01, 3000, 1.0)
    full = rk4(model, half, ZERO8, ZERO6, current, ZERO3, 0.01, 3000, 1.0)
    lag = [np.linalg.norm(rotation(*x[3:6]) @ x[6:9] - current) for x in (half, full)]
    # Sway has quadratic damping only, so the relative speed decays like 1/t, not exponentially.
    assert lag[1] < 0.6 * lag[0] and lag[1] < 2e-3


def test_rk4_at_the_chosen_step_has_converged():
    model = BLUEROV2_HEAVY.model()
    command = np.array([30, -20, 10, 25, 15, -10, 20, 5.0])
    start = np.zeros(STATE_SIZE)

    def final(dt):
        return rk4(model, start, command, ZERO6, np.array([0.2, 0.1, 0.0]), ZERO3, dt, int(round(5.0 / dt)), 1.0)

    reference = final(0.00125)
    errors = [np.max(np.abs(final(dt)[:12] - reference[:12])) for dt in (0.04, 0.02, 0.01)]
    assert errors[2] < 1e-6  # the simulator's step, 0.01 s
    assert errors[0] / errors[1] > 10 and errors[1] / errors[2] > 10  # fourth order: about 16 per halving


def test_allocation_reproduces_feasible_wrenches_within_the_limits():
    B = allocation_matrix()
    assert np.linalg.matrix_rank(B) == 6
    inverse = allocation_inverse(B)
    rng = np.random.default_rng(0)
    for _ in range(200):
        wrench = rng.uniform(-1, 1, 6) * [40, 40, 60, 4, 4, 4]
        thrust, scale = allocate(inverse, wrench, FORWARD_LIMIT, REVERSE_LIMIT)
        assert scale == 1.0
        np.testing.assert_allclose(B @ thrust, wrench, atol=1e-9)
        assert np.all(thrust <= FORWARD_LIMIT) and np.all(thrust >= -REVERSE_LIMIT)


def test_allocation_scales_an_infeasible_wrench_keeping_its_direction():
    inverse = allocation_inverse(allocation_matrix())
    wrench = np.array([400.0, 0, 0, 0, 0, 0])
    thrust, scale = allocate(inverse, wrench, FORWARD_LIMIT, REVERSE_LIMIT)
    assert 0 < scale < 1
    np.testing.assert_allclose(allocation_matrix() @ thrust, scale * wrench, atol=1e-9)
    assert max(thrust.max() / FORWARD_LIMIT, -thrust.min() / REVERSE_LIMIT) == pytest.approx(1.0)
    # Four horizontal thrusters at 45 degrees: full surge is 2 sqrt(2) times the reverse-limited thrust.
    assert scale * 400 == pytest.approx(4 * REVERSE_LIMIT / np.sqrt(2))


def test_frames_round_trip_and_rotation_is_proper():
    points = np.random.default_rng(1).normal(size=(10, 3))
    np.testing.assert_array_equal(ned_to_enu(enu_to_ned(points)), points)
    R = rotation(0.3, -0.2, 1.1)
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)
    assert np.linalg.det(R) == pytest.approx(1.0)
    # Map yaw 0 (east) is NED heading +90 degrees; map yaw 90 (north) is heading 0.
    np.testing.assert_allclose(map_yaw_to_heading(np.array([0.0, np.pi / 2])), [np.pi / 2, 0.0], atol=1e-12)


def test_saturated_allocation_keeps_depth_and_attitude_and_scales_the_horizontal_push():
    B = allocation_matrix()
    inverse = allocation_inverse(B)
    wrench = np.array([300.0, 100.0, 20.0, 1.0, -2.0, 3.0])
    thrust, share = allocate(inverse, wrench, FORWARD_LIMIT, REVERSE_LIMIT)
    delivered = B @ thrust
    assert 0 < share < 1
    np.testing.assert_allclose(delivered[2:5], wrench[2:5], atol=1e-9)  # heave, roll, pitch in full
    np.testing.assert_allclose(delivered[[0, 1, 5]], share * wrench[[0, 1, 5]], atol=1e-9)
    assert np.all(thrust <= FORWARD_LIMIT + 1e-9) and np.all(thrust >= -REVERSE_LIMIT - 1e-9)
    assert np.isclose(thrust.max(), FORWARD_LIMIT) or np.isclose(thrust.min(), -REVERSE_LIMIT)


def test_the_holdable_current_is_where_the_weakest_heading_saturates():
    # Level, a horizontal current c at angle a to the bow needs surge (13.7 + 141 |u|) u and sway 217 |v| v
    # (u = c cos a, v = c sin a); the four 45-degree horizontals share them, the most loaded one carrying
    # (|X| + |Y|) / (4 cos 45) and the one opposite it as much in reverse, so the reverse limit binds.
    # (Munk's moment, the added-mass coupling, is left out of this hand figure: it is small at these speeds.)
    angles = np.radians(np.arange(0.0, 90.0, 0.01))
    push = 4 * np.cos(np.pi / 4) * thrust_limits(NOMINAL_VOLTS)[1]  # judged at the pack's nominal 14.8 V

    def load(c):
        u, v = c * np.cos(angles), c * np.sin(angles)
        return ((13.7 + 141.0 * u) * u + 217.0 * v * v).max()

    low, high = 0.0, 2.0
    for _ in range(50):
        low, high = ((low + high) / 2, high) if load((low + high) / 2) <= push else (low, (low + high) / 2)
    sway = np.sqrt(push / 217.0)
    assert low < sway  # the weakest heading is a few degrees off the beam, not the beam itself
    for direction in ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.6, -0.8, 0.0)):
        assert holdable_current(np.array(direction)) == pytest.approx(low, rel=1.5e-3)
    assert holdable_current(np.array([0.0, 0.0, 1.0])) > sway  # four vertical thrusters against heave damping
