"""The hull check: separating-axis overlap against a linear-programming brute force, and trajectory contacts."""

import numpy as np
import pytest
from scipy.optimize import linprog

from pierguard.sim.frames import rotation
from pierguard.sim.hull import HALF_EXTENTS, boxes_overlap, check_hull, sweep_padding
from pierguard.world.grid import OccupancyGrid


def overlap_by_lp(centre, axes, half, cube_centre, cube_half) -> bool:
    """Whether some point lies in both boxes: a feasibility LP over (p, s) with p = centre + axes s."""
    # Variables s (3,): point p = centre + axes @ s, |s_j| <= half_j, |p - cube_centre|_inf <= cube_half.
    A = np.vstack([axes, -axes])
    b = np.r_[cube_centre + cube_half - centre, -(cube_centre - cube_half - centre)]
    result = linprog(np.zeros(3), A_ub=A, b_ub=b, bounds=[(-h, h) for h in half], method="highs")
    return result.status == 0


def test_overlap_agrees_with_linear_programming_on_random_boxes():
    rng = np.random.default_rng(0)
    half = np.array(HALF_EXTENTS)
    agree, hits = 0, 0
    for _ in range(1500):
        axes = rotation(*rng.uniform(-np.pi, np.pi, 3))
        centre = rng.uniform(-0.5, 0.5, 3)
        cube = rng.uniform(-0.5, 0.5, 3)
        expected = overlap_by_lp(centre, axes, half, cube, 0.25)
        got = boxes_overlap(centre, np.ascontiguousarray(axes), half, cube, 0.25)
        agree += got == expected
        hits += expected
    assert agree == 1500
    assert 200 < hits < 1300  # both outcomes well represented


def test_a_box_touching_a_cube_face_overlaps_and_one_just_apart_does_not():
    axes = np.eye(3)
    half = np.array([0.5, 0.5, 0.5])
    cube = np.array([1.0, 0.0, 0.0])
    assert boxes_overlap(np.zeros(3), axes, half, cube, 0.5)
    assert not boxes_overlap(np.array([-1e-6, 0, 0]), axes, half, cube, 0.5)
    # Rotated 45 degrees about z: the corner reaches sqrt(2)/2.
    turned = np.ascontiguousarray(rotation(0.0, 0.0, np.pi / 4))
    face = 1.0  # the cube centred at x = 1.5 with half-edge 0.5
    assert boxes_overlap(np.array([face - np.sqrt(0.5) + 1e-6, 0, 0]), turned, half, cube * 1.5, 0.5)
    assert not boxes_overlap(np.array([face - np.sqrt(0.5) - 1e-6, 0, 0]), turned, half, cube * 1.5, 0.5)


def test_trajectory_contact_is_found_at_the_first_touching_sample():
    occupancy = np.zeros((20, 10, 10), dtype=bool)
    occupancy[12, :, :] = True  # a wall whose face is at x = 6 m
    grid = OccupancyGrid(occupancy, 0.5)
    x = np.linspace(2.0, 5.9, 40)
    centres = np.column_stack([x, np.full(40, 2.5), np.full(40, 2.5)])
    rotations = np.repeat(rotation(0.0, 0.0, np.pi / 2)[None], 40, axis=0)  # NED heading east = map +x
    contact = check_hull(grid, np.arange(40.0), centres, rotations)
    first = int(np.argmax(x + HALF_EXTENTS[0] + sweep_padding(centres, np.zeros((40, 3, 3)) + np.eye(3), np.array(HALF_EXTENTS)) >= 6.0))
    assert contact is not None and not contact.outside
    assert contact.sample == first
    assert contact.voxel[0] == 12
    assert check_hull(grid, np.arange(20.0), centres[:20], rotations[:20]) is None


def test_leaving_the_map_counts_as_contact():
    grid = OccupancyGrid(np.zeros((10, 10, 10), dtype=bool), 0.5)
    centres = np.array([[2.5, 2.5, 2.5], [2.5, 2.5, 0.1]])
    contact = check_hull(grid, np.array([0.0, 1.0]), centres, np.repeat(np.eye(3)[None], 2, axis=0))
    assert contact is not None and contact.outside and contact.sample == 1


@pytest.mark.parametrize("yaw", [0.0, 0.7])
def test_sweep_padding_is_the_largest_corner_displacement(yaw):
    axes = np.repeat(rotation(0.0, 0.0, yaw)[None], 3, axis=0)
    centres = np.array([[0, 0, 0], [0.1, 0, 0], [0.1, 0.3, 0.0]])
    np.testing.assert_allclose(sweep_padding(centres, axes, np.array(HALF_EXTENTS)), [0.0, 0.1, 0.3])


def test_the_monitor_margin_grows_the_hull_box():
    from pierguard.sim.hull import hull_touches

    occupancy = np.zeros((20, 10, 10), dtype=bool)
    occupancy[12, :, :] = True  # wall face at x = 6 m
    grid = OccupancyGrid(occupancy, 0.5)
    facing_east = rotation(0.0, 0.0, np.pi / 2)
    front = 6.0 - HALF_EXTENTS[0]  # the hull's bow just touching the wall
    assert not hull_touches(grid, np.array([front - 0.06, 2.5, 2.5]), facing_east, 0.05)
    assert hull_touches(grid, np.array([front - 0.04, 2.5, 2.5]), facing_east, 0.05)
    assert not hull_touches(grid, np.array([front - 0.04, 2.5, 2.5]), facing_east, 0.0)
