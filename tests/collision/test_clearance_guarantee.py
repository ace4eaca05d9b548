"""The clearance guarantee, checked against an independent exact distance.

Whatever the checker accepts keeps at least the clearance from every blocked voxel's
cube and from the map's outside: segments on thousands of random maps, resolutions and clearances (sub-voxel ones
included), and paths that the planners return.
"""

import numpy as np
import pytest

from pierguard.collision.safemap import SafeMap
from pierguard.planners.api import plan
from pierguard.planners.result import Budget
from pierguard.problems.problem import Problem
from pierguard.world.grid import OccupancyGrid

from geometry import clearance_of, segment_box_distance


def test_the_independent_distance_is_exact_on_hand_cases():
    lo, hi = np.array([[1.0, 0, 0]]), np.array([[2.0, 1, 1]])
    assert segment_box_distance(np.array([0.0, 0.5, 0.5]), np.array([0.0, 0.5, 0.5]), lo, hi)[0] == 1.0
    assert segment_box_distance(np.array([0.0, 2.0, 0.5]), np.array([3.0, 2.0, 0.5]), lo, hi)[0] == 1.0
    assert np.isclose(segment_box_distance(np.array([0.0, 4.0, 0.5]), np.array([4.0, 0.0, 0.5]), lo, hi)[0], np.sqrt(2) / 2)
    assert segment_box_distance(np.array([0.0, 0.5, 0.5]), np.array([3.0, 0.5, 0.5]), lo, hi)[0] == 0.0


def test_accepted_segments_keep_the_clearance_on_thousands_of_random_maps():
    rng = np.random.default_rng(2026)
    accepted = rejected = 0
    for trial in range(3000):
        shape = tuple(int(n) for n in rng.integers(5, 13, size=3))
        occ = rng.random(shape) < rng.uniform(0.01, 0.12)
        resolution = float(rng.choice([0.1, 0.25, 0.3, 0.5, 0.7, 1.0, 2.0]))
        origin = rng.uniform(-5, 5, size=3)
        # Clearances from zero to three voxels, half of them below one voxel.
        clearance = float(rng.choice([rng.uniform(0, 1), rng.uniform(0, 3)])) * resolution
        grid = OccupancyGrid(occ, resolution, origin)
        checker = SafeMap(grid, clearance)
        lo, hi = grid.bounds
        # Half the starts in voxels the inflation left free (the rest anywhere), so both verdicts are common.
        free = np.argwhere(~checker.blocked)
        starts = rng.uniform(lo, hi, size=(8, 3))
        if len(free):
            picked = grid.origin + resolution * (free[rng.integers(len(free), size=8)] + rng.random((8, 3)))
            starts = np.where(rng.random((8, 1)) < 0.5, picked, starts)
        ends = np.where(rng.random((8, 1)) < 0.5, starts + rng.normal(0, resolution, (8, 3)), rng.uniform(lo, hi, size=(8, 3)))
        free = checker.segments_free(starts, ends)
        for a, b, ok in zip(starts, ends, free):
            if ok:
                accepted += 1
                assert clearance_of(np.array([a, b]), grid) >= clearance - 1e-9, (trial, a, b, clearance)
            else:
                rejected += 1
    assert accepted > 1000 and rejected > 1000


@pytest.mark.parametrize("resolution, clearance", [(1.0, 0.39), (0.5, 0.5), (0.25, 0.6), (0.5, 1.2)])
def test_planned_paths_keep_the_clearance(resolution, clearance):
    rng = np.random.default_rng(int(resolution * 100 + clearance * 10))
    shape = (30, 30, 12)
    occ = np.zeros(shape, bool)
    for _ in range(14):  # random piles from seabed to surface
        i, j = rng.integers(4, 26, size=2)
        occ[i:i + int(rng.integers(1, 3)), j:j + int(rng.integers(1, 3)), :] = True
    grid = OccupancyGrid(occ, resolution)
    free = np.argwhere(~grid.inflate(clearance).occupancy)
    solved = 0
    for seed in range(3):
        pick = np.random.default_rng(seed).choice(len(free), 2, replace=False)
        start, goal = grid.index_to_world(free[pick])
        problem = Problem(grid, start, goal, clearance)
        for name in ("rrt_star_connect", "rbi_rrt_star"):
            result = plan(problem, name, budget=Budget(max_iterations=3000), rng=seed, postprocess="smooth")
            if result.solved:
                solved += 1
                assert clearance_of(result.path, grid) >= clearance - 1e-9
    assert solved >= 4
