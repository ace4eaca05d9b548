"""Tile datasets: tiles of large maps placed as the tiled heuristic places them, split by source map."""

import numpy as np
import pytest

from pierguard.heuristic import dataset as ds
from pierguard.heuristic import tile_data
from pierguard.heuristic.tiles import TILE, coarse_route, tile_blocked, tile_windows


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    spec = ds.DatasetSpec(samples=2 * tile_data.TILES_PER_SOURCE, size=TILE, seed=2, maps_per_shard=8,
                          families=("boxes_tiles",))
    folder = tmp_path_factory.mktemp("tiles")
    ds.build(spec, folder, jobs=1)
    return spec, folder


def test_each_sample_is_a_tile_of_its_source_entry_to_exit_with_an_a_star_label(built):
    spec, folder = built
    samples = list(ds.iter_samples(folder))
    assert len(samples) == spec.samples and spec.problems_per_map == 1
    for k, sample in enumerate(samples[:6]):
        blocked, routes = tile_data._source(spec.seed, tile_data.source_of(k), "boxes_tiles", spec.clearance)
        problem = tile_data.tile_problem("boxes_tiles", spec.seed, k, spec.clearance)
        lo = np.array(problem.grid.metadata["tile_lo"])
        assert np.array_equal(sample.blocked, tile_blocked(blocked, lo))  # the inflated source, outside blocked
        assert any(np.array_equal(lo, w[0]) for route in routes for w in tile_windows(route))  # a placed tile
        assert not sample.blocked[tuple(sample.start)] and not sample.blocked[tuple(sample.goal)]
        assert np.array_equal(sample.path[0], sample.start) and np.array_equal(sample.path[-1], sample.goal)
        assert not sample.blocked[tuple(sample.path.T)].any()
        steps = np.abs(np.diff(sample.path, axis=0)).max(axis=1)
        assert np.all(steps == 1)  # 26-connected grid steps
        assert sample.mask[tuple(sample.path.T)].all()


def test_tiles_of_one_source_share_a_split_and_family(built):
    spec, _ = built
    keys = {tile_data.source_of(k) for k in range(spec.samples)}
    assert keys == {0, 1}
    assert {ds.split_key(spec, k) for k in range(tile_data.TILES_PER_SOURCE)} == {0}


def test_tile_families_go_alone_at_the_tile_size():
    with pytest.raises(ds.DatasetError, match="go alone"):
        ds.DatasetSpec(samples=4, size=TILE, families=("boxes_tiles", "map1"))
    with pytest.raises(ds.DatasetError, match="go alone"):
        ds.DatasetSpec(samples=4, size=32, families=("boxes_tiles",))


def test_the_route_a_tile_sample_follows_is_the_coarse_route_of_the_tiled_inference():
    blocked, routes = tile_data._source(2, 0, "boxes_tiles", 0.5)
    for route in routes:
        assert np.all(route >= 0) and np.all(route < np.array(blocked.shape))
        again = coarse_route(blocked, np.floor(route[0]).astype(int), np.floor(route[-1]).astype(int))
        assert np.array_equal(again, route)
