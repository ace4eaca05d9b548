"""Shared test settings (Hypothesis runs derandomised so CI is reproducible, caches kept in the session's
temporary folder) and small shared datasets."""

import os
import tempfile

import pytest
from hypothesis import settings

from pierguard.heuristic import dataset as ds

settings.register_profile("pierguard", derandomize=True, deadline=None, max_examples=300, print_blob=True)
settings.load_profile("pierguard")

# The inflation cache of a test run is its own (and its child processes'), never the user's.
os.environ.setdefault("PIERGUARD_CACHE_DIR", tempfile.mkdtemp(prefix="pierguard-test-cache-"))


@pytest.fixture(scope="module")
def tiny_dataset(tmp_path_factory):
    """Build a 20-sample 16^3 dataset (16 train, 4 test on map 4) for a seed; returns its folder."""

    def build(seed: int):
        folder = tmp_path_factory.mktemp(f"data{seed}")
        ds.build(ds.DatasetSpec(samples=20, size=16, seed=seed, problems_per_map=2, maps_per_shard=5), folder, jobs=1)
        return folder

    return build


@pytest.fixture(scope="session")
def ray_local():
    """A local Ray instance with 2 CPUs for the session (as CI runs it); commands given ``--ray local`` use it."""
    ray = pytest.importorskip("ray", reason="the Ray tests need Ray: pip install -e '.[dev]'")
    passed = {k: v for k, v in os.environ.items() if k.startswith("PIERGUARD_") or k == "NUMBA_CACHE_DIR"}
    here = os.path.dirname(__file__)  # the tests' own helpers, importable by Ray's workers too
    passed["PYTHONPATH"] = os.pathsep.join(p for p in (here, os.environ.get("PYTHONPATH")) if p)
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False, configure_logging=False,
             runtime_env={"env_vars": passed})
    yield "local"
    ray.shutdown()
