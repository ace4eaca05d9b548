import numpy as np
import pytest
from scipy import ndimage

from pierguard.errors import NoPathError
from pierguard.heuristic.labels import LABEL_PATHS, corridor, path_mask
from pierguard.problems.problem import Problem
from pierguard.world.grid import OccupancyGrid


def _room(wall_gap: bool) -> Problem:
    occupancy = np.zeros((12, 8, 4), bool)
    occupancy[6, :, :] = True
    if wall_gap:
        occupancy[6, 6, 2] = False
    return Problem(OccupancyGrid(occupancy, 1.0), (1.5, 1.5, 2.5), (10.5, 1.5, 2.5), clearance=0.0)


@pytest.mark.parametrize("path", list(LABEL_PATHS))
def test_each_label_path_goes_through_the_gap_and_none_through_a_closed_wall(path):
    region = corridor(_room(True), dilation=0, path=path)
    assert region[6, 6, 2] == 1.0 and region[6].sum() == 1.0
    assert region[1, 1, 2] == 1.0 and region[10, 1, 2] == 1.0
    with pytest.raises(NoPathError):
        LABEL_PATHS[path](_room(False))


@pytest.mark.parametrize("dilation", [0, 1, 2, 4])
def test_path_mask_is_the_iterated_cube_dilation(dilation):
    """Brute force: scipy's 3x3x3 binary dilation repeated ``dilation`` times, then the blocked voxels removed;
    random voxel sets (paths or not), some touching the grid's faces."""
    rng = np.random.default_rng(dilation)
    for _ in range(20):
        shape = tuple(int(n) for n in rng.integers(3, 14, size=3))
        count = int(rng.integers(1, 12))
        voxels = np.stack([rng.integers(0, n, size=count) for n in shape], axis=1)
        blocked = rng.random(shape) < 0.3
        seed = np.zeros(shape, bool)
        seed[tuple(voxels.T)] = True
        expected = ndimage.binary_dilation(seed, structure=np.ones((3, 3, 3), bool), iterations=dilation) if dilation else seed
        assert np.array_equal(path_mask(shape, voxels, dilation), expected)
        assert np.array_equal(path_mask(shape, voxels, dilation, blocked), expected & ~blocked)
