import numpy as np
import pytest

from pierguard.world import scenes


@pytest.mark.parametrize("make", [scenes.map1, scenes.map2, lambda seed: scenes.random_map(seed, size=32, density=0.3)])
def test_same_seed_same_map_other_seed_other_map(make):
    a, b, c = make(3), make(3), make(4)
    assert np.array_equal(a.occupancy, b.occupancy)
    assert not np.array_equal(a.occupancy, c.occupancy)
    assert a.metadata["seed"] == 3


def test_map1_has_a_seabed_and_cylinders_within_the_paper_sizes():
    grid = scenes.map1(0)
    assert grid.shape == (64, 64, 64) and grid.resolution == 0.5
    assert grid.occupancy[:, :, 0].all()
    unit_v = 32.0 / 12
    top = int(np.searchsorted((np.arange(64) + 0.5) * 0.5, 7.5 * unit_v + max(0.5 * unit_v, 0.5), "right"))
    assert not grid.occupancy[:, :, top:].any()
    assert 0.04 < grid.occupied_fraction < 0.15


def test_map2_has_a_deck_over_piles_that_reach_it():
    grid = scenes.map2(1, shape=(64, 64, 24), hollow_base=False, seagrass=False)
    occ = grid.occupancy
    deck_k = int(10.5 / 0.5)
    assert occ[7:57, 7:57, deck_k:].all()
    assert not occ[:6, :, deck_k:].any()
    under = occ[7:57, 7:57, deck_k - 1]
    assert 0.02 < under.mean() < 0.3
    column = np.argwhere(under)[0]
    assert occ[column[0] + 7, column[1] + 7, :deck_k].all()


def test_map2_options_change_the_scene():
    plain = scenes.map2(2, shape=(48, 48, 24), hollow_base=False, seagrass=False)
    rich = scenes.map2(2, shape=(48, 48, 24))
    assert rich.occupied_fraction > plain.occupied_fraction


def test_scene_geometry_depends_on_extent_not_resolution():
    coarse = scenes.map2(5, shape=(32, 32, 16), resolution=1.0)
    fine = scenes.map2(5, shape=(64, 64, 32), resolution=0.5)
    pooled = fine.occupancy.reshape(32, 2, 32, 2, 16, 2).mean(axis=(1, 3, 5))
    agreement = np.mean((pooled >= 0.5) == coarse.occupancy)
    assert agreement > 0.95


@pytest.mark.parametrize("size, density", [(32, 0.1), (32, 0.3), (64, 0.1), (64, 0.3), (128, 0.1)])
def test_random_maps_reach_the_density(size, density):
    grid = scenes.random_map(0, size=size, density=density)
    longest = max(2, size // 8)
    assert grid.shape == (size,) * 3 and grid.resolution == 1.0
    assert density <= grid.occupied_fraction <= density + longest**3 / size**3


def test_demo_pier_is_the_named_built_in():
    demo = scenes.demo_pier()
    assert demo.shape == scenes.DEMO_SHAPE and demo.metadata["name"] == "demo_pier"
    assert np.array_equal(demo.occupancy, scenes.map2(scenes.DEMO_SEED, shape=scenes.DEMO_SHAPE).occupancy)


@pytest.mark.parametrize(
    "call",
    [
        lambda: scenes.map1(0, shape=(2, 64, 64)),
        lambda: scenes.map2(0, resolution=-1.0),
        lambda: scenes.random_map(0, size=2),
        lambda: scenes.random_map(0, density=0.9),
    ],
)
def test_bad_scene_parameters(call):
    with pytest.raises(ValueError):
        call()


@pytest.mark.parametrize("name", list(scenes.SCENES))
def test_every_registered_scene_is_seeded_and_sized_as_declared(name):
    scene = scenes.SCENES[name]
    small = {"shape": (16, 16, 8), "size": 16, "density": 0.2, "length": 20.0}
    a, b = scene.make(3, **small), scene.make(3, **small)
    assert np.array_equal(a.occupancy, b.occupancy) and 0 < a.occupied_fraction < 1
    assert a.shape == scenes.scene_shape(name, small["shape"], small["size"], length=small["length"])
    options = {"shape", "resolution", "size", "density", "hollow_base", "seagrass", "length"}  # what `generate` takes
    assert scene.description and set(scene.options) <= options


def test_a_rod_blocks_exactly_the_voxels_within_its_radius():
    canvas = scenes._Canvas((20, 18, 16), 0.5)
    p0, p1, radius = np.array([1.2, 2.0, 1.1]), np.array([8.3, 6.9, 6.4]), 0.8
    canvas.rod(p0, p1, radius)
    x, y, z = np.meshgrid(*canvas.centres, indexing="ij")
    centres = np.stack([x, y, z], axis=-1).reshape(-1, 3)
    t = np.clip((centres - p0) @ (p1 - p0) / ((p1 - p0) @ (p1 - p0)), 0, 1)
    near = np.linalg.norm(centres - (p0 + t[:, None] * (p1 - p0)), axis=1) <= radius
    assert np.array_equal(canvas.occupancy.reshape(-1), near) and near.sum() > 100


def test_sheet_wall_is_closed_but_for_its_openings():
    from pierguard.errors import NoPathError
    from pierguard.problems.problem import Problem

    grid = scenes.sheet_wall(2, shape=(64, 64, 24))
    wx = grid.metadata["wall_x"]
    column = int(wx / grid.resolution)
    wall = grid.occupancy[column]
    holes = np.zeros_like(wall)
    for cy, width, z0, height in grid.metadata["openings"]:
        j = (np.arange(64) + 0.5) * 0.5
        k = (np.arange(24) + 0.5) * 0.5
        holes |= (np.abs(j - cy) <= width / 2)[:, None] & ((k >= z0) & (k <= z0 + height))[None, :]
    assert len(grid.metadata["openings"]) == 3 and np.array_equal(~wall, holes)
    west, east = (wx - 6.0, 16.0, 3.0), (wx + 6.0, 16.0, 3.0)
    through = Problem(grid, west, east, clearance=0.5).grid_path()
    crossing = np.flatnonzero(np.diff(np.sign(through.path[:, 0] - wx)))[0]
    assert through.cost > 12.0 and any(
        abs(through.path[crossing, 1] - cy) <= width / 2 for cy, width, _, _ in grid.metadata["openings"])
    closed = scenes.sheet_wall(2, shape=(64, 64, 24), openings=0)
    assert closed.occupancy[int(closed.metadata["wall_x"] / 0.5)].all()
    with pytest.raises(NoPathError):
        Problem(closed, west, east, clearance=0.5).grid_path()


def test_pile_bents_are_braced_between_their_piles():
    grid = scenes.pile_bents(1, shape=(64, 64, 24))
    plain = scenes.map1(1, shape=(64, 64, 24))
    deck = int(scenes.DECK_UNDERSIDE_UNITS * 1.0 / 0.5)
    # mid-water between seabed and deck the bents' braces block more than map 1's clutter
    assert grid.occupancy[:, :, 4:deck - 2].mean() > plain.occupancy[:, :, 4:deck - 2].mean() * 0.25 + 0.02
    blocked_rows = grid.occupancy[:, :, 4:deck - 2].any(axis=(1, 2))
    assert blocked_rows.sum() >= 5


def test_fender_rows_leave_gaps_narrower_than_a_robot():
    for seed in (1, 2, 3):
        grid = scenes.fender_rows(seed, shape=(64, 64, 24))
        # the two staggered rows along the south edge (y 3.7 and 4.45 m), seen from the south at 4 m depth
        line = grid.occupancy[7:57, 7:14, 8].any(axis=1)
        gaps = np.diff(np.flatnonzero(np.concatenate([[True], line, [True]]))) - 1
        assert line.mean() >= 0.6 and gaps.max() <= 2  # no gap wider than 1 m: closed to a 0.5 m clearance


def test_a_jetty_is_a_real_size_pier_and_its_size_is_known_before_it_is_built():
    from pierguard.world.jetty import BENT_SPACING, MARGIN, jetty_shape

    grid = scenes.SCENES["jetty"].make(3, length=60.0, resolution=0.5)
    assert grid.shape == jetty_shape(60.0, 0.5) == scenes.scene_shape("jetty", length=60.0, resolution=0.5)
    assert grid.resolution == 0.5 and grid.metadata["generator"] == "jetty"
    structure = grid.metadata["structure"]
    bents = sorted({round(p["x"]) for p in structure["piles"] if p["size"] > 0.25})
    assert len(bents) == 12 and np.allclose(np.diff(bents), BENT_SPACING, atol=1)
    assert structure["deck"]["x0"] == MARGIN and structure["deck"]["x1"] == MARGIN + 60.0
    # The seabed slopes: more water under the seaward end than under the shore end.
    free = ~grid.occupancy
    shore, sea = free[2].sum(axis=1).mean(), free[-3].sum(axis=1).mean()
    assert sea > shore
    again = scenes.SCENES["jetty"].make(3, length=60.0, resolution=0.5)
    assert np.array_equal(again.occupancy, grid.occupancy)
