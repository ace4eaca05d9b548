import numpy as np
import pytest
import trimesh

from pierguard.errors import MapFormatError
from pierguard.world.importers import bin_points, import_map, read_points


def test_binning_counts_points_per_voxel():
    points = np.array([[0.1, 0.1, 0.1], [0.2, 0.3, 0.4], [0.3, 0.2, 0.1], [1.6, 0.1, 0.1]])
    grid = bin_points(points, 0.5, 0.0, min_points=2)
    assert grid.origin.tolist() == [-0.4, -0.4, -0.4]
    assert grid.shape == (5, 3, 3)
    assert np.argwhere(grid.occupancy).tolist() == [[1, 1, 1]]
    assert bin_points(points, 0.5, 0.0).occupancy.sum() == 2
    assert bin_points(points, 0.5, 0.0).metadata["clearance"] == 0.0


def test_clearance_pads_the_box():
    grid = bin_points(np.array([[0.0, 0.0, 0.0], [2.0, 1.0, 1.0]]), 0.5, 1.0)
    lo, hi = grid.bounds
    assert lo.tolist() == [-1.5, -1.5, -1.5] and (hi >= np.array([3.5, 2.5, 2.5])).all()


@pytest.mark.parametrize("suffix", [".xyz", ".csv", ".pcd", ".ply"])
def test_every_point_format_reads_the_same_points(tmp_path, suffix):
    points = np.random.default_rng(1).uniform(-3, 3, size=(50, 3)).round(4)
    path = tmp_path / f"cloud{suffix}"
    if suffix == ".xyz":
        np.savetxt(path, points)
    elif suffix == ".csv":
        np.savetxt(path, points, delimiter=",", header="x,y,z", comments="")
    elif suffix == ".pcd":
        header = ("# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
                  f"WIDTH {len(points)}\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS {len(points)}\nDATA binary\n")
        path.write_bytes(header.encode() + points.astype("<f4").tobytes())
    else:
        trimesh.PointCloud(points).export(path)
    np.testing.assert_allclose(read_points(path), points, atol=1e-4)


def test_ascii_pcd(tmp_path):
    path = tmp_path / "a.pcd"
    path.write_text("VERSION 0.7\nFIELDS x y z intensity\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\n"
                    "WIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA ascii\n1 2 3 9\n4 5 6 9\n")
    assert read_points(path).tolist() == [[1, 2, 3], [4, 5, 6]]


def test_watertight_mesh_is_filled_and_open_shell_is_a_surface(tmp_path):
    pile = trimesh.creation.cylinder(radius=1.0, height=4.0, sections=32)
    pile.export(tmp_path / "pile.stl")
    solid = import_map(tmp_path / "pile.stl", 0.25, 0.5)
    assert solid.metadata["filled"] is True
    centre = solid.world_to_index(np.array([0.0, 0.0, 0.0]))
    assert solid.occupancy[tuple(centre)]
    volume = solid.occupancy.sum() * 0.25**3
    assert np.pi * 4.0 <= volume <= np.pi * 1.25**2 * 4.5
    shell = trimesh.Trimesh(pile.vertices, pile.faces[pile.face_normals[:, 0] > 0.1])
    shell.export(tmp_path / "shell.obj")
    surface = import_map(tmp_path / "shell.obj", 0.25, 0.5)
    assert surface.metadata["filled"] is False and 0 < surface.occupancy.sum() < solid.occupancy.sum() / 2


def test_bad_inputs(tmp_path):
    cloud = tmp_path / "nan.xyz"
    cloud.write_text("0 0 0\n1 nan 0\n2 2 2\n")
    with pytest.raises(MapFormatError, match="1 points have NaN"):
        import_map(cloud, 0.5, 0.5)
    fake = tmp_path / "fake.stl"
    fake.write_text("this is not a mesh")
    with pytest.raises(MapFormatError, match="fake.stl"):
        import_map(fake, 0.5, 0.5)
    empty = tmp_path / "empty.xyz"
    empty.write_text("")
    with pytest.raises(MapFormatError, match="empty"):
        import_map(empty, 0.5, 0.5)
    box = trimesh.creation.box()
    fin = trimesh.Trimesh(np.vstack([box.vertices, [[0.0, 0.0, 3.0]]]),
                          np.vstack([box.faces, [[box.edges[0][0], box.edges[0][1], 8]]]), process=False)
    fin.export(tmp_path / "fin.obj")
    with pytest.raises(MapFormatError, match="non-manifold"):
        import_map(tmp_path / "fin.obj", 0.5, 0.5)
    with pytest.raises(MapFormatError, match="MB cap"):
        bin_points(np.array([[0.0, 0.0, 0.0], [100.0, 100.0, 100.0]]), 0.01, 0.5, max_memory_mb=100)
    with pytest.raises(MapFormatError, match="resolution"):
        bin_points(np.zeros((2, 3)), 0.0, 0.5)


def _octree(tmp_path):
    import pyoctomap

    tree = pyoctomap.OcTree(0.5)
    for point in [(0.1, 0.1, 0.1), (1.2, 0.3, 0.3)]:
        tree.updateNode(np.array(point), True)
    tree.updateNode(np.array((0.6, 0.1, 0.1)), False)
    assert tree.writeBinary(str(tmp_path / "t.bt")) and tree.write(str(tmp_path / "t.ot"))
    return tmp_path / "t.bt", tmp_path / "t.ot"


@pytest.mark.parametrize("which", [0, 1])
def test_octomap_leaves_and_unknown_space(tmp_path, which):
    path = _octree(tmp_path)[which]
    safe = import_map(path, 0.25, 0.0)
    assert safe.shape == (8, 4, 4) and safe.origin.tolist() == [-0.25, -0.25, -0.25]
    column = safe.occupancy[:, 1, 1]
    assert column.tolist() == [True, True, True, False, False, True, True, True]
    assert safe.occupancy[:, 3, 3].all() and safe.metadata["unknown"] == "occupied"
    open_water = import_map(path, 0.25, 0.0, unknown="free")
    assert open_water.occupancy[:, 1, 1].tolist() == [False, True, True, False, False, True, True, False]
    assert not open_water.occupancy[:, 3, 3].any()


def test_bad_octomaps(tmp_path):
    fake = tmp_path / "fake.bt"
    fake.write_text("garbage")
    with pytest.raises(MapFormatError, match="not a readable OctoMap"):
        import_map(fake, 0.5, 0.5)
    with pytest.raises(MapFormatError, match="--unknown"):
        import_map(_octree(tmp_path)[0], 0.5, 0.5, unknown="maybe")


def test_collada_and_moving_ai_import(tmp_path):
    trimesh.creation.box(extents=(1.0, 1.0, 1.0)).export(tmp_path / "box.dae")
    box = import_map(tmp_path / "box.dae", 0.25, 0.0)
    assert box.metadata["filled"] is True and box.occupancy.sum() == 125
    (tmp_path / "m.3dmap").write_text("voxel 4 3 2\n1 2 0\n")
    grid = import_map(tmp_path / "m.3dmap", 0.5, 0.5)
    assert grid.shape == (4, 3, 2) and grid.resolution == 1.0 and np.argwhere(grid.occupancy).tolist() == [[1, 2, 0]]


def test_mesh_without_faces_is_refused(tmp_path):
    (tmp_path / "empty.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\n")
    with pytest.raises(MapFormatError, match="empty.obj"):
        import_map(tmp_path / "empty.obj", 0.5, 0.5)
