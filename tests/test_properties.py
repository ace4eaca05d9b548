"""Property tests (Hypothesis, derandomised): invariants that must hold for any input."""

import numpy as np
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from pierguard.collision.safemap import SafeMap
from pierguard.mission.geo import GeoOrigin, from_geodetic, to_geodetic
from pierguard.sampling import kernels
from pierguard.sampling.rng import seed_state
from pierguard.search.shortcut import path_length, shortcut
from pierguard.world.arrays import pool_max, resample_nearest
from pierguard.world.grid import OccupancyGrid

coordinate = st.floats(-1e3, 1e3, allow_nan=False)
resolution = st.sampled_from([0.05, 0.1, 0.25, 0.3, 0.5, 1.0, 2.0])
occupancies = arrays(bool, st.tuples(st.integers(1, 6), st.integers(1, 6), st.integers(1, 6)),
                     elements=st.booleans())


@given(st.tuples(st.integers(1, 20), st.integers(1, 20), st.integers(1, 20)), resolution,
       st.tuples(coordinate, coordinate, coordinate), st.data())
def test_world_and_index_round_trip(shape, res, origin, data):
    grid = OccupancyGrid(np.zeros(shape, bool), res, origin)
    index = np.array([data.draw(st.integers(0, n - 1)) for n in shape])
    centre = grid.index_to_world(index)
    assert np.array_equal(grid.world_to_index(centre), index) and np.array_equal(grid.voxel_of(centre), index)
    assert grid.contains(centre)
    offset = np.array(data.draw(st.tuples(*[st.floats(1e-6, 1 - 1e-6) for _ in range(3)])))
    point = grid.origin + res * (index + offset)  # strictly inside: a point on a face belongs to both voxels
    assert np.array_equal(grid.voxel_of(point), index)


@given(occupancies, resolution, st.floats(0, 3), st.floats(0, 3))
def test_inflation_is_monotonic_in_the_radius(occupancy, res, a, b):
    grid = OccupancyGrid(occupancy, res)
    small, large = sorted((a * res, b * res))
    inner, outer = grid.inflate(small).occupancy, grid.inflate(large).occupancy
    assert np.all(occupancy <= inner) and np.all(inner <= outer)


@given(occupancies, st.tuples(st.integers(1, 8), st.integers(1, 8), st.integers(1, 8)))
def test_pooling_is_a_conservative_cover_and_resampling_reads_the_holding_block(occupancy, shape):
    pooled = pool_max(occupancy, shape)
    assert pooled.shape == shape
    back = resample_nearest(pooled, occupancy.shape)
    assert back.shape == occupancy.shape
    assert np.all(occupancy <= back)  # every blocked voxel stays blocked through the block that holds it
    assert pooled.any() == occupancy.any()


@settings(max_examples=150)
@given(st.integers(0, 10**6))
def test_shortcut_is_never_longer_and_stays_free(seed):
    rng = np.random.default_rng(seed)
    occupancy = rng.random((10, 10, 5)) < 0.15
    free = np.argwhere(~occupancy)
    walk = [free[rng.integers(len(free))]]
    for _ in range(30):  # a random walk of face moves through free voxels: every leg is free
        step = walk[-1] + np.eye(3, dtype=int)[rng.integers(3)] * rng.choice([-1, 1])
        if np.all(step >= 0) and np.all(step < occupancy.shape) and not occupancy[tuple(step)]:
            walk.append(step)
    points = np.array(walk, dtype=np.float64) + 0.5
    short = shortcut(occupancy, points)
    assert path_length(short) <= path_length(points) + 1e-9
    assert np.array_equal(short[0], points[0]) and np.array_equal(short[-1], points[-1])
    checker = SafeMap(OccupancyGrid(occupancy, 1.0), 0.0)
    assert checker.path_free(short)


@given(st.tuples(coordinate, coordinate, coordinate), st.tuples(coordinate, coordinate, coordinate),
       st.floats(1.01, 3.0), st.integers(0, 2**31))
def test_informed_samples_lie_inside_the_prolate_spheroid(f1, f2, stretch, seed):
    f1, f2 = np.array(f1), np.array(f2)
    d = float(np.linalg.norm(f2 - f1))
    assume(d > 1e-2)  # distinct foci: the spheroid is sampled directly, never by rejection from the box
    c = d * stretch
    lo, hi = (f1 + f2) / 2 - c, (f1 + f2) / 2 + c  # a box holding the whole spheroid
    points = np.empty((20, 3))
    kernels.fill_spheroid(points, seed_state(seed), f1, f2, c, lo, hi)
    for p in points:
        assert np.linalg.norm(p - f1) + np.linalg.norm(p - f2) <= c * (1 + 1e-9) + 1e-9
        assert np.all(p >= lo) and np.all(p <= hi)


@given(st.floats(-80, 80), st.floats(-180, 180), st.floats(-50, 50),
       arrays(np.float64, (5, 3), elements=st.floats(-2000, 2000)))
def test_geodetic_round_trip(lat, lon, surface, points):
    origin = GeoOrigin(lat, lon, surface)
    back = from_geodetic(to_geodetic(points, origin), origin)
    np.testing.assert_allclose(back, points, atol=1e-4)
