"""The inflation cache: a second inflation of the same map comes from disk, identical; nothing else is trusted."""

import numpy as np
import pytest

from pierguard.collision.safemap import SafeMap
from pierguard.world import inflation_cache as cache
from pierguard.world.grid import OccupancyGrid


@pytest.fixture
def folder(tmp_path, monkeypatch):
    monkeypatch.setenv(cache.DIR_ENV, str(tmp_path))
    monkeypatch.setattr(cache, "MIN_VOXELS", 0)
    return tmp_path / "inflated"


def _map(seed=0, shape=(30, 20, 12), resolution=0.25):
    occupancy = np.random.default_rng(seed).random(shape) < 0.01
    return OccupancyGrid(occupancy, resolution, (1.0, 2.0, -3.0), {"name": f"m{seed}"})


def test_second_inflation_is_read_from_the_cache_and_equals_a_fresh_one(folder):
    grid = _map()
    first = SafeMap(grid, 0.6)
    assert first.cache_lookup.occupancy is None and first.cache_lookup.path.is_file()
    second = SafeMap(grid, 0.6)
    assert second.cache_lookup.occupancy is not None and second.cache_lookup.problem is None
    assert np.array_equal(second.blocked, grid.inflate(0.6).occupancy)
    assert second.inflated.metadata["inflation_radius"] == 0.6
    assert np.array_equal(second.inflated.origin, grid.origin) and second.inflated.resolution == grid.resolution
    assert len(list(folder.glob("*.npz"))) == 1


def test_a_changed_map_or_another_clearance_gets_its_own_entry(folder):
    grid = _map()
    SafeMap(grid, 0.6)
    changed = grid.occupancy.copy()
    changed[15, 10, 6] = not changed[15, 10, 6]
    other = OccupancyGrid(changed, grid.resolution, grid.origin)
    assert SafeMap(other, 0.6).cache_lookup.occupancy is None  # not the first map's entry
    assert SafeMap(grid, 0.5).cache_lookup.occupancy is None
    assert len(list(folder.glob("*.npz"))) == 3


@pytest.mark.parametrize("damage", ["foreign", "flipped", "truncated"])
def test_an_entry_that_does_not_match_its_map_is_reported_and_rebuilt(folder, damage):
    grid, donor = _map(0), _map(1)
    path = SafeMap(grid, 0.6).cache_lookup.path
    if damage == "foreign":  # another map's entry under this map's name
        path.write_bytes(SafeMap(donor, 0.6).cache_lookup.path.read_bytes())
    elif damage == "flipped":  # one inflated voxel changed, the digest left as it was
        with np.load(path, allow_pickle=False) as entry:
            fields = {key: entry[key] for key in entry.files}
        fields["packed"] = fields["packed"].copy()
        fields["packed"][7] ^= 0b1000
        np.savez(path, **fields)
    else:
        path.write_bytes(path.read_bytes()[:100])
    again = SafeMap(grid, 0.6)
    assert again.cache_lookup.occupancy is None and again.cache_lookup.problem
    assert np.array_equal(again.blocked, grid.inflate(0.6).occupancy)
    assert SafeMap(grid, 0.6).cache_lookup.occupancy is not None  # rebuilt, then trusted


def test_the_cache_stays_under_its_size_cap_removing_the_oldest(folder, monkeypatch):
    grids = [_map(seed) for seed in range(4)]
    SafeMap(grids[0], 0.6)
    size = next(folder.glob("*.npz")).stat().st_size
    monkeypatch.setenv(cache.SIZE_ENV, str(2.5 * size / 1e6))
    for grid in grids[1:]:
        SafeMap(grid, 0.6)
    kept = {p.name.split("-")[0] for p in folder.glob("*.npz")}
    assert kept == {grids[2].fingerprint(), grids[3].fingerprint()}


def test_off_and_small_maps_write_nothing(tmp_path, monkeypatch):
    monkeypatch.setenv(cache.DIR_ENV, "off")
    assert SafeMap(_map(), 0.6).cache_lookup.path is None
    monkeypatch.setenv(cache.DIR_ENV, str(tmp_path))
    assert SafeMap(_map(), 0.6).cache_lookup.path is None  # under MIN_VOXELS
    assert not any(tmp_path.rglob("*.npz"))
