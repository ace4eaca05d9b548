"""Small datasets shared by the heuristic tests."""

import pytest

from pierguard.heuristic import dataset as ds


@pytest.fixture(scope="module")
def tiny_dataset(tmp_path_factory):
    """Build a 20-sample 16^3 dataset (16 train, 4 test on map 4) for a seed; returns its folder."""

    def build(seed: int):
        folder = tmp_path_factory.mktemp(f"data{seed}")
        ds.build(ds.DatasetSpec(samples=20, size=16, seed=seed, problems_per_map=2, maps_per_shard=5), folder, jobs=1)
        return folder

    return build
