"""The camera model against hand-computed cases: a wall at known range and angle."""

import numpy as np
import pytest

from pierguard.collision.safemap import SafeMap
from pierguard.inspection.camera import Camera, CameraError, in_view, optical_axes, seen
from pierguard.world.grid import OccupancyGrid

CAMERA = Camera(horizontal_fov=80.0, vertical_fov=64.0, min_range=0.5, max_range=2.0, max_incidence=60.0)  # 2 m: hand figures
FACING_WEST = np.array([-1.0, 0.0, 0.0])


def wall_points(x, ys, zs):
    y, z = np.meshgrid(ys, zs, indexing="ij")
    centres = np.column_stack([np.full(y.size, x), y.ravel(), z.ravel()])
    return centres, np.broadcast_to(FACING_WEST, centres.shape)


def test_axes_are_orthonormal_and_tilt_looks_up():
    forward, right, up = (a[0] for a in optical_axes(np.array([0.3]), np.array([0.4])))
    np.testing.assert_allclose(np.array([forward, right, up]) @ np.array([forward, right, up]).T, np.eye(3), atol=1e-12)
    assert forward[2] == pytest.approx(np.sin(0.4)) and up[2] > 0


def test_a_wall_ahead_is_seen_inside_the_field_of_view_only():
    # Camera at the origin facing +x, a wall at x = 1.5 m facing it.
    ys = np.linspace(-2.0, 2.0, 81)
    centres, normals = wall_points(1.5, ys, [0.0])
    visible = in_view(CAMERA, np.zeros(3), 0.0, 0.0, centres, normals)
    # Half-width at 1.5 m: 1.5 tan 40 = 1.2586 m; the 2 m range cuts at sqrt(4 - 2.25) = 1.3229 m.
    np.testing.assert_array_equal(visible, np.abs(ys) <= 1.5 * np.tan(np.radians(40)) + 1e-12)
    centres, normals = wall_points(1.5, [0.0], np.linspace(-2, 2, 81))
    visible = in_view(CAMERA, np.zeros(3), 0.0, 0.0, centres, normals)
    np.testing.assert_array_equal(visible, np.abs(centres[:, 2]) <= 1.5 * np.tan(np.radians(32)) + 1e-12)


@pytest.mark.parametrize("distance, expected", [(0.49, False), (0.5, True), (1.99, True), (2.01, False)])
def test_range_limits(distance, expected):
    centres, normals = wall_points(distance, [0.0], [0.0])
    assert in_view(CAMERA, np.zeros(3), 0.0, 0.0, centres, normals)[0] == expected


@pytest.mark.parametrize("angle, expected", [(59.0, True), (61.0, False)])
def test_incidence_limit_on_a_turned_wall(angle, expected):
    # The element straight ahead at 1 m, its normal turned `angle` degrees away from the camera.
    a = np.radians(angle)
    normal = np.array([[-np.cos(a), np.sin(a), 0.0]])
    assert in_view(CAMERA, np.zeros(3), 0.0, 0.0, np.array([[1.0, 0.0, 0.0]]), normal)[0] == expected


def test_behind_and_backfacing_elements_are_not_seen():
    centres = np.array([[-1.0, 0, 0], [1.0, 0, 0]])
    normals = np.array([[1.0, 0, 0], [1.0, 0, 0]])  # the first faces the camera but is behind; the second faces away
    assert not in_view(CAMERA, np.zeros(3), 0.0, 0.0, centres, normals).any()


def test_a_pillar_in_between_blocks_the_sight_line():
    occupancy = np.zeros((10, 10, 4), dtype=bool)
    occupancy[8, :, :] = True      # a wall: its west faces at x = 4 m
    occupancy[5, 4, :] = True      # a pillar at x 2.5-3 m, y 2-2.5 m
    grid = OccupancyGrid(occupancy, 0.5)
    sight = SafeMap(grid, 0.0)
    centres, normals = wall_points(4.0, [2.25, 3.25], [1.25])
    visible = seen(Camera(max_range=3.0), sight, np.array([1.75, 2.25, 1.25]), 0.0, 0.0, centres, normals, normals, 0.5)
    np.testing.assert_array_equal(visible, [False, True])


@pytest.mark.parametrize("options, message", [
    ({"horizontal_fov": 0.0}, "strictly between 0 and 180"), ({"vertical_fov": 181.0}, "strictly between 0 and 180"),
    ({"min_range": 2.0, "max_range": 1.0}, "min_range < max_range"), ({"max_incidence": 0.0}, "max incidence"),
])
def test_bad_cameras_are_refused(options, message):
    with pytest.raises(CameraError, match=message):
        Camera(**options)


def test_camera_from_toml(tmp_path):
    (tmp_path / "cam.toml").write_text("horizontal_fov = 90\nmax_range = 3.5\n")
    assert Camera.from_toml(tmp_path / "cam.toml") == Camera(horizontal_fov=90.0, max_range=3.5)
    (tmp_path / "bad.toml").write_text("zoom = 2\n")
    with pytest.raises(CameraError, match="unknown camera key 'zoom'"):
        Camera.from_toml(tmp_path / "bad.toml")
