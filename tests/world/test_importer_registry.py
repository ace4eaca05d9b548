"""Every importer in the registry round-trips its sample file, and the dispatch reads a file once."""

import builtins
import io

import numpy as np
import pytest
import trimesh

from pierguard.errors import MapFormatError
from pierguard.world.formats import IMPORTERS, MAP_FORMATS, MapFormat, MapSource, find_format
from pierguard.world.grid import OccupancyGrid
from pierguard.world.importers import WaterModel, import_map
from pierguard.world.io import load_map, save_grid
from pierguard.world.movingai import write_3dmap

BOX = trimesh.creation.box(extents=(1.0, 1.0, 1.0))
POINTS = np.array([[x, y, 0.0] for x in np.arange(0.05, 2.0, 0.1) for y in np.arange(0.05, 1.0, 0.1)])


def voxels():
    occ = np.zeros((4, 3, 2), bool)
    occ[1, 2, 0] = occ[3, 0, 1] = True
    return OccupancyGrid(occ, 1.0)


def write_pcd(path):
    header = ("VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
              f"WIDTH {len(POINTS)}\nHEIGHT 1\nPOINTS {len(POINTS)}\nDATA binary\n")
    path.write_bytes(header.encode() + POINTS.astype("<f4").tobytes())


WRITERS = {
    "npz": lambda path: save_grid(voxels(), path),
    "3dmap": lambda path: write_3dmap(voxels(), path),
    "mesh": lambda path: BOX.export(path),
    "ply-mesh": lambda path: BOX.export(path),
    "ply-cloud": lambda path: trimesh.PointCloud(POINTS).export(path),
    "pcd": write_pcd,
    "xyz": lambda path: np.savetxt(path, POINTS),
    "csv": lambda path: np.savetxt(path, POINTS, delimiter=",", header="x,y,z", comments=""),
}
"""How to write a sample file for each importer (a new importer adds its own)."""


def octomap_sample(path):
    import pyoctomap

    tree = pyoctomap.OcTree(0.5)
    tree.updateNode(np.array((0.25, 0.25, 0.25)), True)
    assert (tree.writeBinary if path.suffix == ".bt" else tree.write)(str(path))


WRITERS["octomap"] = octomap_sample
CASES = [(name, suffix) for name, spec in MAP_FORMATS.items() for suffix in spec.suffixes]


def check(spec, grid):
    """What the sample holds, read back: the voxels exactly, a filled box, a plane of points, one leaf."""
    if spec.kind == "map":
        assert np.array_equal(grid.occupancy, voxels().occupancy) and grid.resolution == 1.0
    elif spec.kind == "mesh":
        assert grid.metadata["filled"] is True and grid.occupancy.all()  # 4^3 voxels of the box in a blocked shell
    elif spec.kind == "cloud":
        assert grid.occupancy[1:-1, 1:-1, 1:-1].sum() == 8 * 4
    else:
        assert grid.occupancy[tuple(grid.world_to_index(np.array([0.25, 0.25, 0.25])))]


def test_every_importer_has_a_sample_here():
    assert set(WRITERS) == set(MAP_FORMATS) and IMPORTERS is MAP_FORMATS


@pytest.mark.parametrize("name, suffix", CASES)
def test_every_importer_round_trips_its_sample_file(tmp_path, name, suffix):
    path = tmp_path / f"sample{suffix}"
    WRITERS[name](path)
    spec = MAP_FORMATS[name]
    assert find_format(MapSource(path)) is spec
    grid = import_map(path, 0.25, 0.0, water=WaterModel(seabed="none"))
    check(spec, grid)
    if spec.kind == "map":
        assert np.array_equal(load_map(path).occupancy, grid.occupancy)


@pytest.mark.parametrize("name, suffix", [c for c in CASES if MAP_FORMATS[c[0]].kind != "octomap"])
def test_the_dispatch_opens_a_file_once(tmp_path, monkeypatch, name, suffix):
    path = tmp_path / f"sample{suffix}"
    WRITERS[name](path)
    opened = []
    for module in (builtins, io):
        real = module.open

        def counting(file, *args, _real=real, **kwargs):
            if str(file) == str(path):
                opened.append(file)
            return _real(file, *args, **kwargs)

        monkeypatch.setattr(module, "open", counting)
    import_map(path, 0.25, 0.0, water=WaterModel(seabed="none"))
    assert len(opened) == 1


def test_a_ply_is_a_mesh_or_a_cloud_by_its_header(tmp_path):
    BOX.export(tmp_path / "mesh.ply")
    trimesh.PointCloud(POINTS).export(tmp_path / "cloud.ply")
    assert find_format(MapSource(tmp_path / "mesh.ply")).name == "ply-mesh"
    assert find_format(MapSource(tmp_path / "cloud.ply")).name == "ply-cloud"


def test_a_new_importer_is_one_entry(tmp_path):
    def read_grid_text(source, **_):
        return OccupancyGrid(np.array([[[c == "#" for c in source.data.decode().strip()]]]), 1.0)

    (tmp_path / "row.grid").write_text("#..#\n")
    with pytest.raises(MapFormatError, match="unknown map type .grid"):
        import_map(tmp_path / "row.grid", 1.0, 0.0)
    with MAP_FORMATS.temporarily(MapFormat("grid-text", "one row of voxels as # and .", (".grid",), "map",
                                           read_grid_text)):
        assert import_map(tmp_path / "row.grid", 1.0, 0.0).occupancy.ravel().tolist() == [True, False, False, True]
        assert load_map(tmp_path / "row.grid").shape == (1, 1, 4)
    assert "grid-text" not in MAP_FORMATS


def test_a_ply_mesh_s_vertices_are_its_points_and_an_unended_header_is_a_mesh_s(tmp_path):
    from pierguard.world.formats import _ply_has_faces
    from pierguard.world.pointclouds import read_points

    BOX.export(tmp_path / "mesh.ply")
    assert np.allclose(np.sort(read_points(tmp_path / "mesh.ply"), axis=0), np.sort(np.asarray(BOX.vertices), axis=0))
    head = b"ply\nformat ascii 1.0\n" + b"comment a long header\n" * 4000  # no end_header within the head read
    assert _ply_has_faces(head) and not _ply_has_faces(b"ply\nformat ascii 1.0\nelement vertex 3\nend_header\n")
    with pytest.raises(MapFormatError, match="hold no point cloud"):
        BOX.export(tmp_path / "mesh.stl")
        read_points(tmp_path / "mesh.stl")
