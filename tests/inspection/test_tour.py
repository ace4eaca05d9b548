"""Tour order against exhaustive search on eight points; bounds and graph costs against hand results."""

import itertools

import numpy as np
import pytest

from pierguard.inspection.tour import lkh, nearest_neighbour, one_tree_bound, path_costs, tour_length, two_opt
from pierguard.world.grid import OccupancyGrid


def brute_force(costs):
    n = len(costs)
    return min(tour_length(costs, [0, *p]) for p in itertools.permutations(range(1, n)))


@pytest.mark.parametrize("seed", range(6))
def test_lkh_finds_the_optimal_tour_of_eight_points_and_the_bound_lies_below(seed):
    points = np.random.default_rng(seed).uniform(0, 10, (8, 3))
    costs = np.linalg.norm(points[:, None] - points[None], axis=2)
    best = brute_force(costs)
    order = lkh(costs, start=0)
    assert order[0] == 0 and sorted(order) == list(range(8))
    assert tour_length(costs, order) == pytest.approx(best, abs=8e-3)  # LKH runs on millimetres
    greedy = tour_length(costs, nearest_neighbour(costs))
    improved = tour_length(costs, two_opt(costs, nearest_neighbour(costs)))
    assert best - 1e-9 <= improved <= greedy + 1e-9
    bound = one_tree_bound(costs)
    assert 0.8 * best <= bound <= best + 1e-9


def test_graph_costs_go_around_a_wall():
    occupancy = np.zeros((9, 9, 1), dtype=bool)
    occupancy[4, 0:8, 0] = True  # a wall with a gap at y index 8
    grid = OccupancyGrid(occupancy, 1.0)
    points = grid.index_to_world(np.array([[0, 0, 0], [8, 0, 0]]))
    costs, lower = path_costs(grid, points, radius=30.0)
    # Around the wall: diagonal steps to (3, 7), then (3, 7) -> (4, 8) -> (5, 7) is blocked by the box rule;
    # the shortest box-legal route: 7 steps up with 3 diagonal, through (3, 8), (4, 8), (5, 8), and down again.
    expected = 2 * (5 + 3 * np.sqrt(2)) + 2.0
    assert costs[0, 1] == pytest.approx(expected)
    assert costs[1, 0] == costs[0, 1] and costs[0, 0] == 0
    np.testing.assert_array_equal(lower, costs)  # within the search radius both are the graph cost
    far, bound = path_costs(grid, points, radius=5.0)
    assert far[0, 1] == pytest.approx(2 * 8.0 + 5.0) and bound[0, 1] == pytest.approx(8.0)
