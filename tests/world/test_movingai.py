import subprocess
import sys
import textwrap

import numpy as np
import pytest

from pierguard.errors import MapFormatError
from pierguard.world.grid import OccupancyGrid
from pierguard.world.movingai import read_3dmap, read_3dscen, write_3dmap


def test_read_3dmap_places_voxel_centres_at_half_metres(tmp_path):
    path = tmp_path / "tiny.3dmap"
    path.write_text("voxel 3 2 4\n0 0 0\n2 1 3\n1 0 2\n")
    grid = read_3dmap(path)
    assert grid.shape == (3, 2, 4) and grid.resolution == 1.0 and grid.origin.tolist() == [0, 0, 0]
    assert sorted(map(tuple, np.argwhere(grid.occupancy).tolist())) == [(0, 0, 0), (1, 0, 2), (2, 1, 3)]
    assert grid.index_to_world([2, 1, 3]).tolist() == [2.5, 1.5, 3.5]


def test_empty_3dmap_has_no_blocked_voxels(tmp_path):
    path = tmp_path / "empty.3dmap"
    path.write_text("voxel 2 2 2\n")
    assert not read_3dmap(path).occupancy.any()


def test_write_then_read_3dmap(tmp_path):
    occ = np.random.default_rng(0).random((6, 5, 4)) < 0.2
    path = write_3dmap(OccupancyGrid(occ), tmp_path / "m.3dmap")
    assert np.array_equal(read_3dmap(path).occupancy, occ)


@pytest.mark.parametrize(
    "text, message",
    [
        ("voxels 2 2 2\n", "first line"),
        ("voxel 2 2\n", "first line"),
        ("voxel 2 x 2\n", "three integers"),
        ("voxel 0 2 2\n", "positive"),
        ("voxel 2 2 2\n0 0\n", "malformed|three integers"),
        ("voxel 2 2 2\n0 0 a\n", "malformed"),
        ("voxel 2 2 2\n0 0 2\n", "outside"),
        ("voxel 2 2 2\n-1 0 0\n", "outside"),
    ],
)
def test_bad_3dmap(tmp_path, text, message):
    path = tmp_path / "bad.3dmap"
    path.write_text(text)
    with pytest.raises(MapFormatError, match=message):
        read_3dmap(path)


def test_read_3dscen(tmp_path):
    path = tmp_path / "a.3dscen"
    path.write_text("version 1\nA1.3dmap\n1 2 3 4 5 6 7.5 1.25\n0 0 0 1 1 1 1.7320508 1\n")
    name, scenarios = read_3dscen(path)
    assert name == "A1.3dmap"
    assert [(s.start, s.goal, s.optimal_length, s.ratio) for s in scenarios] == [
        ((1, 2, 3), (4, 5, 6), 7.5, 1.25),
        ((0, 0, 0), (1, 1, 1), 1.7320508, 1.0),
    ]


@pytest.mark.parametrize("text", ["version 2\nm\n", "version 1\n", "version 1\nm\n1 2 3 4 5 6 x 1\n", "version 1\nm\n1 2 3\n"])
def test_bad_3dscen(tmp_path, text):
    path = tmp_path / "bad.3dscen"
    path.write_text(text)
    with pytest.raises(MapFormatError):
        read_3dscen(path)


@pytest.mark.slow
def test_benchmark_sized_map_loads_and_searches_within_memory(tmp_path):
    """A 896 x 390 x 255 map (8.9e7 voxels): load, A* corner to corner, peak RSS < 2.5 GB."""
    path = tmp_path / "big.3dmap"
    with path.open("w") as handle:
        handle.write("voxel 896 390 255\n")
        for y in range(0, 389):
            handle.write(f"448 {y} 100\n")
    script = textwrap.dedent(
        f"""
        import resource
        from pierguard.world.movingai import read_3dmap
        from pierguard.search.astar import astar
        grid = read_3dmap({str(path)!r})
        result = astar(grid.occupancy, (0, 0, 0), (895, 389, 254))
        print(result.found, round(result.cost, 6), resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)
        """
    )
    found, cost, peak_kb = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True).stdout.split()
    assert found == "True"
    # Octile distance from (0,0,0) to (895,389,254): 254*sqrt3 + 135*sqrt2 + 506.
    assert float(cost) == pytest.approx(254 * np.sqrt(3) + 135 * np.sqrt(2) + 506, abs=1e-6)
    assert int(peak_kb) < 2.5 * 1024 * 1024
