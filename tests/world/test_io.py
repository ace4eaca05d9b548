import json
import zipfile

import numpy as np
import pytest

from pierguard.errors import MapFormatError
from pierguard.fileio import atomic_write
from pierguard.world.grid import OccupancyGrid
from pierguard.world.io import load_map, save_grid


@pytest.fixture
def grid():
    rng = np.random.default_rng(3)
    return OccupancyGrid(rng.random((7, 5, 3)) < 0.3, 0.25, (10.0, -4.0, -3.5), {"name": "t", "seed": 3})


def test_round_trip_is_exact(tmp_path, grid):
    path = save_grid(grid, tmp_path / "m.npz")
    back = load_map(path)
    assert np.array_equal(back.occupancy, grid.occupancy)
    assert back.resolution == 0.25 and back.origin.tolist() == [10.0, -4.0, -3.5]
    assert back.metadata == {"name": "t", "seed": 3}


def test_saved_file_holds_no_object_arrays(tmp_path, grid):
    path = save_grid(grid, tmp_path / "m.npz")
    with np.load(path, allow_pickle=False) as archive:
        assert sorted(archive.files) == ["meta_json", "occupancy_bits", "shape"]
        assert all(archive[key].dtype != object for key in archive.files)


def _write_npz(path, **arrays):
    np.savez(path, **arrays)
    return path


def _meta(**extra):
    meta = {"format": "pierguard-grid", "version": 1, "resolution": 1.0, "origin": [0, 0, 0], **extra}
    return np.frombuffer(json.dumps(meta).encode(), np.uint8)


@pytest.mark.parametrize("name, message", [("absent.npz", "map file not found"), ("m.txt", "unknown map type .txt"),
                                           ("scan.stl", "import a scan with 'pierguard import' first")])
def test_refused_paths(tmp_path, name, message):
    with pytest.raises(MapFormatError, match=message):
        load_map(tmp_path / name)


def test_truncated_file(tmp_path, grid):
    path = save_grid(grid, tmp_path / "m.npz")
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    with pytest.raises(MapFormatError, match="truncated"):
        load_map(path)


def test_pickled_arrays_are_refused(tmp_path):
    path = _write_npz(tmp_path / "p.npz", occupancy_bits=np.array([{"a": 1}], dtype=object), shape=np.array([1, 1, 1]), meta_json=_meta())
    with pytest.raises(MapFormatError, match="pickle"):
        load_map(path)


@pytest.mark.parametrize(
    "arrays, message",
    [
        (dict(occupancy_bits=np.zeros(1, np.float32), shape=np.array([2, 2, 2]), meta_json=_meta()), "uint8"),
        (dict(occupancy_bits=np.zeros(2, np.uint8), shape=np.array([2, 2, 2]), meta_json=_meta()), "needs 1"),
        (dict(occupancy_bits=np.zeros(1, np.uint8), shape=np.array([2, 2]), meta_json=_meta()), "three positive"),
        (dict(occupancy_bits=np.zeros(1, np.uint8), shape=np.array([2.0, 2.0, 2.0]), meta_json=_meta()), "three positive"),
        (dict(occupancy_bits=np.zeros(1, np.uint8), shape=np.array([2, 2, 2])), "missing meta_json"),
        (dict(occupancy_bits=np.zeros(1, np.uint8), shape=np.array([2, 2, 2]), meta_json=_meta(version=9)), "version"),
        (dict(occupancy_bits=np.zeros(1, np.uint8), shape=np.array([2, 2, 2]), meta_json=_meta(format="x")), "format"),
        (dict(occupancy_bits=np.zeros(1, np.uint8), shape=np.array([2, 2, 2]), meta_json=_meta(resolution=-1)), "resolution"),
        (dict(occupancy_bits=np.zeros(1, np.uint8), shape=np.array([2, 2, 2]), meta_json=np.frombuffer(b"{", np.uint8)), "metadata"),
    ],
)
def test_malformed_content(tmp_path, arrays, message):
    path = _write_npz(tmp_path / "bad.npz", **arrays)
    with pytest.raises(MapFormatError, match=message):
        load_map(path)


def test_not_a_zip(tmp_path):
    path = tmp_path / "text.npz"
    path.write_text("hello")
    with pytest.raises(MapFormatError, match="not an .npz"):
        load_map(path)


def test_failed_write_keeps_the_old_file(tmp_path, grid):
    path = save_grid(grid, tmp_path / "m.npz")
    before = path.read_bytes()

    def explode(handle):
        handle.write(b"partial")
        raise RuntimeError("disk full")

    with pytest.raises(RuntimeError):
        atomic_write(path, explode)
    assert path.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == ["m.npz"]
    assert zipfile.is_zipfile(path)
