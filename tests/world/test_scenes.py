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
    small = {"shape": (16, 16, 8), "size": 16, "density": 0.2}
    a, b = scene.make(3, **small), scene.make(3, **small)
    assert np.array_equal(a.occupancy, b.occupancy) and 0 < a.occupied_fraction < 1
    assert a.shape == scenes.scene_shape(name, small["shape"], small["size"])
    assert scene.description and set(scene.options) <= {"shape", "resolution", "size", "density", "hollow_base", "seagrass"}
