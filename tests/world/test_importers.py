import numpy as np
import pytest
import trimesh

from pierguard.errors import MapFormatError, ResourceLimitError
from pierguard.world.importers import WaterModel, bin_points, import_map
from pierguard.world.pointclouds import read_points


def test_binning_counts_points_per_voxel_inside_a_blocked_shell():
    points = np.array([[0.1, 0.1, 0.1], [0.2, 0.3, 0.4], [0.3, 0.2, 0.1], [1.6, 0.1, 0.4]])
    grid = bin_points(points, 0.5, 0.0, min_points=2, water=WaterModel(seabed="none"))
    # water box [0.1, 1.6] x [0.1, 0.3] x [0.1, 0.4]: 3 x 1 x 1 voxels inside a one-voxel shell
    assert np.allclose(grid.origin, [-0.4, -0.4, -0.4]) and grid.shape == (5, 3, 3)
    shell = np.ones(grid.shape, bool)
    shell[1:-1, 1:-1, 1:-1] = False
    assert np.array_equal(grid.occupancy & ~shell, np.zeros(grid.shape, bool) | _one(grid.shape, (1, 1, 1)))
    assert grid.occupancy[shell].all()
    assert bin_points(points, 0.5, 0.0).occupancy[1:-1, 1:-1, 1:-1].sum() == 3  # the empty column takes a seabed
    assert bin_points(points, 0.5, 0.0).metadata["clearance"] == 0.0


def _one(shape, index):
    out = np.zeros(shape, bool)
    out[index] = True
    return out


def test_the_seabed_fills_each_column_below_its_lowest_return():
    # interior voxels span x [0.3, 0.8), [0.8, 1.3), [1.3, 1.8] and z [0.2, 0.7) ... [2.2, 2.7]
    # seabed returns at z = 0.2 under x < 1.3 and z = 1.2 beyond; a pile return high up at x = 0.3
    points = np.array([[0.3, 0.3, 0.2], [0.8, 0.3, 0.2], [1.5, 0.3, 1.2], [1.8, 0.3, 1.2], [0.3, 0.3, 2.7]])
    grid = bin_points(points, 0.5, 0.5)
    inner = grid.occupancy[1:-1, 1:-1, 1:-1]
    assert inner.shape == (3, 1, 5)
    assert inner[:, 0, :].astype(int).tolist() == [
        [1, 0, 0, 0, 1],  # pile return stays, water below it down to the seabed
        [1, 0, 0, 0, 0],
        [1, 1, 1, 0, 0],
    ]
    assert grid.metadata["seabed"] == "lowest"


def test_a_seabed_fill_reaching_high_is_warned_about():
    # a deck seen from above and no seabed: the fill would block the water column under it
    deck = np.array([[x, y, 4.0] for x in np.arange(0.5, 4, 1.0) for y in np.arange(0.5, 4, 1.0)] + [[0.5, 0.5, 0.5]])
    notes = []
    grid = bin_points(deck, 1.0, 0.5, warn=notes.append)
    assert notes == ["the seabed fill blocked 8 of 9 columns up to more than half the map's height: "
                     "if the data shows no seabed there, import with --seabed none"]
    assert grid.occupancy[1:-1, 1:-1, 1:-1].sum() == 8 * 4 + 2  # filled columns, and the seabed and deck of the other
    notes.clear()
    bin_points(deck, 1.0, 0.5, water=WaterModel(seabed="none"), warn=notes.append)
    assert notes == []


def test_columns_without_data_take_the_nearest_seabed():
    points = np.array([[0.5, 0.5, 1.5], [3.9, 0.5, 0.5], [3.9, 0.5, 3.4]])
    inner = bin_points(points, 1.0, 0.5).occupancy[1:-1, 1:-1, 1:-1]
    assert inner[:, 0, :].astype(int).tolist() == [[1, 1, 0], [1, 1, 0], [1, 0, 0], [1, 0, 1]]


def test_the_surface_blocks_what_is_above_it_and_extends_the_box():
    points = np.array([[0.0, 0.0, 0.0], [1.0, 1.0, 1.0]])
    grid = bin_points(points, 0.5, 0.0, water=WaterModel(seabed="none", surface_z=2.2))
    assert grid.metadata["surface_z"] == 2.2 and grid.metadata["water_box"][1][2] == 2.2
    tops = grid.origin[2] + 0.5 * (np.arange(grid.shape[2]) + 1)
    assert grid.occupancy[:, :, tops > 2.2].all()
    assert not grid.occupancy[1, 2, tops <= 2.2][1:].any()
    with pytest.raises(MapFormatError, match="--surface-z -3 m lies outside the map's height range 0 .. 1 m"):
        bin_points(points, 0.5, 0.0, water=WaterModel(surface_z=-3.0))


def test_bounds_say_where_the_water_is():
    points = np.array([[0.5, 0.5, 0.5], [9.0, 9.0, 9.0]])
    water = WaterModel(seabed="none", bounds=np.array([[0, 0, 0], [4, 4, 4.0]]))
    grid = bin_points(points, 1.0, 0.0, water=water)
    assert grid.shape == (6, 6, 6) and grid.origin.tolist() == [-1.0, -1.0, -1.0]
    assert grid.occupancy[1:-1, 1:-1, 1:-1].sum() == 1 and grid.occupancy[1, 1, 1]
    with pytest.raises(MapFormatError, match="no point lies inside --bounds"):
        bin_points(points[1:], 1.0, 0.0, water=water)
    with pytest.raises(MapFormatError, match="--bounds must be six"):
        WaterModel(bounds=np.array([[0, 0, 0], [4, -4, 4.0]]))


def test_a_min_points_filter_that_leaves_nothing_is_refused():
    with pytest.raises(MapFormatError, match="no voxel holds 1000 points at 0.5 m: the map would be empty; "
                                             "lower --min-points \\(the fullest voxel holds 2\\)"):
        bin_points(np.array([[0.1, 0.1, 0.1], [0.2, 0.2, 0.2], [3.0, 3.0, 3.0]]), 0.5, 0.0, min_points=1000)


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
    solid = import_map(tmp_path / "pile.stl", 0.25, 0.5, water=WaterModel(seabed="none"))
    assert solid.metadata["filled"] is True
    centre = solid.world_to_index(np.array([0.0, 0.0, 0.0]))
    assert solid.occupancy[tuple(centre)]
    # every voxel touching the pile, no more: the true volume up to the pile grown by a voxel's half-diagonal
    volume = solid.occupancy[1:-1, 1:-1, 1:-1].sum() * 0.25**3
    assert np.pi * 4.0 <= volume <= np.pi * (1 + 0.25 * np.sqrt(2)) ** 2 * (4 + 2 * 0.25)
    shell = trimesh.Trimesh(pile.vertices, pile.faces[pile.face_normals[:, 0] > 0.1])
    shell.export(tmp_path / "shell.obj")
    notes = []
    surface = import_map(tmp_path / "shell.obj", 0.25, 0.5, water=WaterModel(seabed="none"), warn=notes.append)
    assert surface.metadata["filled"] is False
    assert 0 < surface.occupancy[1:-1, 1:-1, 1:-1].sum() < solid.occupancy[1:-1, 1:-1, 1:-1].sum() / 2
    assert notes == ["shell.obj: the mesh is not watertight (30 open edges); voxelised as a surface, its inside not filled"]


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
    with pytest.raises(ResourceLimitError, match="over the 100 MB memory cap"):
        bin_points(np.array([[0.0, 0.0, 0.0], [100.0, 100.0, 100.0]]), 0.01, 0.5, max_memory_mb=100)
    with pytest.raises(MapFormatError, match="--clearance must be a non-negative number of metres, got -1"):
        bin_points(np.zeros((2, 3)), 0.5, -1.0)
    with pytest.raises(MapFormatError, match="resolution"):
        bin_points(np.zeros((2, 3)), 0.0, 0.5)


def test_non_manifold_meshes_are_voxelised_as_surfaces_with_a_warning(tmp_path):
    box = trimesh.creation.box()
    fin = trimesh.Trimesh(np.vstack([box.vertices, [[0.0, 0.0, 3.0]]]),
                          np.vstack([box.faces, [[box.edges[0][0], box.edges[0][1], 8]]]), process=False)
    fin.export(tmp_path / "fin.obj")
    notes = []
    grid = import_map(tmp_path / "fin.obj", 0.25, 0.5, water=WaterModel(seabed="none"), warn=notes.append)
    assert notes == ["fin.obj: the mesh is non-manifold (1 edges shared by more than two faces); "
                     "voxelised as a surface, its inside not filled"]
    assert grid.metadata["filled"] is False
    assert grid.occupancy[tuple(grid.world_to_index(np.array([0.0, 0.0, 2.9])))]  # the fin's tip
    assert not grid.occupancy[tuple(grid.world_to_index(np.array([0.05, 0.05, 0.05])))]  # the box's inside stays open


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
    # leaves: occupied [0, 0.5]^3 and [1, 1.5] x [0, 0.5]^2, free [0.5, 1] x [0, 0.5]^2; the water box
    # reaches y = 1, where no leaf is: unknown space
    water = WaterModel(seabed="none", bounds=np.array([[0, 0, 0], [1.5, 1.0, 0.5]]))
    safe = import_map(path, 0.25, 0.0, water=water)
    assert safe.shape == (8, 6, 4) and safe.origin.tolist() == [-0.25, -0.25, -0.25]
    assert safe.occupancy[:, 1, 1].astype(int).tolist() == [1, 1, 1, 0, 0, 1, 1, 1]
    assert safe.occupancy[:, 3, 1].all() and safe.metadata["unknown"] == "occupied"
    open_water = import_map(path, 0.25, 0.0, unknown="free", water=water)
    assert open_water.occupancy[:, 1, 1].astype(int).tolist() == [1, 1, 1, 0, 0, 1, 1, 1]
    assert open_water.occupancy[:, 3, 1].astype(int).tolist() == [1, 0, 0, 0, 0, 0, 0, 1]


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
    assert box.metadata["filled"] is True and box.shape == (6, 6, 6) and box.occupancy.all()
    (tmp_path / "m.3dmap").write_text("voxel 4 3 2\n1 2 0\n")
    grid = import_map(tmp_path / "m.3dmap", 0.5, 0.5)
    assert grid.shape == (4, 3, 2) and grid.resolution == 1.0 and np.argwhere(grid.occupancy).tolist() == [[1, 2, 0]]


def test_mesh_without_faces_is_refused(tmp_path):
    (tmp_path / "empty.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\n")
    with pytest.raises(MapFormatError, match="empty.obj"):
        import_map(tmp_path / "empty.obj", 0.5, 0.5)
