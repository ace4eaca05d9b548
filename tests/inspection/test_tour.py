"""Tour order against exhaustive search on eight points; bounds and graph costs against hand results."""

import itertools

import numpy as np
import pytest

from pierguard.collision.safemap import SafeMap
from pierguard.inspection.tour import (
    DETOUR_PENALTY,
    GAP_ROWS,
    LARGE_TOUR,
    _prim,
    lkh,
    nearest_neighbour,
    one_tree_bound,
    order_passes,
    pass_bound,
    tour_length,
    transfer_costs,
    two_opt,
)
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
    assert tour_length(costs, order) == pytest.approx(best, abs=0.04)  # LKH runs on centimetres
    greedy = tour_length(costs, nearest_neighbour(costs))
    improved = tour_length(costs, two_opt(costs, nearest_neighbour(costs)))
    assert best - 1e-9 <= improved <= greedy + 1e-9
    bound = one_tree_bound(costs)
    assert 0.8 * best <= bound <= best + 1e-9


def wall_world():
    """A 12 x 10 m slab of water at 1 m voxels, 3 m tall (the clearance bands the map's floor and top), a wall
    across x = 6 m with a gap at its far end."""
    occupancy = np.zeros((12, 10, 3), dtype=bool)
    occupancy[6, 0:7, :] = True
    return SafeMap(OccupancyGrid(occupancy, 1.0), 0.4)


def test_transfer_costs_are_straight_where_free_and_around_the_wall_where_not():
    safe = wall_world()
    points = np.array([[2.5, 2.5, 1.5], [9.5, 2.5, 1.5], [2.5, 5.5, 1.5]])
    costs = transfer_costs(safe, points)
    assert costs[0, 2] == costs[2, 0] == pytest.approx(3.0)  # a free straight line costs its length
    # Blocked: the shortcut A* path round the wall's free end. The inflation leaves only the row of cubes y = 8..9
    # free from x = 5 to 8, so any path is at least as long as the one through (5, 8) and (8, 8).
    corners = np.array([[5.0, 8.0, 1.5], [8.0, 8.0, 1.5]])
    detour = float(np.sum(np.linalg.norm(np.diff(np.vstack([points[0], corners, points[1]]), axis=0), axis=1)))
    assert detour - 1e-9 <= costs[0, 1] <= 1.15 * detour
    assert costs[1, 0] == costs[0, 1] and np.all(np.diag(costs) == 0)
    far = transfer_costs(safe, points, neighbours=0)  # no search: the ordering penalty
    assert far[0, 1] == pytest.approx(2 * 7.0 + DETOUR_PENALTY)


def brute_force_passes(costs, pairs):
    """The shortest closed tour from node 0 that flies each pair's two nodes one after the other."""
    n = len(costs)
    best = np.inf
    for perm in itertools.permutations(range(1, n)):
        order = [0, *perm]
        position = {v: k for k, v in enumerate(order)}
        if all(abs(position[i] - position[j]) in (1, n - 1) for i, j in pairs):
            best = min(best, tour_length(costs, order))
    return best


@pytest.mark.parametrize("seed", range(4))
def test_passes_are_flown_whole_on_an_optimal_tour_and_the_bound_lies_below(seed):
    rng = np.random.default_rng(seed)
    launch = rng.uniform(0, 10, (1, 3))
    passes = [np.array([a, a + rng.normal(0, 2, 3)]) for a in rng.uniform(0, 10, (3, 3))]
    stills = [rng.uniform(0, 10, (1, 3))]
    points = np.vstack([launch, *passes, *stills])
    pairs = [(1, 2), (3, 4), (5, 6)]
    costs = np.linalg.norm(points[:, None] - points[None], axis=2)
    order = order_passes(costs, pairs)
    assert order[0] == 0 and sorted(order) == list(range(len(points)))
    best = brute_force_passes(costs, pairs)
    assert tour_length(costs, order) == pytest.approx(best, abs=0.05)  # LKH runs on centimetres
    lengths = np.array([0.0] + [np.linalg.norm(p[1] - p[0]) for p in passes] + [0.0])
    bound = pass_bound([launch, *passes, *stills], lengths)
    assert 0.7 * best <= bound <= best + 1e-9


def test_a_large_tour_runs_with_capped_lkh_and_stays_near_the_lattice_optimum():
    """1,088 points on a 34 x 32 lattice of 1 m: a closed tour of unit steps exists, so the optimum is 1,088 m."""
    assert 34 * 32 > LARGE_TOUR
    i, j = np.meshgrid(np.arange(34.0), np.arange(32.0), indexing="ij")
    points = np.column_stack([i.ravel(), j.ravel(), np.zeros(i.size)])
    costs = np.linalg.norm(points[:, None] - points[None], axis=2)
    order = lkh(costs, start=5)
    assert order[0] == 5 and sorted(order) == list(range(len(points)))
    assert len(points) - 1e-9 <= tour_length(costs, order) <= 1.02 * len(points)


def test_the_bound_of_many_passes_equals_the_pairwise_loop_and_prim_equals_scipy():
    from scipy.sparse.csgraph import minimum_spanning_tree

    rng = np.random.default_rng(4)
    m = GAP_ROWS + 45  # more than one block of rows
    ends = [rng.uniform(0, 40, (1 if k % 3 == 0 else 2, 3)) for k in range(m)]
    lengths = rng.uniform(0, 5, m)
    gaps = np.zeros((m, m))
    for i in range(m):
        for j in range(m):
            if i != j:
                gaps[i, j] = min(np.linalg.norm(a - b) for a in ends[i] for b in ends[j])
    assert pass_bound(ends, lengths) == pytest.approx(lengths.sum() + one_tree_bound(gaps), rel=1e-12)
    weights = gaps + 1.0  # no zero weights off the diagonal (scipy reads zero as no edge)
    np.fill_diagonal(weights, 0.0)
    total, degree = _prim(weights)
    tree = minimum_spanning_tree(weights).toarray()
    assert total == pytest.approx(tree.sum(), rel=1e-12)
    assert degree.sum() == 2 * (m - 1)
    np.testing.assert_array_equal(degree, np.count_nonzero(tree + tree.T, axis=1))
