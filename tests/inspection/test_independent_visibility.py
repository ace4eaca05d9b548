"""Tests of the independent reference visibility helper on tiny hand-built worlds with hand-derived answers."""

import math

import numpy as np
import pytest
from inspection.independent_visibility import (
    Cam,
    clear_line,
    exposed_faces,
    face_centres,
    grazing,
    seen_by_any,
    seen_from,
)

ORIGIN = np.zeros(3)
RES = 1.0
# Camera in front of the -x face of voxel (2, 2, 2), looking along +x: the face centre is (2, 2.5, 2.5), 1.5 m away.
EYE = np.array([0.5, 2.5, 2.5])


def single_block(shape=(5, 5, 5), cell=(2, 2, 2)):
    occ = np.zeros(shape, dtype=bool)
    occ[cell] = True
    return occ


def six_faces(cell=(2, 2, 2)):
    """The six faces of one voxel in the order +x, -x, +y, -y, +z, -z."""
    normals = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]])
    return np.tile(np.array(cell), (6, 1)), normals


def test_face_centres():
    vox, nrm = six_faces()
    c = face_centres(vox, nrm, 0.5, [1.0, -1.0, 2.0])
    # voxel centre = origin + 0.5 * 2.5 = (2.25, 0.25, 3.25); faces 0.25 m away along each normal
    expected = np.array([[2.5, 0.25, 3.25], [2.0, 0.25, 3.25], [2.25, 0.5, 3.25], [2.25, 0.0, 3.25],
                         [2.25, 0.25, 3.5], [2.25, 0.25, 3.0]])
    np.testing.assert_allclose(c, expected)


def test_only_the_facing_face_is_seen():
    occ = single_block()
    vox, nrm = six_faces()
    got = seen_from(occ, RES, ORIGIN, Cam(), EYE, 0.0, 0.0, vox, nrm)
    # -x faces the camera head on; +x is the back face; the four side faces are seen from behind their planes.
    np.testing.assert_array_equal(got, [False, True, False, False, False, False])


def test_incidence_limit():
    occ = single_block()
    vox, nrm = np.array([[2, 2, 2]]), np.array([[0, 1, 0]])
    # +y face centre (2.5, 3, 2.5); from (0.5, 3.5, 2.5) the view vector (-2, 0.5, 0) makes acos(0.5 / sqrt(4.25))
    # = 75.96 degrees with the normal: beyond 60, within 80. The sight line stays in row j = 3 (free).
    eye = np.array([0.5, 3.5, 2.5])
    yaw = math.atan2(-0.5, 2.0)
    assert not seen_from(occ, RES, ORIGIN, Cam(max_incidence=60.0), eye, yaw, 0.0, vox, nrm)[0]
    assert seen_from(occ, RES, ORIGIN, Cam(max_incidence=80.0), eye, yaw, 0.0, vox, nrm)[0]


def test_range_limits():
    occ = single_block()
    vox, nrm = np.array([[2, 2, 2]]), np.array([[-1, 0, 0]])
    assert seen_from(occ, RES, ORIGIN, Cam(min_range=1.5, max_range=1.5), EYE, 0.0, 0.0, vox, nrm)[0]
    assert not seen_from(occ, RES, ORIGIN, Cam(max_range=1.4), EYE, 0.0, 0.0, vox, nrm)[0]
    assert not seen_from(occ, RES, ORIGIN, Cam(min_range=1.6), EYE, 0.0, 0.0, vox, nrm)[0]


@pytest.mark.parametrize(
    "yaw_deg, tilt_deg, expected",
    [
        (35.0, 0.0, True),  # horizontal half-fov is 40 degrees
        (-35.0, 0.0, True),
        (45.0, 0.0, False),
        (-45.0, 0.0, False),
        (0.0, 30.0, True),  # vertical half-fov is 32 degrees
        (0.0, -30.0, True),
        (0.0, 34.0, False),
        (0.0, -34.0, False),
        (180.0, 0.0, False),  # looking away
        (0.0, 89.0, False),
    ],
)
def test_frustum(yaw_deg, tilt_deg, expected):
    occ = single_block()
    vox, nrm = np.array([[2, 2, 2]]), np.array([[-1, 0, 0]])
    got = seen_from(occ, RES, ORIGIN, Cam(), EYE, math.radians(yaw_deg), math.radians(tilt_deg), vox, nrm)
    assert bool(got[0]) is expected


def test_axes_convention():
    # yaw 90 degrees: forward is +y (right is +x), so a face straight ahead along +y is seen; at yaw 0 it lies
    # on the camera's right, 90 degrees off axis, and is not.
    occ = np.zeros((5, 5, 5), dtype=bool)
    occ[2, 4, 2] = True
    vox, nrm = np.array([[2, 4, 2]]), np.array([[0, -1, 0]])
    eye = np.array([2.5, 2.5, 2.5])  # face centre (2.5, 4, 2.5), 1.5 m along +y
    assert seen_from(occ, RES, ORIGIN, Cam(horizontal_fov=10, vertical_fov=10), eye, math.pi / 2, 0.0, vox, nrm)[0]
    assert not seen_from(occ, RES, ORIGIN, Cam(horizontal_fov=10, vertical_fov=10), eye, 0.0, 0.0, vox, nrm)[0]
    # Tilted camera: the face is 1.5 m ahead and 0.5 m above -> elevation atan(1/3) = 18.4 degrees.
    eye_low = np.array([2.5, 2.5, 2.0])
    cam = Cam(horizontal_fov=10, vertical_fov=10, max_incidence=89)
    assert seen_from(occ, RES, ORIGIN, cam, eye_low, math.pi / 2, math.atan2(0.5, 1.5), vox, nrm)[0]
    assert not seen_from(occ, RES, ORIGIN, cam, eye_low, math.pi / 2, 0.0, vox, nrm)[0]


def test_wall_blocks_the_view():
    occ = single_block((7, 5, 5), (4, 2, 2))
    vox, nrm = np.array([[4, 2, 2]]), np.array([[-1, 0, 0]])  # centre (4, 2.5, 2.5), 3.5 m from EYE
    cam = Cam(max_range=5.0)
    assert seen_from(occ, RES, ORIGIN, cam, EYE, 0.0, 0.0, vox, nrm)[0]
    occ[2, 2, 2] = True  # a one-voxel wall on the sight line
    assert not seen_from(occ, RES, ORIGIN, cam, EYE, 0.0, 0.0, vox, nrm)[0]
    occ[2, 2, 2] = False
    occ[2, 3, 2] = True  # beside the sight line (it runs along y = 2.5, z = 2.5): no effect
    assert seen_from(occ, RES, ORIGIN, cam, EYE, 0.0, 0.0, vox, nrm)[0]


def test_fitted_normal():
    occ = single_block()
    vox, nrm = np.array([[2, 2, 2]] * 4), np.array([[-1, 0, 0]] * 4)
    s = 1 / math.sqrt(2)
    a = math.radians(70)
    fitted = np.array([[-1, 0, 0], [-s, s, 0], [0, 1, 0], [-math.cos(a), math.sin(a), 0]])
    got = seen_from(occ, RES, ORIGIN, Cam(), EYE, 0.0, 0.0, vox, nrm, fitted=fitted)
    # angles to the view direction (-1, 0, 0): 0, 45, 90, 70 degrees against a 60 degree limit
    np.testing.assert_array_equal(got, [True, True, False, False])
    # a NaN row means "no fitted normal"
    fitted[2] = np.nan
    got = seen_from(occ, RES, ORIGIN, Cam(), EYE, 0.0, 0.0, vox, nrm, fitted=fitted)
    np.testing.assert_array_equal(got, [True, True, True, False])


def test_exposed_faces_of_a_two_voxel_block():
    occ = np.zeros((4, 4, 4), dtype=bool)
    occ[1, 1, 1] = occ[2, 1, 1] = True
    vox, nrm = exposed_faces(occ)
    assert len(vox) == 10
    expected_vox = [[1, 1, 1]] * 5 + [[2, 1, 1]] * 5
    expected_nrm = [[-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1],
                    [1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]]
    np.testing.assert_array_equal(vox, expected_vox)
    np.testing.assert_array_equal(nrm, expected_nrm)
    assert vox.dtype == np.int64 and nrm.dtype == np.int64
    mask = np.zeros_like(occ)
    mask[2, 1, 1] = True
    vox, nrm = exposed_faces(occ, mask)
    np.testing.assert_array_equal(vox, [[2, 1, 1]] * 5)
    np.testing.assert_array_equal(nrm, expected_nrm[5:])


def test_exposed_faces_at_the_grid_edge():
    occ = np.zeros((3, 3, 3), dtype=bool)
    occ[0, 0, 0] = True
    vox, nrm = exposed_faces(occ)
    np.testing.assert_array_equal(vox, [[0, 0, 0]] * 3)
    np.testing.assert_array_equal(nrm, [[1, 0, 0], [0, 1, 0], [0, 0, 1]])
    # a column through the whole grid height: only its four side faces
    occ = np.zeros((3, 3, 3), dtype=bool)
    occ[1, 1, :] = True
    vox, nrm = exposed_faces(occ)
    assert len(vox) == 12
    assert not np.any(nrm[:, 2])
    # a full grid has no exposed faces, an empty one neither
    assert len(exposed_faces(np.ones((2, 2, 2), dtype=bool))[0]) == 0
    assert len(exposed_faces(np.zeros((2, 2, 2), dtype=bool))[0]) == 0


def test_outside_the_grid_is_blocked():
    occ = single_block((5, 5, 5), (1, 2, 2))
    vox, nrm = np.array([[1, 2, 2]]), np.array([[-1, 0, 0]])  # centre (1, 2.5, 2.5)
    # camera inside the grid, 0.75 m away: seen
    assert seen_from(occ, RES, ORIGIN, Cam(), [0.25, 2.5, 2.5], 0.0, 0.0, vox, nrm)[0]
    # the same line extended outside the grid: the camera is in "blocked" space
    assert not seen_from(occ, RES, ORIGIN, Cam(), [-0.5, 2.5, 2.5], 0.0, 0.0, vox, nrm)[0]
    # a face on the grid boundary, looked at head on from outside: every other rule holds, the sight line does not
    occ = single_block((5, 5, 5), (4, 2, 2))
    vox, nrm = np.array([[4, 2, 2]]), np.array([[1, 0, 0]])  # centre (5, 2.5, 2.5), off-face point x = 5.25
    assert not seen_from(occ, RES, ORIGIN, Cam(), [6.5, 2.5, 2.5], math.pi, 0.0, vox, nrm)[0]
    assert not clear_line(occ, RES, ORIGIN, [6.5, 2.5, 2.5], [5.25, 2.5, 2.5])
    # the upper boundary of the box is outside (floor(5) = 5), the lower boundary inside
    empty = np.zeros((5, 5, 5), dtype=bool)
    assert not clear_line(empty, RES, ORIGIN, [5.0, 2.5, 2.5], [1.0, 2.5, 2.5])
    assert clear_line(empty, RES, ORIGIN, [0.0, 2.5, 2.5], [1.0, 2.5, 2.5])
    assert not clear_line(empty, RES, ORIGIN, [-1e-9, 2.5, 2.5], [1.0, 2.5, 2.5])


def test_clear_line_with_offset_origin_and_resolution():
    occ = np.zeros((4, 4, 4), dtype=bool)
    occ[1, 1, 1] = True  # cube [0.5, 1.0] x [-0.5, 0.0] x [1.5, 2.0] for origin (0, -1, 1), res 0.5
    o = np.array([0.0, -1.0, 1.0])
    assert not clear_line(occ, 0.5, o, [0.1, -0.25, 1.75], [1.9, -0.25, 1.75])
    assert clear_line(occ, 0.5, o, [0.1, 0.25, 1.75], [1.9, 0.25, 1.75])
    assert not clear_line(occ, 0.5, o, [0.1, 0.25, 1.75], [2.1, 0.25, 1.75])  # x = 2.1 is beyond the box (2.0)


def test_line_of_sight_on_cube_edges_and_grazing():
    occ = single_block()  # cube [2, 3]^3
    # Along the edge y = 3, z = 3: samples fall in the free row (., 3, 3); grazing.
    assert clear_line(occ, RES, ORIGIN, [0.5, 3.0, 3.0], [4.5, 3.0, 3.0])
    assert grazing(occ, RES, ORIGIN, [0.5, 3.0, 3.0], [4.5, 3.0, 3.0], 1e-6)
    # Along the edge y = 2, z = 2: floor puts the samples with 2 <= x < 3 into voxel (2, 2, 2); still only grazing.
    assert not clear_line(occ, RES, ORIGIN, [0.5, 2.0, 2.0], [4.5, 2.0, 2.0])
    assert grazing(occ, RES, ORIGIN, [0.5, 2.0, 2.0], [4.5, 2.0, 2.0], 1e-6)
    # Along the top face and along the grid floor: grazing.
    assert grazing(occ, RES, ORIGIN, [0.5, 2.5, 3.0], [4.5, 2.5, 3.0], 1e-6)
    assert grazing(occ, RES, ORIGIN, [0.5, 0.5, 0.0], [4.5, 0.5, 0.0], 1e-6)
    # Through the middle of the cube: enters, not grazing. Half a voxel above it: clear, not grazing.
    assert not grazing(occ, RES, ORIGIN, [0.5, 2.5, 2.5], [4.5, 2.5, 2.5], 1e-6)
    assert not grazing(occ, RES, ORIGIN, [0.5, 2.5, 3.5], [4.5, 2.5, 3.5], 1e-6)
    # 1 mm above the top face: grazing at tol 1 cm, not at tol 0.1 mm; 1 mm into it: grazing at 1 cm only.
    assert grazing(occ, RES, ORIGIN, [0.5, 2.5, 3.001], [4.5, 2.5, 3.001], 1e-2)
    assert not grazing(occ, RES, ORIGIN, [0.5, 2.5, 3.001], [4.5, 2.5, 3.001], 1e-4)
    assert grazing(occ, RES, ORIGIN, [0.5, 2.5, 2.999], [4.5, 2.5, 2.999], 1e-2)
    assert not grazing(occ, RES, ORIGIN, [0.5, 2.5, 2.999], [4.5, 2.5, 2.999], 1e-4)
    # A segment that starts outside the grid enters "blocked" space.
    assert not grazing(occ, RES, ORIGIN, [-0.5, 0.5, 0.5], [1.5, 0.5, 0.5], 1e-6)
    with pytest.raises(ValueError):
        grazing(occ, RES, ORIGIN, [0.5, 0.5, 0.5], [1.5, 0.5, 0.5], 1.0)


def test_seen_by_any_is_or_over_poses():
    occ = single_block()
    vox, nrm = six_faces()
    cam = Cam()
    # one pose in front of each of the -x, -y and +z faces
    positions = np.array([[0.5, 2.5, 2.5], [2.5, 0.5, 2.5], [2.5, 2.5, 4.5]])
    yaws = np.array([0.0, math.pi / 2, 0.0])
    tilts = np.array([0.0, 0.0, -math.pi / 2])
    got = seen_by_any(occ, RES, ORIGIN, cam, positions, yaws, tilts, vox, nrm)
    np.testing.assert_array_equal(got, [False, True, False, True, True, False])
    union = np.zeros(6, dtype=bool)
    for p, y, t in zip(positions, yaws, tilts):
        union |= seen_from(occ, RES, ORIGIN, cam, p, y, t, vox, nrm)
    np.testing.assert_array_equal(got, union)
    assert not seen_by_any(occ, RES, ORIGIN, cam, np.zeros((0, 3)), np.zeros(0), np.zeros(0), vox, nrm).any()


def random_world(seed):
    rng = np.random.default_rng(seed)
    occ = np.zeros((64, 64, 24), dtype=bool)
    occ[:, :, :2] = True  # sea bed
    for _ in range(40):  # piles
        x, y = rng.integers(2, 62, size=2)
        occ[x:x + 2, y:y + 2, :] = True
    occ[rng.random(occ.shape) < 0.01] = True
    return occ


def test_many_faces_and_poses_agree_with_pose_by_pose():
    occ = random_world(3)
    vox, nrm = exposed_faces(occ)
    rng = np.random.default_rng(4)
    sel = rng.choice(len(vox), size=min(10_000, len(vox)), replace=False)
    vox, nrm = vox[sel], nrm[sel]
    res, origin = 0.25, np.array([-8.0, -8.0, -5.0])
    m = 1000
    positions = origin + res * rng.uniform([0, 0, 2], [64, 64, 24], size=(m, 3))
    yaws = rng.uniform(-math.pi, math.pi, m)
    tilts = rng.uniform(-0.6, 0.3, m)
    got = seen_by_any(occ, res, origin, Cam(), positions, yaws, tilts, vox, nrm)
    assert got.any() and not got.all()
    union = np.zeros(len(vox), dtype=bool)
    for p, y, t in zip(positions[:50], yaws[:50], tilts[:50]):
        union |= seen_from(occ, res, origin, Cam(), p, y, t, vox, nrm)
    assert np.all(got[union])
    np.testing.assert_array_equal(union, seen_by_any(occ, res, origin, Cam(), positions[:50], yaws[:50],
                                                     tilts[:50], vox, nrm))


def test_clear_lines_batched_equals_one_by_one(monkeypatch):
    from inspection import independent_visibility as iv

    occ = random_world(5)
    rng = np.random.default_rng(6)
    res, origin = 0.25, np.array([-8.0, -8.0, -5.0])
    starts = origin + res * rng.uniform([0, 0, 0], [64, 64, 24], size=(300, 3))
    ends = starts + rng.normal(size=(300, 3)) * rng.uniform(0.01, 3.0, size=(300, 1))
    one = np.array([clear_line(occ, res, origin, s, e) for s, e in zip(starts, ends)])
    assert one.any() and not one.all()
    np.testing.assert_array_equal(iv.clear_lines(occ, res, origin, starts, ends), one)
    monkeypatch.setattr(iv, "_CHUNK_SAMPLES", 500)  # force many small chunks
    np.testing.assert_array_equal(iv.clear_lines(occ, res, origin, starts, ends), one)
