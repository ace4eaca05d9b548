import numpy as np
import pytest

from pierguard.errors import NoPathError
from pierguard.heuristic.labels import LABEL_PATHS, corridor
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
