import json

import numpy as np
import pytest

from pierguard.mission.formats import EXPORTERS
from pierguard.world.grid import OccupancyGrid
from pierguard.world.io import load_map, save_grid

from cli_helpers import one_line_error, run


@pytest.fixture
def planned(monkeypatch, capsys, tmp_path):
    occ = np.zeros((10, 10, 10), bool)
    occ[5, :, :7] = True
    raw = save_grid(OccupancyGrid(occ, 1.0), tmp_path / "pier.npz")
    code, _, _ = run(monkeypatch, capsys, "georef", raw, "--lat", 48.3904, "--lon", -4.4861, "-o", tmp_path / "geo.npz")
    assert code == 0 and load_map(tmp_path / "geo.npz").metadata["geo_origin"]["surface_z"] == 10.0
    code, _, _ = run(monkeypatch, capsys, "plan", tmp_path / "geo.npz", "--start", 1.5, 1.5, 1.5, "--goal", 8.5, 1.5, 1.5,
                     "--clearance", 0, "-o", tmp_path / "plan.json")
    assert code == 0
    return tmp_path


@pytest.mark.parametrize("fmt, name", [(name, "m" + e.suffixes[0] if e.suffixes[0] else "bag") for name, e in EXPORTERS.items()])
def test_export_every_format(monkeypatch, capsys, planned, fmt, name):
    code, out, _ = run(monkeypatch, capsys, "export", planned / "plan.json", "--format", fmt, "-o", planned / name)
    assert code == 0 and "wrote" in out and (planned / name).exists()


def test_wpl_depths_follow_the_map_surface(monkeypatch, capsys, planned):
    run(monkeypatch, capsys, "export", planned / "plan.json", "--format", "wpl", "-o", planned / "m.waypoints")
    plan = json.loads((planned / "plan.json").read_text())
    rows = [line.split("\t") for line in (planned / "m.waypoints").read_text().splitlines()[1:]]
    # One NAV item a waypoint, but none for a waypoint within 0.1 m of the stop before it (no leg that short).
    stops = [plan["path"][0]]
    for point in plan["path"][1:]:
        if np.linalg.norm(np.subtract(point, stops[-1])) >= 0.1:
            stops.append(point)
    assert [float(r[10]) for r in rows[1:]] == pytest.approx([z - 10.0 for _, _, z in stops], abs=0.005)
    assert float(rows[1][8]) == pytest.approx(48.3904 + 1.5 / 111_200, abs=1e-6)


def test_export_errors_are_one_line(monkeypatch, capsys, tmp_path, planned):
    code, _, err = run(monkeypatch, capsys, "export", tmp_path / "none.json", "--format", "csv", "-o", tmp_path / "x.csv")
    assert code == 2 and "plan file not found" in err
    (tmp_path / "bad.json").write_text("{not json")
    code, _, err = run(monkeypatch, capsys, "export", tmp_path / "bad.json", "--format", "csv", "-o", tmp_path / "x.csv")
    assert code == 2 and "not a plan JSON" in err and len(err.strip().splitlines()) == 1
    local = json.loads((planned / "plan.json").read_text())
    local.pop("geo_origin")
    (tmp_path / "local.json").write_text(json.dumps(local))
    code, _, err = run(monkeypatch, capsys, "export", tmp_path / "local.json", "--format", "wpl", "-o", tmp_path / "x.wpl")
    assert code == 2 and "needs a geo origin" in err and not (tmp_path / "x.wpl").exists()
    code, _, err = run(monkeypatch, capsys, "export", tmp_path / "local.json", "--format", "wpl", "-o", tmp_path / "x.wpl", "--lat", 91, "--lon", 0)
    assert code == 2 and "latitude" in err
    code, _, _ = run(monkeypatch, capsys, "export", tmp_path / "local.json", "--format", "wpl", "-o", tmp_path / "x.wpl", "--lat", 10, "--lon", 20)
    assert code == 0 and (tmp_path / "x.wpl").exists()


def test_missing_extra_is_named(monkeypatch, capsys, planned):
    import builtins

    real_import = builtins.__import__

    def no_pymap3d(name, *args, **kwargs):
        if name == "pymap3d":
            raise ModuleNotFoundError("No module named 'pymap3d'", name="pymap3d")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_pymap3d)
    code, _, err = run(monkeypatch, capsys, "export", planned / "plan.json", "--format", "wpl", "-o", planned / "m.wpl")
    assert code == 2 and "pip install 'pierguard[io]'" in err and "Traceback" not in err


def test_view_writes_html_and_png(monkeypatch, capsys, planned):
    code, _, _ = run(monkeypatch, capsys, "plan", planned / "geo.npz", "--start", 1.5, 1.5, 1.5, "--goal", 8.5, 1.5, 1.5,
                     "--clearance", 0, "--trees", "-o", planned / "treed.json")
    assert code == 0 and len(json.loads((planned / "treed.json").read_text())["trees"]) == 2
    code, out, _ = run(monkeypatch, capsys, "view", planned / "geo.npz", "--plan", planned / "treed.json", "--heuristic",
                       "-o", planned / "view.html", "--png", planned / "view.png")
    assert code == 0 and "wrote" in out
    html = (planned / "view.html").read_text()
    assert all(f'"name":"{n}"' in html for n in ("obstacles", "heuristic region", "tree 1", "tree 2", "path"))
    assert (planned / "view.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    code, _, err = run(monkeypatch, capsys, "view", planned / "geo.npz", "--heuristic", "-o", planned / "v.html")
    assert code == 2 and "--heuristic needs --plan" in err
    code, _, err = run(monkeypatch, capsys, "view", planned / "geo.npz", "-o", planned / "v.txt")
    assert code == 2 and ".html" in err and not (planned / "v.txt").exists()


def test_import_a_scan_then_plan_on_it(monkeypatch, capsys, tmp_path):
    rng = np.random.default_rng(3)
    piles = [rng.normal([x, 0.0, 0.0], [0.15, 0.15, 1.5], size=(400, 3)) for x in (2.0, 4.0)]
    seabed = np.column_stack([rng.uniform(0, 6, 800), rng.uniform(-2, 2, 800), np.full(800, -4.0)])
    noise = rng.uniform([0, -2, -4], [6, 2, 4], size=(5, 3))
    cloud = tmp_path / "scan.xyz"
    np.savetxt(cloud, np.vstack(piles + [seabed, noise]))
    code, out, _ = run(monkeypatch, capsys, "import", cloud, "-o", tmp_path / "scan.npz", "--resolution", 0.25,
                       "--min-points", 2)
    grid = load_map(tmp_path / "scan.npz")
    assert code == 0 and "wrote" in out and grid.metadata["min_points"] == 2 and grid.resolution == 0.25
    code, out, err = run(monkeypatch, capsys, "plan", tmp_path / "scan.npz", "--start", 0.8, 0.0, 0.0, "--goal", 5.2, 0.0, 0.0,
                         "--clearance", 0.3, "--json")
    assert code == 0 and json.loads(out)["status"] == "solved", err
    (tmp_path / "bad.pcd").write_text("not a point cloud")
    code, _, err = run(monkeypatch, capsys, "import", tmp_path / "bad.pcd", "-o", tmp_path / "bad.npz")
    assert code == 2 and "bad.pcd" in err and not (tmp_path / "bad.npz").exists()


def test_an_output_never_replaces_its_own_input(monkeypatch, capsys, planned):
    plan, grid_path = planned / "plan.json", planned / "geo.npz"
    before, map_before = plan.read_bytes(), grid_path.read_bytes()
    code, _, err = run(monkeypatch, capsys, "export", plan, "--format", "json", "-o", plan)
    assert "is the input this command reads" in one_line_error(code, err)
    code, _, err = run(monkeypatch, capsys, "georef", grid_path, "--lat", 22.3, "--lon", 114.2, "-o", grid_path)
    assert "is the input this command reads" in one_line_error(code, err)
    code, _, err = run(monkeypatch, capsys, "crop", grid_path, "--lo", 0, 0, 0, "--shape", 4, 4, 4, "-o",
                       grid_path.parent / "." / grid_path.name)
    assert "is the input this command reads" in one_line_error(code, err)
    assert plan.read_bytes() == before and grid_path.read_bytes() == map_before
