"""Small seeded worlds shared by the planner tests."""

import numpy as np
import pytest

from pierguard.heuristic.labels import corridor
from pierguard.problems.generate import sample_problems
from pierguard.problems.problem import Problem
from pierguard.world import scenes
from pierguard.world.grid import OccupancyGrid


@pytest.fixture(scope="session")
def hard_problems():
    """Nine hard problems: three each on small map1, map2 (0.5 m clearance) and random maps (a point robot)."""
    grids = [
        (scenes.map1(0, shape=(32, 32, 16)), 0.5),
        (scenes.map2(0, shape=(32, 32, 16)), 0.5),
        (scenes.random_map(0, size=24, density=0.2), 0.0),
    ]
    return [p for g, clearance in grids for p in sample_problems(g, 3, rng=1, hard=True, clearance=clearance)]


@pytest.fixture(scope="session")
def region():
    """A heuristic for the region-based planners: the problem's A* corridor (None for others)."""

    def make(name, problem):
        from pierguard.planners.registry import ALL_PLANNERS

        return corridor(problem, dilation=2) if ALL_PLANNERS[name].needs_heuristic else None

    return make


@pytest.fixture(scope="session")
def window():
    """A wall with a square window; its continuous optimum is known (see ``window_optimum``)."""
    occ = np.zeros((30, 20, 20), bool)
    occ[15, :, :] = True
    occ[15, 8:12, 8:12] = False
    grid = OccupancyGrid(occ, 1.0)
    return Problem(grid, (4.5, 2.5, 10.5), (26.5, 2.5, 4.5), clearance=0.0)
