"""The rule that picks the Moving AI suite's crops, against a brute force over every window."""

import numpy as np

from repo_scripts import load_script


def _script():
    return load_script("benchmarks/movingai_crops.py")


def _brute(occupancy, size, count):
    """Greedy by slice sums: the most blocked lattice window, then the most blocked one overlapping none so far."""
    step = size // 2
    lattice = [(i, j, k) for i in range(0, occupancy.shape[0] - size + 1, step)
               for j in range(0, occupancy.shape[1] - size + 1, step) for k in range(0, occupancy.shape[2] - size + 1, step)]
    blocked = {lo: int(occupancy[lo[0]:lo[0] + size, lo[1]:lo[1] + size, lo[2]:lo[2] + size].sum()) for lo in lattice}
    chosen = []
    for lo in sorted(lattice, key=lambda lo: (-blocked[lo], lo)):
        overlaps = any(all(abs(lo[x] - other[x]) < size for x in range(3)) for other in chosen)
        if not overlaps and len(chosen) < count:
            chosen.append(lo)
    return [(blocked[lo] / size**3, lo) for lo in chosen]


def test_windows_are_the_most_blocked_that_do_not_overlap():
    windows = _script().windows
    rng = np.random.default_rng(3)
    for shape, size, count in [((12, 9, 10), 4, 3), ((16, 8, 8), 6, 2), ((10, 10, 10), 10, 1), ((9, 13, 7), 2, 6)]:
        occupancy = rng.random(shape) < rng.uniform(0.05, 0.5)
        assert windows(occupancy, size, count) == _brute(occupancy, size, count)


def test_the_script_writes_each_crop_with_the_3dmap_writer(tmp_path, monkeypatch):
    from pierguard.world import read_3dmap, write_3dmap
    from pierguard.world.grid import OccupancyGrid

    occupancy = np.zeros((8, 8, 8), bool)
    occupancy[5:7, 1:3, 4:6] = True
    source = write_3dmap(OccupancyGrid(occupancy), tmp_path / "M.3dmap")  # windows from (4, 0, 2) and (4, 0, 4) tie: the first wins
    monkeypatch.setattr("sys.argv", ["movingai_crops", str(source), "--out", str(tmp_path / "out"), "--size", "4", "--count", "1"])
    _script().main()
    crop = read_3dmap(tmp_path / "out" / "M-4-0-2.3dmap")
    assert np.array_equal(crop.occupancy, occupancy[4:8, 0:4, 2:6])
