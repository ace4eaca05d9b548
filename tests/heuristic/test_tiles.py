"""The native-resolution heuristic: coarse route, tiles along it, a sparse region equal to its dense definition."""

import numpy as np
import pytest

from pierguard.heuristic import tiles
from pierguard.heuristic.runtime import shipped_model
from pierguard.planners.api import plan
from pierguard.planners.result import Budget
from pierguard.problems.generate import sample_problems
from pierguard.problems.problem import Problem
from pierguard.sampling.samplers import RegionSampler
from pierguard.world.grid import OccupancyGrid
from pierguard.world.sparse import SparseVolume


def _corridor_map(shape=(150, 40, 30), seed=0):
    """Walls across x with one door each, at random heights and sides: the route must zig-zag."""
    rng = np.random.default_rng(seed)
    occupancy = np.zeros(shape, bool)
    for x in range(20, shape[0] - 10, 25):
        occupancy[x:x + 2] = True
        y, z = int(rng.integers(3, shape[1] - 9)), int(rng.integers(3, shape[2] - 9))
        occupancy[x:x + 2, y:y + 6, z:z + 6] = False
    return OccupancyGrid(occupancy, 0.5)


def test_coarse_cells_are_blocked_exactly_when_all_their_voxels_are():
    rng = np.random.default_rng(3)
    for shape, cell in (((19, 8, 13), 4), ((16, 16, 16), 8), ((5, 9, 3), 2)):
        blocked = rng.random(shape) < 0.9
        padded = np.ones(tuple(-(-n // cell) * cell for n in shape), bool)
        padded[: shape[0], : shape[1], : shape[2]] = blocked
        c = [n // cell for n in padded.shape]
        expected = padded.reshape(c[0], cell, c[1], cell, c[2], cell).all(axis=(1, 3, 5))
        assert np.array_equal(tiles._coarse_blocked(blocked, cell), expected)


def test_tiles_hold_every_route_point_and_overlap_along_the_route():
    grid = _corridor_map()
    problem = Problem(grid, (1.5, 10.0, 7.0), (73.0, 10.0, 7.0), 0.5).validate()
    blocked = problem.checker.blocked
    start, goal = grid.voxel_of(problem.start), grid.voxel_of(problem.goal)
    route = tiles.coarse_route(blocked, start, goal)
    assert np.array_equal(route[0], start + 0.5) and np.array_equal(route[-1], goal + 0.5)
    windows = tiles.tile_windows(route)
    for point in route:
        assert any(np.all(point >= lo) and np.all(point < lo + tiles.TILE) for lo, _, _ in windows)
    for (lo, entry, exit_), (next_lo, next_entry, _) in zip(windows, windows[1:]):
        assert np.array_equal(lo + exit_, next_lo + next_entry)  # a tile leaves where the next one begins
    for lo, entry, exit_ in windows:
        assert np.all((entry >= 0) & (entry < tiles.TILE)) and np.all((exit_ >= 0) & (exit_ < tiles.TILE))
    assert len(windows) < len(route)


def test_tiled_region_equals_its_dense_definition_with_a_stand_in_network():
    grid = _corridor_map()
    problem = Problem(grid, (1.5, 10.0, 7.0), (73.0, 10.0, 7.0), 0.5).validate()
    blocked = problem.checker.blocked
    start, goal = grid.voxel_of(problem.start), grid.voxel_of(problem.goal)

    def run(e1, e2):  # a stand-in: probability 0.8 in free network voxels, 0.2 in blocked ones
        return np.where(e2 > 0, 0.2, 0.8).astype(np.float32)

    volume = tiles.tiled_volume(run, 32, blocked, start, goal, threshold=0.5)
    windows = tiles.tile_windows(tiles.coarse_route(blocked, start, goal))
    expected = np.zeros(grid.shape, np.float32)
    for lo, _, _ in windows:  # brute force: each tile's voxels whose 2 x 2 x 2 pooled block is wholly free
        for i, j, k in np.ndindex(32, 32, 32):
            block = [lo + 2 * np.array([i, j, k]) + np.array(d) for d in np.ndindex(2, 2, 2)]
            inside = [b for b in block if np.all(b >= 0) and np.all(b < grid.shape)]
            if len(inside) == 8 and not any(blocked[tuple(b)] for b in inside):
                for b in inside:
                    expected[tuple(b)] = 0.8
    expected[tuple(start)] = max(expected[tuple(start)], 0.5)
    expected[tuple(goal)] = max(expected[tuple(goal)], 0.5)
    assert isinstance(volume, SparseVolume) and volume.tiles == len(windows)
    assert np.array_equal(np.asarray(volume), expected)
    assert np.all(np.diff(volume.flat) > 0)


def test_a_map_within_one_tile_is_read_whole_as_before():
    grid = _corridor_map(shape=(60, 40, 30))
    problem = sample_problems(grid, 1, 2)[0]
    model = shipped_model()
    assert np.array_equal(model.heuristic(problem), model.whole_map(problem))


def test_region_sampler_draws_the_same_from_a_sparse_volume_as_from_its_dense_copy():
    grid = _corridor_map()
    problem = Problem(grid, (1.5, 10.0, 7.0), (73.0, 10.0, 7.0), 0.5).validate()
    volume = shipped_model().heuristic(problem)
    assert isinstance(volume, SparseVolume) and volume.tiles > 1
    sparse, dense = RegionSampler(problem, volume), RegionSampler(problem, np.asarray(volume))
    assert np.array_equal(sparse.cells, dense.cells) and np.allclose(sparse.weights, dense.weights)
    assert np.array_equal(sparse.sample(5, 200), dense.sample(5, 200))


def test_pierguard_plans_a_long_map_with_its_tiled_region():
    grid = _corridor_map()
    problem = Problem(grid, (1.5, 10.0, 7.0), (73.0, 10.0, 7.0), 0.5).validate()
    volume = shipped_model().heuristic(problem)
    result = plan(problem, "pierguard", budget=Budget(max_iterations=20000), rng=0, heuristic=volume)
    assert result.solved and problem.checker.path_free(result.path)
    assert result.cost >= problem.grid_path().cost * 0.9 and result.cost >= problem.straight_line_distance


def test_a_tile_size_that_is_not_a_multiple_of_the_network_is_refused():
    with pytest.raises(ValueError, match="multiple"):
        tiles.tiled_volume(lambda a, b: a, 32, np.zeros((70, 8, 8), bool), np.zeros(3, int), np.array([60, 4, 4]), 0.5,
                           tile=48)
