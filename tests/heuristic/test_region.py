import numpy as np
import pytest

from pierguard.heuristic.region import connected, iou, recall, region_mask, region_volume


def test_diagonal_voxels_are_26_connected():
    mask = np.zeros((3, 3, 3), bool)
    mask[0, 0, 0] = mask[1, 1, 1] = mask[2, 2, 2] = True
    assert connected(mask, (0, 0, 0), (2, 2, 2))
    mask[1, 1, 1] = False
    assert not connected(mask, (0, 0, 0), (2, 2, 2))


def test_connected_needs_the_endpoints_inside():
    mask = np.ones((2, 2, 2), bool)
    mask[0, 0, 0] = False
    assert not connected(mask, (0, 0, 0), (1, 1, 1))


def test_region_mask_keeps_free_voxels_and_endpoints():
    p = np.full((4, 1, 1), 0.2)
    p[1] = p[2] = 0.9
    blocked = np.zeros((4, 1, 1), bool)
    blocked[2] = True
    mask = region_mask(p, blocked, (0, 0, 0), (3, 0, 0))
    assert mask[:, 0, 0].tolist() == [True, True, False, True]
    assert region_volume(p, blocked, (0, 0, 0), (3, 0, 0))[:, 0, 0].tolist() == [0.5, 0.9, 0.0, 0.5]


def test_iou_and_recall():
    a = np.array([True, True, False, False]).reshape(4, 1, 1)
    b = np.array([True, False, True, False]).reshape(4, 1, 1)
    assert iou(a, b) == pytest.approx(1 / 3)
    assert iou(~a & ~b & False, np.zeros_like(a)) == 1.0
    assert recall(a, np.array([[0, 0, 0], [2, 0, 0]])) == 0.5


def test_network_volume_is_the_region_of_the_resampled_network_output():
    """The one-pass kernel against its definition: resample, then mask and weight (dtypes included)."""
    from pierguard.heuristic.region import network_volume
    from pierguard.world.arrays import resample_nearest

    rng = np.random.default_rng(2)
    for trial in range(60):
        g = int(rng.choice([4, 8, 16]))
        shape = tuple(int(n) for n in rng.integers(1, 30, 3))  # smaller and larger than the network, not cubic
        network = rng.random((g, g, g)).astype(np.float32)
        network[rng.random(network.shape) < 0.2] = np.float32(0.05)  # ties with the threshold
        blocked = rng.random(shape) < 0.3
        start, goal = (tuple(int(rng.integers(0, n)) for n in shape) for _ in range(2))
        threshold = float(rng.choice([0.05, 0.3, 0.5]))
        expected = region_volume(resample_nearest(network, shape), blocked, start, goal, threshold)
        got = network_volume(network, blocked, start, goal, threshold)
        assert got.dtype == expected.dtype == np.float32 and np.array_equal(got, expected), trial
