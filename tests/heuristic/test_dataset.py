import json

import numpy as np
import pytest

from pierguard.heuristic import dataset as ds

SPEC = ds.DatasetSpec(samples=22, size=16, seed=5, problems_per_map=2, maps_per_shard=3)


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    folder = tmp_path_factory.mktemp("data")
    ds.build(SPEC, folder, jobs=1)
    return folder


def _bytes(folder):
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())}


def test_manifest_counts_and_split(built):
    manifest = ds.verify(built)
    assert manifest["samples"] == 22 and manifest["maps"] == 11 and len(manifest["shards"]) == 4
    samples = list(ds.iter_samples(built))
    assert len(samples) == 22
    test_maps = {s.map_index for s in samples if s.map_index % ds.TEST_EVERY == ds.TEST_EVERY - 1}
    assert test_maps == {4, 9}
    assert manifest["test"] == 4 and manifest["train"] == 18
    assert {s.map_index for s in ds.iter_samples(built, "test")} == test_maps
    assert not test_maps & {s.map_index for s in ds.iter_samples(built, "train")}


def test_labels_cover_the_path_in_free_space(built):
    for sample in ds.iter_samples(built):
        assert (sample.path[0] == sample.start).all() and (sample.path[-1] == sample.goal).all()
        assert sample.mask[tuple(sample.path.T)].all()
        assert not (sample.mask & sample.blocked).any()
        steps = np.abs(np.diff(sample.path, axis=0))
        assert steps.max() == 1 and (steps.sum(axis=1) > 0).all()


def test_resumed_build_is_byte_identical(built, tmp_path):
    ds.build(SPEC, tmp_path, jobs=2)
    (tmp_path / SPEC.shard_name(1)).unlink()
    (tmp_path / SPEC.shard_name(3)).unlink()
    manifest = json.loads((tmp_path / ds.MANIFEST).read_text())
    ds.build(SPEC, tmp_path, jobs=1)
    assert _bytes(tmp_path) == _bytes(built)
    assert json.loads((tmp_path / ds.MANIFEST).read_text()) == manifest


def test_unfinished_build_is_refused_until_resumed(built, tmp_path):
    ds.build(SPEC, tmp_path, jobs=1)
    (tmp_path / SPEC.shard_name(2)).unlink()
    text = json.loads((tmp_path / ds.MANIFEST).read_text())
    text["complete"] = False
    (tmp_path / ds.MANIFEST).write_text(json.dumps(text))
    with pytest.raises(ds.DatasetError, match="did not finish"):
        ds.verify(tmp_path)


def test_verify_finds_corruption(built, tmp_path):
    ds.build(SPEC, tmp_path, jobs=1)
    shard = tmp_path / SPEC.shard_name(0)
    data = bytearray(shard.read_bytes())
    data[len(data) // 2] ^= 0xFF
    shard.write_bytes(bytes(data))
    with pytest.raises(ds.DatasetError, match="checksum mismatch"):
        ds.verify(tmp_path)


def test_other_spec_in_the_same_folder_is_refused(built):
    with pytest.raises(ds.DatasetError, match="another spec"):
        ds.build(ds.DatasetSpec(samples=22, size=16, seed=6, problems_per_map=2, maps_per_shard=3), built)


@pytest.mark.parametrize("kwargs", [{"samples": 0}, {"samples": 4, "size": 4}, {"samples": 4, "seed": -1},
                                    {"samples": 4, "families": ("map1", "harbour")}, {"samples": 4, "families": ()},
                                    {"samples": 4, "families": ("map1", "map1")}])
def test_bad_specs(kwargs):
    with pytest.raises(ds.DatasetError):
        ds.DatasetSpec(**kwargs)


def test_build_killed_midway_resumes_byte_identical(built, tmp_path):
    import signal
    import subprocess
    import sys
    import time

    script = (f"from pierguard.heuristic import dataset as ds; "
              f"ds.build(ds.DatasetSpec(**{SPEC.__dict__!r}), {str(tmp_path)!r}, jobs=1)")
    child = subprocess.Popen([sys.executable, "-c", script])
    deadline = time.monotonic() + 60
    while not list(tmp_path.glob("shard-*.npz")) and time.monotonic() < deadline:
        time.sleep(0.01)
    child.send_signal(signal.SIGKILL)
    child.wait()
    assert not json.loads((tmp_path / ds.MANIFEST).read_text())["complete"]
    ds.build(SPEC, tmp_path, jobs=1)
    assert _bytes(tmp_path) == _bytes(built)


def test_chosen_families_are_drawn_recorded_and_verified(tmp_path):
    spec = ds.DatasetSpec(samples=24, size=32, seed=2, problems_per_map=2, maps_per_shard=4,
                          families=("sheet_wall", "pile_bents", "map1"))
    manifest = ds.build(spec, tmp_path, jobs=1)
    assert manifest["spec"]["families"] == ["sheet_wall", "pile_bents", "map1"]
    assert ds.verify(tmp_path)["samples"] == 24
    samples = list(ds.iter_samples(tmp_path))
    expected = [spec.families[ds.make_map(spec, k)[0]] for k in range(spec.maps)]
    assert [s.family for s in samples] == [f for f in expected for _ in range(2)]
    assert {"sheet_wall", "pile_bents"} <= {s.family for s in samples}


def test_the_default_families_leave_old_manifests_unchanged(built):
    held = json.loads((built / ds.MANIFEST).read_text())
    assert "families" not in held["spec"] and ds.verify(built)["samples"] == 22
    assert "label_path" not in held["spec"]


def test_any_angle_labels_dilate_the_lazy_theta_path(tmp_path):
    from pierguard.heuristic.labels import path_mask
    from pierguard.search.theta import lazy_theta

    spec = ds.DatasetSpec(samples=8, size=16, seed=5, problems_per_map=2, maps_per_shard=2, label_path="any_angle")
    manifest = ds.build(spec, tmp_path, jobs=1)
    assert manifest["spec"]["label_path"] == "any_angle" and ds.verify(tmp_path)["samples"] == 8
    for sample in ds.iter_samples(tmp_path):
        found = lazy_theta(sample.blocked, sample.start, sample.goal)
        assert np.array_equal(sample.path, found.voxels(sample.blocked))
        assert np.array_equal(sample.mask, path_mask(sample.blocked.shape, sample.path, spec.dilation, sample.blocked))
    with pytest.raises(ds.DatasetError, match="label-path"):
        ds.DatasetSpec(samples=8, label_path="theta")
