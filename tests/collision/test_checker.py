import numpy as np

from pierguard.collision.checker import CollisionChecker
from pierguard.world.grid import OccupancyGrid


def make():
    occ = np.zeros((8, 8, 4), bool)
    occ[4, 4, 1] = True
    return OccupancyGrid(occ, 0.5, (10.0, 20.0, -2.0))


def test_checker_works_in_metres_on_the_inflated_grid():
    checker = CollisionChecker(make(), clearance=0.5)
    assert np.count_nonzero(checker.blocked) == 27  # every voxel whose cube touches the obstacle's
    assert not checker.point_free([12.25, 22.25, -1.25])
    assert not checker.point_free([12.75, 22.25, -1.25])
    assert checker.point_free([13.25, 22.25, -1.25])
    assert checker.segment_free([10.25, 20.25, -1.75], [13.75, 20.25, -1.75])
    assert not checker.segment_free([10.25, 22.25, -1.25], [13.75, 22.25, -1.25])


def test_non_finite_points_and_segments_are_invalid():
    checker = CollisionChecker(make(), clearance=0.0)
    assert checker.points_free(np.array([[np.nan, 20.5, -1.5], [10.5, 20.5, -1.5]])).tolist() == [False, True]
    assert checker.segments_free(np.array([[10.5, 20.5, -1.5]] * 2), np.array([[np.inf, 20.5, -1.5], [11.5, 20.5, -1.5]])).tolist() == [False, True]


def test_path_free_and_segment_voxels():
    checker = CollisionChecker(make(), clearance=0.0)
    path = np.array([[10.25, 20.25, -1.75], [13.75, 20.25, -1.75], [13.75, 23.75, -1.75]])
    assert checker.path_free(path)
    assert not checker.path_free(np.array([[10.25, 22.25, -1.25], [13.75, 22.25, -1.25]]))
    assert checker.path_free(path[:1])
    voxels = checker.segment_voxels([10.25, 20.25, -1.75], [11.75, 20.25, -1.75])
    assert voxels.tolist() == [[0, 0, 0], [1, 0, 0], [2, 0, 0], [3, 0, 0]]
