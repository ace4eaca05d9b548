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
