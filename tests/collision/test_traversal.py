"""The contact rule: a segment passes through every voxel whose closed cube it meets."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from pierguard.collision import traversal


def voxels(a, b, shape=(6, 6, 6)):
    a, b = np.asarray(a, float), np.asarray(b, float)
    out = np.empty((traversal.record_capacity(a, b), 3), np.int64)
    count, _ = traversal.walk(np.zeros(shape, bool), a, b, out)
    return set(map(tuple, out[:count].tolist()))


def brute_force(a, b):
    """Voxels whose closed cube meets the segment, by slab intersection over the bounding box."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    d = b - a
    lo = np.floor(np.minimum(a, b)).astype(int) - 1
    hi = np.floor(np.maximum(a, b)).astype(int) + 1
    found = set()
    for i in range(lo[0], hi[0] + 1):
        for j in range(lo[1], hi[1] + 1):
            for k in range(lo[2], hi[2] + 1):
                t0, t1 = 0.0, 1.0
                for axis, cell in enumerate((i, j, k)):
                    if d[axis] == 0:
                        if not cell <= a[axis] <= cell + 1:
                            t0, t1 = 1.0, 0.0
                        continue
                    u, v = (cell - a[axis]) / d[axis], (cell + 1 - a[axis]) / d[axis]
                    t0, t1 = max(t0, min(u, v)), min(t1, max(u, v))
                if t0 <= t1:
                    found.add((i, j, k))
    return found


def test_axis_aligned_segment_inside_a_row():
    assert voxels([0.5, 0.5, 0.5], [3.5, 0.5, 0.5]) == {(0, 0, 0), (1, 0, 0), (2, 0, 0), (3, 0, 0)}


def test_face_diagonal_through_a_corner_touches_the_whole_square():
    assert voxels([0.5, 0.5, 0.5], [1.5, 1.5, 0.5]) == {(0, 0, 0), (1, 0, 0), (0, 1, 0), (1, 1, 0)}


def test_cube_diagonal_through_a_corner_touches_all_eight():
    assert voxels([0.5, 0.5, 0.5], [1.5, 1.5, 1.5]) == {(i, j, k) for i in (0, 1) for j in (0, 1) for k in (0, 1)}


def test_segment_along_a_face_touches_both_sides():
    assert voxels([0.5, 1.0, 0.5], [2.5, 1.0, 0.5]) == {(i, j, 0) for i in (0, 1, 2) for j in (0, 1)}


def test_segment_along_an_edge_touches_four_rows():
    assert voxels([0.5, 1.0, 1.0], [1.5, 1.0, 1.0]) == {(i, j, k) for i in (0, 1) for j in (0, 1) for k in (0, 1)}


def test_end_point_on_a_face_touches_the_next_voxel():
    assert voxels([0.5, 0.5, 0.5], [1.0, 0.5, 0.5]) == {(0, 0, 0), (1, 0, 0)}


def test_zero_length_segment_is_a_point():
    assert voxels([1.5, 1.5, 1.5], [1.5, 1.5, 1.5]) == {(1, 1, 1)}
    assert voxels([1.0, 1.5, 1.5], [1.0, 1.5, 1.5]) == {(0, 1, 1), (1, 1, 1)}


def test_general_segment_matches_hand_count():
    assert voxels([0.2, 0.3, 0.4], [3.7, 2.1, 0.9]) == {(0, 0, 0), (1, 0, 0), (1, 1, 0), (2, 1, 0), (3, 1, 0), (3, 2, 0)}


def test_validity_blocks_grazing_corner_contact():
    occ = np.zeros((3, 3, 1), bool)
    occ[1, 0, 0] = True
    assert not traversal.segment_free(occ, np.array([0.5, 0.5, 0.5]), np.array([1.5, 1.5, 0.5]))
    assert traversal.segment_free(occ, np.array([0.5, 0.5, 0.5]), np.array([0.5, 2.5, 0.5]))


def test_leaving_the_grid_is_invalid():
    occ = np.zeros((3, 3, 3), bool)
    assert not traversal.segment_free(occ, np.array([0.5, 0.5, 0.5]), np.array([3.5, 0.5, 0.5]))
    assert not traversal.segment_free(occ, np.array([0.5, 0.5, 0.5]), np.array([0.5, 0.5, -0.1]))
    assert not traversal.segment_free(occ, np.array([0.5, 0.5, 0.0]), np.array([0.5, 2.5, 0.0]))
    assert traversal.segment_free(occ, np.array([0.5, 0.5, 0.01]), np.array([2.99, 2.5, 2.99]))


def test_points_free_follows_the_closed_rule():
    occ = np.zeros((3, 3, 3), bool)
    occ[1, 1, 1] = True
    pts = np.array([[0.5, 0.5, 0.5], [1.0, 1.0, 1.0], [0.99, 1.5, 1.5], [1.0, 1.5, 1.5], [3.0, 0.5, 0.5]])
    assert traversal.points_free(occ, pts).tolist() == [True, False, True, False, False]


def test_a_blocked_point_blocks_every_segment_ending_there():
    """The planner core ends an extension at a steered point that is not free: exact only if no segment to
    such a point is free. Points on a half-voxel lattice sit on faces, edges and corners as well."""
    rng = np.random.default_rng(5)
    occ = rng.random((5, 5, 5)) < 0.25
    points = np.vstack([rng.integers(0, 11, size=(400, 3)) / 2.0, rng.uniform(0, 5, size=(400, 3))])
    free = traversal.points_free(occ, points)
    assert 0 < free.sum() < len(points)
    for p, ok in zip(points, free):
        assert traversal.segment_free(occ, p, p) == ok
        if not ok:
            for q in rng.uniform(0, 5, size=(5, 3)):
                assert not traversal.segment_free(occ, q, p)


def test_random_segments_match_brute_force():
    rng = np.random.default_rng(12)
    for _ in range(3000):
        a, b = rng.uniform(0, 6, size=(2, 3))
        if rng.random() < 0.3:
            b = a + rng.uniform(-1.5, 1.5, size=3)
        assert voxels(a, b, shape=(6, 6, 6)) == brute_force(a, b)


lattice = st.integers(0, 24).map(lambda n: n / 4)


@given(st.tuples(lattice, lattice, lattice), st.tuples(lattice, lattice, lattice))
def test_lattice_segments_match_brute_force(a, b):
    """Quarter-voxel coordinates hit faces, edges and corners exactly; the rule still holds."""
    assert voxels(a, b) == brute_force(a, b)


def test_validity_agrees_with_voxel_sets_on_random_maps():
    rng = np.random.default_rng(5)
    for trial in range(300):
        shape = tuple(rng.integers(2, 9, size=3))
        occ = rng.random(shape) < rng.uniform(0.0, 0.2)
        a = rng.uniform(0, shape, size=(20, 3))
        b = rng.uniform(-0.5, np.array(shape) + 0.5, size=(20, 3))
        free = traversal.segments_free(occ, a, b)
        for s in range(20):
            touched = brute_force(a[s], b[s])
            expected = all(0 <= i < shape[0] and 0 <= j < shape[1] and 0 <= k < shape[2] and not occ[i, j, k] for i, j, k in touched)
            assert free[s] == expected


def test_dense_sampling_never_finds_a_voxel_the_walk_missed():
    rng = np.random.default_rng(9)
    t = np.linspace(0, 1, 4001)[:, None]
    for _ in range(500):
        a, b = rng.uniform(0, 6, size=(2, 3))
        sampled = set(map(tuple, np.floor(a + t * (b - a)).astype(int).tolist()))
        walked = voxels(a, b)
        assert sampled <= walked
        assert len(walked - sampled) <= 0.2 * len(walked) + 2


@pytest.mark.parametrize("axis", [0, 1, 2])
def test_axis_aligned_segments_on_boundaries(axis):
    a = np.array([1.0, 1.0, 1.0])
    b = a.copy()
    b[axis] = 3.0
    got = voxels(a, b)
    assert got == brute_force(a, b)
    assert len(got) == 4 * 4
