import numpy as np
import pytest

from pierguard.heuristic.encoding import BLOB_SIGMA, encode, endpoint_blobs, to_network_coords
from pierguard.world.arrays import network_index, pool_max, resample_nearest


def test_pool_max_halves_by_blocks():
    volume = np.zeros((4, 4, 4), bool)
    volume[3, 0, 1] = True
    pooled = pool_max(volume, (2, 2, 2))
    assert pooled.shape == (2, 2, 2)
    assert np.argwhere(pooled).tolist() == [[1, 0, 0]]


def test_pool_max_upsamples_by_nearest_copy():
    volume = np.arange(3, dtype=float).reshape(3, 1, 1)
    assert pool_max(volume, (6, 2, 1))[:, 0, 0].tolist() == [0, 0, 1, 1, 2, 2]


def _pool_by_reduceat(volume, shape):
    out = volume
    for axis, size in enumerate(shape):
        out = np.maximum.reduceat(out, (np.arange(size) * out.shape[axis]) // size, axis=axis)
    return out


@pytest.mark.parametrize("shape, to", [((64, 64, 24), (32, 32, 32)), ((20, 40, 8), (32, 32, 32)), ((7, 5, 9), (3, 5, 2)),
                                       ((33, 31, 64), (8, 16, 32))])
@pytest.mark.parametrize("dtype", [bool, np.float32, np.int64])
def test_pool_max_and_resample_equal_their_numpy_definitions(shape, to, dtype):
    volume = (np.random.default_rng(1).random(shape) * 10).astype(dtype)
    pooled = pool_max(volume, to)
    assert pooled.dtype == volume.dtype
    np.testing.assert_array_equal(pooled, _pool_by_reduceat(volume, to))
    index = [network_index(np.arange(n), n, g) for n, g in zip(shape, to)]
    np.testing.assert_array_equal(resample_nearest(pooled, shape), pooled[np.ix_(*index)])


@pytest.mark.parametrize("shape", [(64, 64, 24), (32, 32, 32), (20, 40, 8)])
def test_resample_inverts_pool_on_single_voxels(shape):
    rng = np.random.default_rng(0)
    for voxel in rng.integers(0, shape, size=(20, 3)):
        volume = np.zeros(shape, bool)
        volume[tuple(voxel)] = True
        back = resample_nearest(pool_max(volume, (32, 32, 32)), shape)
        assert back[tuple(voxel)]


def test_network_coords_of_centres():
    assert to_network_coords(np.array([0, 63, 1]), (64, 64, 2), 32).tolist() == [-0.25, 31.25, 23.5]


def test_blobs_peak_at_endpoints_and_fall_off():
    e1 = endpoint_blobs(np.array([2.0, 3.0, 4.0]), np.array([10.0, 10.0, 10.0]), 16)
    assert e1.dtype == np.float32 and e1.shape == (16, 16, 16)
    assert e1[2, 3, 4] == pytest.approx(1.0) and e1[10, 10, 10] == pytest.approx(1.0)
    assert e1[3, 3, 4] == pytest.approx(np.exp(-1 / (2 * BLOB_SIGMA**2)), rel=1e-6)
    assert e1[15, 0, 15] < 1e-6


def test_encode_shapes_and_obstacles():
    blocked = np.zeros((8, 8, 4), bool)
    blocked[:, :, 0] = True
    e1, e2 = encode(blocked, np.array([0, 0, 1]), np.array([7, 7, 3]), 8)
    assert e1.shape == e2.shape == (1, 8, 8, 8)
    assert e2[0, :, :, :2].all() and not e2[0, :, :, 2:].any()


def test_pooling_compiles_one_kernel_for_read_only_maps_and_for_copies():
    # A map smaller than the grid is copied before pooling, a larger one is pooled as it is
    # (read-only when it is a grid's occupancy); both must reach the same compiled kernel, or
    # the first large map of a process would pay for a second compilation.
    from pierguard.world import arrays

    small, large = np.zeros((4, 4, 4), bool), np.zeros((16, 16, 16), bool)
    small[1, 2, 3] = large[5, 9, 14] = True
    large.flags.writeable = False
    assert np.flatnonzero(pool_max(small, (8, 8, 8))).size == 8
    assert np.array_equal(np.argwhere(pool_max(large, (8, 8, 8))), [[2, 4, 7]])
    bool_maps = [sig[0] for sig in arrays._block_max.signatures if str(sig[0].dtype) == "bool"]
    assert len(bool_maps) == 1 and not bool_maps[0].mutable


def test_the_region_workers_kernels_release_the_gil():
    # The region is computed on a worker thread while the trees grow; a kernel there that holds
    # the GIL stops the planner's thread at its next return to Python (every chunk of samples)
    # for as long as the kernel runs: block-max pooling a 128^3 map did so for about 2 ms.
    from pierguard.heuristic.region import _network_volume
    from pierguard.sampling.kernels import cull_near_spheroid, guide_table, weighted_cells
    from pierguard.search.astar import _search
    from pierguard.world.arrays import _block_max

    for kernel in (_block_max, _network_volume, weighted_cells, cull_near_spheroid, guide_table, _search):
        assert kernel.targetoptions.get("nogil") is True, kernel.py_func.__name__
