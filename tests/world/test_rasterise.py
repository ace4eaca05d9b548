"""Mesh voxelisation: every point of every triangle lies in a blocked voxel, at any resolution."""

import numpy as np
import pytest
import trimesh

from pierguard.world.importers import WaterModel, import_map
from pierguard.world.rasterise import rasterise_triangles, triangle_touches_cube


def _box_distance(points, half):
    """Distance of points (n, 3) to the cube [-half, half]^3."""
    return np.linalg.norm(np.maximum(np.abs(points) - half, 0.0), axis=1)


def test_triangle_cube_test_agrees_with_dense_sampling():
    rng = np.random.default_rng(11)
    u, v = np.meshgrid(np.linspace(0, 1, 121), np.linspace(0, 1, 121))
    keep = u + v <= 1
    u, v = u[keep], v[keep]
    touching = 0
    for _ in range(3000):
        tri = rng.normal(0, 1.0, size=(3, 3)) * rng.uniform(0.1, 2.0)
        samples = tri[0] + u[:, None] * (tri[1] - tri[0]) + v[:, None] * (tri[2] - tri[0])
        spacing = max(np.linalg.norm(tri[1] - tri[0]), np.linalg.norm(tri[2] - tri[0])) / 120
        nearest = _box_distance(samples, 0.5).min()
        touches = triangle_touches_cube(tri[0], tri[1], tri[2], 0.5)
        if touches:
            touching += 1
            assert nearest <= spacing * 1.5
        else:
            assert nearest > 0
    assert 300 < touching < 2700


def _surface_samples(mesh, count, seed):
    points, _ = trimesh.sample.sample_surface(mesh, count, seed=seed)
    return np.vstack([points, mesh.vertices, mesh.vertices[mesh.edges].mean(axis=1)])


@pytest.mark.parametrize("resolution", [0.4, 0.37, 0.3, 0.25, 0.1 + 0.2])
def test_every_surface_sample_of_an_imported_mesh_lies_in_a_blocked_voxel(tmp_path, resolution):
    rotation = trimesh.transformations.euler_matrix(0.3, -0.7, 1.1)
    meshes = {
        "wall.stl": trimesh.creation.box(extents=(6.0, 0.3, 3.2)),  # thin, axis aligned, faces on awkward planes
        "pile.stl": trimesh.creation.cylinder(radius=0.8, height=5.0, sections=24).apply_transform(rotation),
        "rock.obj": trimesh.creation.icosphere(subdivisions=2, radius=1.3).apply_translation((0.123, -0.456, 0.789)),
    }
    for name, mesh in meshes.items():
        mesh.export(tmp_path / name)
        grid = import_map(tmp_path / name, resolution, 0.5, water=WaterModel(seabed="none"))
        points = _surface_samples(mesh, 4000, seed=len(name))
        index = grid.world_to_index(points)
        assert grid.index_in_bounds(index).all()
        assert grid.occupancy[tuple(index.T)].all(), name
        # and a watertight mesh is solid inside
        inside = mesh.vertices.mean(axis=0)
        assert grid.occupancy[tuple(grid.world_to_index(inside))]


def test_no_plane_of_a_wall_is_lost_at_0_4_m(tmp_path):
    wall = trimesh.creation.box(extents=(0.3, 8.0, 6.0)).apply_translation((0.05, 0.0, 0.0))
    wall.export(tmp_path / "wall.stl")
    grid = import_map(tmp_path / "wall.stl", 0.4, 0.0, water=WaterModel(seabed="none"))
    inner = grid.occupancy[1:-1, 1:-1, 1:-1]
    # the wall separates x < 0 from x > 0.2 at every height and along its whole length
    assert inner.any(axis=0).all()


def test_rasterising_marks_exactly_the_touched_voxels_of_a_face_aligned_triangle():
    occupancy = np.zeros((4, 4, 4), bool)
    triangle = np.array([[[1.0, 1.0, 2.0], [3.0, 1.0, 2.0], [1.0, 3.0, 2.0]]])  # on the plane between k = 1 and 2
    added = rasterise_triangles(triangle, occupancy)
    expected = np.zeros((4, 4, 4), bool)
    for i in range(4):
        for j in range(4):
            # the closed square [i, i+1] x [j, j+1] meets x, y >= 1, x + y <= 4 at (max(i, 1), max(j, 1)) if anywhere
            expected[i, j, 1:3] = max(i, 1) + max(j, 1) <= 4  # and the plane z = 2 touches layers 1 and 2
    assert added == 26 == int(expected.sum())
    assert np.array_equal(occupancy, expected)
