"""An inspection of a small pier end to end, and the two patterns."""

import numpy as np
import pytest
from inspection.worlds import small_pier

from pierguard.collision.safemap import SafeMap
from pierguard.errors import PierGuardError
from pierguard.inspection import Camera, default_launch, default_targets, grid_join, plan_inspection
from pierguard.inspection.camera import seen
from pierguard.inspection.patterns import figure_eight, lawnmower, pile_list


@pytest.fixture(scope="module")
def pier():
    return small_pier()


@pytest.fixture(scope="module")
def inspection(pier):
    return plan_inspection(pier, default_targets(pier), camera=Camera(), clearance=0.5,
                           launch=default_launch(pier, 0.5), join=grid_join, rng=3, jobs=1)


def test_the_tour_sees_the_requested_share_starts_and_ends_at_launch_and_keeps_the_clearance(pier, inspection):
    report = inspection.report
    assert report["coverage_of_coverable"] >= 0.99
    launch = default_launch(pier, 0.5)
    np.testing.assert_allclose(inspection.waypoints[0], launch)
    np.testing.assert_allclose(inspection.waypoints[-1], launch)
    assert SafeMap(pier, 0.5).path_free(inspection.waypoints)
    assert inspection.capture.sum() == report["viewpoints"] == len(inspection.viewpoints)
    assert report["lower_bound_m"] <= report["tour_cost_m"] + 1e-6
    assert report["tour_cost_m"] <= report["two_opt_m"] + 1e-6 and report["tour_cost_m"] <= report["nearest_neighbour_m"] + 1e-6
    # The seen flags are what the camera sees from the capture waypoints, recomputed independently.
    surface = default_targets(pier)
    sight = SafeMap(pier, 0.0)
    again = np.zeros(len(surface), dtype=bool)
    for p, yaw, tilt in zip(inspection.waypoints[inspection.capture], inspection.yaw[inspection.capture],
                            inspection.tilt[inspection.capture]):
        again |= seen(Camera(), sight, p, yaw, tilt, surface.centres, surface.normals, surface.faces, pier.resolution)
    np.testing.assert_array_equal(again, inspection.seen)


def test_the_same_seed_gives_the_same_mission(pier, inspection):
    again = plan_inspection(pier, default_targets(pier), camera=Camera(), clearance=0.5,
                            launch=default_launch(pier, 0.5), join=grid_join, rng=3, jobs=1)
    np.testing.assert_array_equal(again.waypoints, inspection.waypoints)


def test_patterns_circle_and_sweep_the_piles_collision_free(pier):
    piles = pile_list(pier)
    assert len(piles) == 4
    np.testing.assert_allclose(piles[:, 2], np.sqrt(1.0 / np.pi))  # 1 m^2 cross-sections
    surface = default_targets(pier)
    launch = default_launch(pier, 0.5)
    eight = figure_eight(pier, surface, (0, 1), camera=Camera(), clearance=0.5, launch=launch, join=grid_join,
                         standoff=1.0, depths=[3.0])
    checker = SafeMap(pier, 0.5)
    assert checker.path_free(eight.waypoints)
    loops = eight.waypoints[eight.capture]
    assert len(loops) == 48
    for centre, ring in ((piles[0, :2], loops[:24]), (piles[1, :2], loops[24:])):
        np.testing.assert_allclose(np.linalg.norm(ring[:, :2] - centre, axis=1), piles[0, 2] + 1.0)
    # The camera faces the pile it circles.
    facing = np.column_stack([np.cos(eight.yaw[eight.capture]), np.sin(eight.yaw[eight.capture])])
    towards = np.r_[np.repeat(piles[:1, :2], 24, 0), np.repeat(piles[1:2, :2], 24, 0)] - loops[:, :2]
    assert np.all(np.sum(facing * towards, axis=1) > 0.99 * np.linalg.norm(towards, axis=1))
    assert eight.report["seen"] > 0
    sweep = lawnmower(pier, surface, (0, 2), camera=Camera(), clearance=0.5, launch=launch, join=grid_join,
                      standoff=1.0)
    assert checker.path_free(sweep.waypoints)
    assert len(np.unique(np.round(sweep.waypoints[sweep.capture][:, 2], 6))) == 3  # three depths


def test_a_pattern_through_an_obstacle_is_refused(pier):
    with pytest.raises(PierGuardError, match="within the 0.5 m clearance|not collision-free"):
        figure_eight(pier, default_targets(pier), (0, 1), camera=Camera(), clearance=0.5,
                     launch=default_launch(pier, 0.5), join=grid_join, standoff=0.2, depths=[3.0])
