import numpy as np
import pytest

from pierguard.errors import InvalidProblemError, PierGuardError
from pierguard.problems.generate import sample_problems
from pierguard.problems.problem import Problem
from pierguard.world import scenes
from pierguard.world.grid import OccupancyGrid


@pytest.fixture
def room():
    occ = np.zeros((10, 10, 10), bool)
    occ[5, 5, 5] = True
    return OccupancyGrid(occ, 0.5)


def test_points_within_the_clearance_of_the_maps_side_are_refused_and_on_it_too(room):
    problem = Problem(room, (0.01, 0.01, 0.01), (4.99, 4.99, 4.99), clearance=0.0)
    assert problem.validate() is problem and problem.checker.point_free(problem.start)
    with pytest.raises(InvalidProblemError, match="goal .* lies on the map's edge") as caught:
        Problem(room, (0.01, 0.01, 0.01), (5.0, 4.99, 4.99), clearance=0.0).validate()
    assert caught.value.endpoint == "goal"
    with pytest.raises(InvalidProblemError, match=r"start \(0.400, 1.000, 1.000\) m lies within the 0.5 m clearance of "
                                                  "an obstacle or of the map's side"):
        Problem(room, (0.4, 1.0, 1.0), (4.0, 4.0, 4.0), clearance=0.5).validate()
    assert Problem(room, (0.51, 1.0, 1.0), (4.0, 4.0, 4.0), clearance=0.5).validate()


def test_valid_problem(room):
    problem = Problem(room, (0.75, 0.75, 0.75), (4.25, 4.25, 4.25), clearance=0.5).validate()
    assert problem.straight_line_distance == pytest.approx(np.sqrt(3) * 3.5)


@pytest.mark.parametrize(
    "start, message",
    [
        ((np.nan, 1, 1), "non-finite"),
        ((np.inf, 1, 1), "non-finite"),
        ((-0.1, 1, 1), "outside"),
        ((1, 1, 5.01), "outside"),
        ((2.75, 2.75, 2.75), "inside an obstacle"),
        ((2.25, 2.75, 2.75), "clearance"),
        ((2.75, 2.75, 2.25), "clearance"),
    ],
)
def test_invalid_start(room, start, message):
    with pytest.raises(InvalidProblemError, match=f"start.*{message}|{message}"):
        Problem(room, start, (4.25, 4.25, 4.25), clearance=0.5).validate()


def test_invalid_goal_is_named(room):
    with pytest.raises(InvalidProblemError, match="^goal"):
        Problem(room, (0.75, 0.75, 0.75), (2.75, 2.75, 2.75)).validate()


def test_wrong_number_of_coordinates(room):
    with pytest.raises(InvalidProblemError, match="three coordinates"):
        Problem(room, (1, 1), (2, 2, 2))


def test_with_endpoints_shares_the_inflated_grid(room):
    base = Problem(room, (0.75, 0.75, 0.75), (4.25, 4.25, 4.25))
    other = base.with_endpoints((1.25, 0.75, 0.75), (3.75, 4.25, 4.25), name="b")
    assert other.checker is base.checker and other.name == "b"


def test_sampled_problems_are_deterministic_and_valid():
    grid = scenes.map2(0, shape=(48, 48, 24))
    first = sample_problems(grid, 4, rng=11, clearance=0.5)
    second = sample_problems(grid, 4, rng=11, clearance=0.5)
    diagonal = np.linalg.norm(grid.bounds[1] - grid.bounds[0])
    for a, b in zip(first, second):
        assert np.array_equal(a.start, b.start) and np.array_equal(a.goal, b.goal)
        a.validate()
        assert a.straight_line_distance >= 0.5 * diagonal
    assert [p.name for p in first] == ["map2-0", "map2-1", "map2-2", "map2-3"]


@pytest.mark.parametrize("make", [lambda: scenes.map1(1), lambda: scenes.map2(1), lambda: scenes.random_map(1, size=32, density=0.3)])
def test_hard_problems_are_blocked_and_detour(make):
    grid = make()
    for problem in sample_problems(grid, 3, rng=0, hard=True):
        meta = problem.metadata
        assert meta["line_blocked"] is True
        assert not problem.checker.segment_free(problem.start, problem.goal)
        assert meta["shortcut_cost"] >= 1.02 * meta["straight_line"]
        assert meta["astar_cost"] >= meta["shortcut_cost"] - 1e-9


def test_no_room_for_a_problem_is_an_error():
    grid = OccupancyGrid(np.ones((4, 4, 4), bool))
    with pytest.raises(PierGuardError, match="too little free space"):
        sample_problems(grid, 1, rng=0)


def test_an_edge_margin_keeps_end_points_inside_the_mapped_box():
    grid = OccupancyGrid(np.zeros((8, 8, 8), bool), 0.5)
    lo, hi = grid.bounds
    near_edge = 0
    for seed in range(20):
        plain = sample_problems(grid, 1, rng=seed, clearance=0.0, min_separation=0.3)[0]
        near_edge += any(np.any(p < lo + 0.5) or np.any(p > hi - 0.5) for p in (plain.start, plain.goal))
        kept = sample_problems(grid, 1, rng=seed, clearance=0.0, min_separation=0.3, edge_margin=0.5)[0]
        for point in (kept.start, kept.goal):
            assert np.all(point >= lo + 0.5) and np.all(point <= hi - 0.5)
    assert near_edge > 0  # without the margin, the edge layer is drawn


def _harbour():
    """A thin basin in a wide box of land: an L of water under 1 % of the box, nowhere half its diagonal long."""
    occ = np.ones((300, 300, 6), bool)
    occ[20:140, 10:14, 1:5] = False  # the quay channel along x
    occ[136:140, 10:130, 1:5] = False  # and the basin's arm along y
    occ[260:264, 250:254, 1:5] = False  # a pool not joined to the rest
    return OccupancyGrid(occ, 1.0, metadata={"name": "harbour"})


def test_problems_on_water_thin_in_its_box_come_from_its_largest_body_and_its_own_extent():
    grid = _harbour()
    problems = sample_problems(grid, 3, rng=4, clearance=0.5, max_tries=50)
    water = np.zeros(grid.shape, bool)
    water[21:139, 11:13, 2:4] = True  # the channel's voxels clear of the 0.5 m band
    water[137:139, 11:129, 2:4] = True
    extent = np.linalg.norm([118.0, 118.0, 2.0])  # the largest body's box, voxels of 1 m
    for problem in problems:
        for point in (problem.start, problem.goal):
            assert water[tuple(grid.voxel_of(point))]  # never the separate pool, never land
        assert problem.metadata["separation_m"] == pytest.approx(0.5 * extent)
        assert problem.straight_line_distance >= 0.5 * extent
        assert problem.grid_path().cost >= problem.straight_line_distance
    again = sample_problems(grid, 3, rng=4, clearance=0.5, max_tries=50)
    assert all(np.array_equal(a.start, b.start) and np.array_equal(a.goal, b.goal) for a, b in zip(problems, again))


def test_mask_cells_index_like_the_list_of_the_masks_voxels():
    from pierguard.problems.cells import MaskCells

    rng = np.random.default_rng(8)
    for shape, density in (((7, 5, 9), 0.3), ((1, 1, 4), 1.0), ((6, 6, 6), 0.02)):
        mask = rng.random(shape) < density
        listed, cells = np.flatnonzero(mask), MaskCells(mask)
        assert len(cells) == len(listed)
        index = rng.integers(len(listed), size=50) if len(listed) else np.zeros(0, int)
        assert np.array_equal(cells[index], listed[index]) and np.array_equal(cells[np.arange(len(listed))], listed)
    with pytest.raises(IndexError):
        MaskCells(np.zeros((2, 2, 2), bool))[[0]]
