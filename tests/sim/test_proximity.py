"""Distances to the structure against a brute force, the predicted contact against kinematics, the Monte Carlo
report against the binomial's known interval."""

import numpy as np
import pytest

from pierguard.errors import PierGuardError
from pierguard.problems.problem import BLUEROV2_HEAVY_RADIUS
from pierguard.sim.frames import rotation
from pierguard.sim.hull import HALF_EXTENTS
from pierguard.sim.montecarlo import check_runs, draw_current, report
from pierguard.sim.proximity import PREDICTION_STEP, REACH, hull_clearance, nearest_cube, predicted_contact
from pierguard.world.grid import OccupancyGrid


def brute_distance(grid: OccupancyGrid, point: np.ndarray) -> float:
    """Point to the nearest blocked cube, every cube tried, and the map's outside as a half-space per face."""
    blocked = np.argwhere(grid.occupancy)
    lo = grid.origin + blocked * grid.resolution
    gap = np.maximum(np.maximum(lo - point, point - (lo + grid.resolution)), 0.0)
    inside = np.min(np.linalg.norm(gap, axis=1)) if len(blocked) else np.inf
    low, high = grid.bounds
    outside = np.min(np.r_[point - low, high - point])
    return float(min(inside, outside, REACH))


def test_the_nearest_cube_equals_a_brute_force():
    rng = np.random.default_rng(3)
    occupancy = rng.random((14, 12, 10)) < 0.04
    grid = OccupancyGrid(occupancy, 0.3, np.array([1.0, -2.0, 0.5]))
    low, high = grid.bounds
    points = low + rng.random((200, 3)) * (high - low)
    for point in points:
        distance, towards = nearest_cube(grid.occupancy, grid.origin, grid.resolution, point, REACH)
        assert distance == pytest.approx(brute_distance(grid, point), abs=1e-12)
        if 0 < distance < REACH:
            assert np.linalg.norm(towards) == pytest.approx(1.0)
    clearance = hull_clearance(grid, points)
    assert clearance == pytest.approx([brute_distance(grid, p) - BLUEROV2_HEAVY_RADIUS for p in points], abs=1e-12)


def wall() -> OccupancyGrid:
    occupancy = np.zeros((40, 20, 20), dtype=bool)
    occupancy[30:, :, :] = True  # a wall at x >= 7.5 m
    return OccupancyGrid(occupancy, 0.25, np.zeros(3))


def test_a_hull_driven_at_a_wall_predicts_its_contact_when_kinematics_do():
    grid = wall()
    level = rotation(0.0, 0.0, 0.0)  # heading north: body x along map y, so the box's half width faces east
    half_width = HALF_EXTENTS[1]
    position = np.array([5.0, 2.5, 2.5])
    gap = 7.5 - position[0] - half_width - 0.05
    assert predicted_contact(grid, position, level, np.array([0.5, 0.0, 0.0]), 3.0, 0.05) == np.inf  # 4.3 s away
    for speed in (1.0, 2.0, 4.0):
        when = predicted_contact(grid, position, level, np.array([speed, 0.0, 0.0]), 3.0, 0.05)
        # the first pose at or after the kinematic contact, or one step before it (the poses are padded between)
        assert gap / speed - PREDICTION_STEP - 1e-9 <= when <= gap / speed + PREDICTION_STEP + 1e-9
    assert predicted_contact(grid, position, level, np.array([0.0, 0.5, 0.0]), 3.0, 0.05) == np.inf  # alongside
    assert predicted_contact(grid, position, level, np.array([-1.0, 0.0, 0.0]), 3.0, 0.05) == np.inf  # away


def test_the_report_gives_the_clopper_pearson_interval_and_the_clearance_that_kept_every_run_clear():
    results = [{"hull_contact": None, "min_hull_clearance_m": 0.1 + 0.001 * i, "position_error_max_m": 0.2,
                "outcome": "arrived"} for i in range(100)]
    out = report(results, clearance=0.5)
    assert out["contact_probability"] == {"contacts": 0, "estimate": 0.0, "interval_95": [0.0, 0.0362]}
    assert out["clearance_for_every_run_m"] == pytest.approx(0.4) and not out["clearance_is_lower_bound"]
    results[5] = {"hull_contact": {"time": 1.0}, "min_hull_clearance_m": -0.05, "position_error_max_m": 0.6,
                  "outcome": "contact"}
    out = report(results, clearance=0.5)
    assert out["contact_probability"]["contacts"] == 1
    assert out["contact_probability"]["interval_95"] == [0.0003, 0.0545]  # the exact binomial interval for 1 of 100
    assert out["clearance_for_every_run_m"] == pytest.approx(0.55) and out["clearance_is_lower_bound"]
    assert out["outcomes"] == {"arrived": 99, "contact": 1}


def test_the_runs_currents_are_seeded_and_bounded():
    currents = [draw_current(3, i, 0.5).mean for i in range(50)]
    assert currents == [draw_current(3, i, 0.5).mean for i in range(50)]
    speeds = np.hypot(*np.array(currents)[:, :2].T)
    assert speeds.max() <= 0.5 and speeds.min() >= 0.0 and len(set(currents)) == 50


@pytest.mark.parametrize(("runs", "current"), [(0, 0.5), (-3, 0.5), (10**6, 0.5), (5, -1.0), (5, float("nan"))])
def test_bad_run_counts_are_refused(runs, current):
    with pytest.raises(PierGuardError):
        check_runs(runs, current)
