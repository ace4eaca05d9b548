import numpy as np

from pierguard.collision.safemap import SafeMap
from pierguard.world.grid import OccupancyGrid


def make():
    occ = np.zeros((8, 8, 4), bool)
    occ[4, 4, 1] = True
    return OccupancyGrid(occ, 0.5, (10.0, 20.0, -2.0))


def test_checker_works_in_metres_on_the_inflated_grid():
    checker = SafeMap(make(), clearance=0.5)
    # Inside the one-voxel band the map's outside blocks, every voxel whose cube touches the obstacle's.
    assert np.count_nonzero(checker.blocked[1:-1, 1:-1, 1:-1]) == 3 * 3 * 2
    for axis in range(3):
        assert checker.blocked.take([0, -1], axis=axis).all()
    assert not checker.point_free([12.25, 22.25, -1.25])
    assert not checker.point_free([12.75, 22.25, -1.25])
    assert checker.point_free([13.25, 22.25, -1.25])
    assert not checker.point_free([10.25, 21.25, -1.25])  # 0.25 m from the map's side: within the clearance
    assert checker.segment_free([10.75, 20.75, -1.25], [13.25, 20.75, -1.25])
    assert not checker.segment_free([10.75, 22.25, -1.25], [13.25, 22.25, -1.25])
    assert not checker.segment_free([10.75, 20.75, -1.25], [10.25, 20.75, -1.25])


def test_non_finite_points_and_segments_are_invalid():
    checker = SafeMap(make(), clearance=0.0)
    assert checker.points_free(np.array([[np.nan, 20.5, -1.5], [10.5, 20.5, -1.5]])).tolist() == [False, True]
    assert checker.segments_free(np.array([[10.5, 20.5, -1.5]] * 2), np.array([[np.inf, 20.5, -1.5], [11.5, 20.5, -1.5]])).tolist() == [False, True]


def test_path_free_and_segment_voxels():
    checker = SafeMap(make(), clearance=0.0)
    path = np.array([[10.25, 20.25, -1.75], [13.75, 20.25, -1.75], [13.75, 23.75, -1.75]])
    assert checker.path_free(path)
    assert not checker.path_free(np.array([[10.25, 22.25, -1.25], [13.75, 22.25, -1.25]]))
    assert checker.path_free(path[:1])
    voxels = checker.segment_voxels([10.25, 20.25, -1.75], [11.75, 20.25, -1.75])
    assert voxels.tolist() == [[0, 0, 0], [1, 0, 0], [2, 0, 0], [3, 0, 0]]
