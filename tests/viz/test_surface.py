import numpy as np

from pierguard.viz.surface import exposed_faces, surface
from pierguard.world.arrays import deck_layers


def test_one_voxel_is_a_cube():
    mask = np.zeros((3, 3, 3), bool)
    mask[1, 1, 1] = True
    vertices, triangles = surface(mask, np.array([10.0, 0.0, -1.0]), 0.5)
    assert len(vertices) == 8 and len(triangles) == 12
    assert vertices.min(axis=0).tolist() == [10.5, 0.5, -0.5] and vertices.max(axis=0).tolist() == [11.0, 1.0, 0.0]


def test_shared_faces_are_dropped_and_corners_merged():
    mask = np.zeros((4, 2, 2), bool)
    mask[1:3, 0, 0] = True
    assert sum(len(v) for _, _, v in exposed_faces(mask)) == 10
    vertices, triangles = surface(mask, np.zeros(3), 1.0)
    assert len(vertices) == 12 and len(triangles) == 20


def test_faces_at_the_map_edge_are_kept():
    vertices, triangles = surface(np.ones((2, 2, 2), bool), np.zeros(3), 1.0)
    assert len(triangles) == 2 * 6 * 4 and len(vertices) == 26


def test_large_sets_are_drawn_coarser():
    rng = np.random.default_rng(0)
    mask = rng.random((32, 32, 32)) < 0.3
    fine = sum(len(v) for _, _, v in exposed_faces(mask))
    _, triangles = surface(mask, np.zeros(3), 1.0, max_faces=fine // 4)
    assert len(triangles) <= 2 * (fine // 4)
    assert len(surface(mask, np.zeros(3), 1.0)[1]) == 2 * fine


def test_deck_is_the_covered_top():
    occ = np.zeros((4, 4, 5), bool)
    occ[:, :, 4] = True
    occ[:3, :, 3] = True
    occ[0, 0, :] = True
    deck = deck_layers(occ)
    assert deck[:, :, 3:].sum() == occ[:, :, 3:].sum() and not deck[:, :, :3].any()
