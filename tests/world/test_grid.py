import numpy as np
import pytest
from scipy import ndimage

from pierguard.world.grid import OccupancyGrid, inflate_cubes


def make(shape=(4, 3, 2), resolution=0.5, origin=(1.0, -2.0, 0.0)):
    return OccupancyGrid(np.zeros(shape, bool), resolution, origin)


def test_world_index_round_trip_uses_voxel_centres():
    grid = make()
    assert grid.index_to_world([0, 0, 0]).tolist() == [1.25, -1.75, 0.25]
    assert grid.index_to_world([3, 2, 1]).tolist() == [2.75, -0.75, 0.75]
    idx = np.array([[0, 0, 0], [3, 2, 1], [1, 2, 0]])
    assert np.array_equal(grid.world_to_index(grid.index_to_world(idx)), idx)


def test_points_on_faces_belong_to_the_upper_voxel():
    grid = make()
    assert grid.world_to_index([1.5, -2.0, 0.5]).tolist() == [1, 0, 1]
    assert grid.world_to_index([0.99, -2.0, 0.0]).tolist() == [-1, 0, 0]


def test_bounds_contains_and_volume():
    occ = np.zeros((4, 3, 2), bool)
    occ[0, 0, 0] = occ[3, 2, 1] = True
    grid = OccupancyGrid(occ, 0.5, (1.0, -2.0, 0.0))
    lo, hi = grid.bounds
    assert lo.tolist() == [1.0, -2.0, 0.0] and hi.tolist() == [3.0, -0.5, 1.0]
    assert grid.contains(np.array([[1.0, -2.0, 0.0], [3.0, -0.5, 1.0], [3.01, -1, 0.5]])).tolist() == [True, True, False]
    assert grid.free_volume == 22 * 0.125
    assert grid.occupied_fraction == 2 / 24


def test_occupancy_is_read_only_and_validated():
    grid = make()
    with pytest.raises(ValueError):
        grid.occupancy[0, 0, 0] = True
    with pytest.raises(ValueError, match="boolean"):
        OccupancyGrid(np.zeros((2, 2, 2), np.uint8))
    with pytest.raises(ValueError, match="3-D"):
        OccupancyGrid(np.zeros((2, 2), bool))
    with pytest.raises(ValueError, match="resolution"):
        OccupancyGrid(np.zeros((2, 2, 2), bool), resolution=0.0)
    with pytest.raises(ValueError, match="origin"):
        OccupancyGrid(np.zeros((2, 2, 2), bool), origin=(0, np.nan, 0))


def test_clearance_field_is_centre_to_cube_distance_in_metres():
    occ = np.zeros((5, 1, 1), bool)
    occ[0, 0, 0] = True
    field = OccupancyGrid(occ, 0.5).clearance_field()
    assert field.dtype == np.float32
    assert field[:, 0, 0].tolist() == [0.0, 0.25, 0.75, 1.25, 1.75]
    assert np.all(np.isinf(OccupancyGrid(np.zeros((2, 2, 2), bool)).clearance_field()))


def test_inflation_blocks_cubes_closer_than_the_radius():
    occ = np.zeros((11, 11, 11), bool)
    occ[5, 5, 5] = True
    grid = OccupancyGrid(occ, 1.0)
    inner = (slice(2, 9),) * 3  # clear of the two layers the border blocks at the largest radius below

    def count(radius):
        return np.count_nonzero(grid.inflate(radius).occupancy[inner])

    assert np.count_nonzero(grid.inflate(0.0).occupancy) == 1
    # Any positive clearance blocks the 26 voxels whose cubes touch the obstacle's.
    assert count(1e-6) == 27
    assert count(1.0) == 27  # face neighbours' neighbours sit exactly 1 away
    assert count(1.01) == 27 + 6 * 9
    assert count(1.5) == 27 + 6 * 9 + 12 * 3
    assert count(2.0) == 125
    inflated = grid.inflate(1.0)
    assert inflated.metadata["inflation_radius"] == 1.0
    assert inflated.resolution == grid.resolution and np.array_equal(inflated.origin, grid.origin)


def test_inflation_blocks_the_band_within_the_radius_of_the_maps_outside():
    grid = OccupancyGrid(np.zeros((6, 7, 8), bool), 0.5)
    assert not grid.inflate(0.0).occupancy.any()
    for radius, layers in ((1e-6, 1), (0.5, 1), (0.51, 2), (1.0, 2), (1.2, 3)):
        blocked = grid.inflate(radius).occupancy
        expected = np.ones(grid.shape, bool)
        expected[layers:-layers, layers:-layers, layers:-layers] = False
        assert np.array_equal(blocked, expected), radius
    assert grid.inflate(2.0).occupancy.all()  # no voxel of a 3 m wide map keeps 2 m from both sides


def test_inflation_scales_with_resolution():
    occ = np.zeros((15, 7, 7), bool)
    occ[7, 3, 3] = True
    row = (slice(None), 3, 3)
    assert np.flatnonzero(OccupancyGrid(occ, 0.25).inflate(0.5).occupancy[row]).tolist() == [0, 1, 5, 6, 7, 8, 9, 13, 14]
    assert np.flatnonzero(OccupancyGrid(occ, 0.25).inflate(0.51).occupancy[row]).tolist() == [
        0, 1, 2, 4, 5, 6, 7, 8, 9, 10, 12, 13, 14]


def test_inflation_equals_the_cube_distance_definition_by_brute_force():
    rng = np.random.default_rng(5)
    for trial in range(40):
        shape = tuple(int(n) for n in rng.integers(2, 9, size=3))
        occ = rng.random(shape) < rng.uniform(0.0, 0.2)
        resolution = float(rng.choice([0.1, 0.25, 0.4, 0.5, 1.0, 1.7]))
        radius = float(rng.uniform(0, 3.2)) * resolution
        blocked = np.argwhere(occ)
        cells = np.argwhere(np.ones(shape, bool))
        # The outside: the cube distance to the half-space beyond a face is the voxel's index from that face.
        border = np.minimum(cells, np.array(shape) - 1 - cells).min(axis=1) * resolution
        nearest = border
        if len(blocked):
            gap = np.maximum(np.abs(cells[:, None, :] - blocked[None, :, :]) - 1, 0) * resolution
            nearest = np.minimum(nearest, np.sqrt((gap**2).sum(axis=2)).min(axis=1))
        expected = occ | ((nearest < radius).reshape(shape) if radius > 0 else False)
        assert np.array_equal(OccupancyGrid(occ, resolution).inflate(radius).occupancy, expected), trial


def _inflate_by_dilation_and_edt(occupancy, radius):
    """A second route to the same set: dilate by the 3 x 3 x 3 block, then the Euclidean distance of the centres."""
    touching = ndimage.binary_dilation(occupancy, structure=np.ones((3, 3, 3), bool))
    if radius <= 1.0:
        return touching
    distance = ndimage.distance_transform_edt(~touching)
    return np.rint(distance * distance) < radius * radius


@pytest.mark.parametrize("radius", [0.3, 1.0, 1.0001, 2.5, 4.0, 5.0, 7.3, 12.0])
def test_separable_inflation_equals_dilation_then_distance_transform(radius):
    rng = np.random.default_rng(int(radius * 100))
    shape = (37, 23, 29)  # lines longer than the reach on every axis, and shorter than twice it
    occupancy = rng.random(shape) < 0.004
    occupancy[:, 11, 14] |= rng.random(shape[0]) < 0.3  # a broken rod: runs of neighbours
    assert np.array_equal(inflate_cubes(occupancy, radius), _inflate_by_dilation_and_edt(occupancy, radius))


def test_inflation_beyond_the_sixteen_bit_range_stays_exact():
    occupancy = np.zeros((3, 300, 3), bool)
    occupancy[1, 0, 1] = True
    row = inflate_cubes(occupancy, 260.5)[1, :, 1]  # squared radius above 65,535: wider working integers
    assert np.flatnonzero(row).tolist() == list(range(262))  # |d| - 1 < 260.5 for |d| <= 261


@pytest.mark.parametrize("radius", [-0.1, np.nan, np.inf])
def test_inflation_rejects_bad_radius(radius):
    with pytest.raises(ValueError, match="clearance"):
        make().inflate(radius)


def test_crop_keeps_every_voxel_where_it_lies_in_the_world():
    rng = np.random.default_rng(5)
    grid = OccupancyGrid(rng.random((9, 7, 6)) < 0.3, 0.5, (1.0, -2.0, 3.0), {"name": "m", "surface_z": 5.5})
    for _ in range(20):
        lo = rng.integers(0, grid.shape)
        size = [int(rng.integers(1, n - a + 1)) for n, a in zip(grid.shape, lo)]
        box = grid.crop(lo, size, clearance=0.0)
        assert box.shape == tuple(size) and box.resolution == 0.5 and box.metadata["name"] == "m"
        assert box.metadata["crop"] == {"lo": lo.tolist(), "shape": size, "clearance": 0.0, "of": grid.fingerprint()}
        for index in np.ndindex(*size):
            source = tuple(int(a) + b for a, b in zip(lo, index))
            assert box.occupancy[index] == grid.occupancy[source]
            assert np.array_equal(box.index_to_world(index), grid.index_to_world(source))
        top = 3.0 + 0.5 * (lo[2] + size[2])
        assert box.metadata.get("surface_z") == (5.5 if 3.0 + 0.5 * lo[2] < 5.5 <= top else None)


@pytest.mark.parametrize("lo, shape", [((0, 0, 0), (5, 4, 4)), ((-1, 0, 0), (2, 2, 2)), ((1, 1, 1), (4, 3, 0)),
                                       ((0, 0), (1, 1, 1))])
def test_crop_outside_the_map_is_refused(lo, shape):
    with pytest.raises(ValueError, match="crop"):
        OccupancyGrid(np.zeros((4, 4, 4), bool)).crop(lo, shape, clearance=0.0)


def _cube_distance(u, v, resolution):
    """Distance between the closed cubes of voxels u and v (brute force of the inflation rule)."""
    gap = np.maximum(np.abs(np.asarray(u) - np.asarray(v)) - 1, 0)
    return resolution * float(np.sqrt(np.sum(gap**2)))


@pytest.mark.parametrize("clearance", [0.3, 0.5, 1.2])
def test_crop_blocks_exactly_the_voxels_too_close_to_obstacles_beyond_it(clearance):
    rng = np.random.default_rng(11)
    grid = OccupancyGrid(rng.random((10, 9, 8)) < 0.08, 0.5, (0.0, 0.0, 0.0), {"clearance": 0.4})
    lo, size = np.array([2, 3, 1]), np.array([5, 4, 5])
    box = grid.crop(lo, size, clearance=clearance)
    beyond = [v for v in np.argwhere(grid.occupancy) if np.any(v < lo) or np.any(v >= lo + size)]
    for index in np.ndindex(*size):
        source = lo + np.array(index)
        near = any(_cube_distance(source, v, 0.5) < clearance for v in beyond)
        assert box.occupancy[index] == (grid.occupancy[tuple(source)] or near), index
    assert box.metadata["clearance"] == min(clearance, 0.4) and box.metadata["crop"]["clearance"] == clearance
    with pytest.raises(ValueError, match="clearance"):
        grid.crop(lo, size, clearance=-1.0)
