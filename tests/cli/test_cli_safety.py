"""Bad input gets one line and exit 2, a crash its own code, and nothing unsafe is accepted silently."""

import json
import os
import signal
import subprocess
import sys

import numpy as np
import pytest

from pierguard.world.grid import OccupancyGrid
from pierguard.world.io import load_map, save_grid

from cli_helpers import run


def one_line_error(code, err, expected_code=2):
    lines = err.strip().splitlines()
    assert code == expected_code and len(lines) == 1 and lines[0].startswith("error: "), err
    assert "np." not in err and "array(" not in err and "Traceback" not in err and ".tmp" not in err
    return lines[0]


@pytest.fixture
def pier(tmp_path):
    occ = np.zeros((12, 10, 10), bool)
    occ[6, :, :6] = True  # a wall with room above it, below the surface's clearance
    return save_grid(OccupancyGrid(occ, 1.0), tmp_path / "pier.npz")


@pytest.fixture
def plan_file(monkeypatch, capsys, pier, tmp_path):
    code, _, err = run(monkeypatch, capsys, "plan", pier, "--start", 2.5, 4.5, 2.5, "--goal", 10.5, 4.5, 2.5,
                       "--clearance", 0.4, "-o", tmp_path / "plan.json")
    assert code == 0, err
    return tmp_path / "plan.json"


def test_found_tracebacks_are_one_line_errors(monkeypatch, capsys, pier, plan_file, tmp_path):
    points = ("--start", 2.5, 4.5, 2.5, "--goal", 10.5, 4.5, 2.5)
    np.savez(tmp_path / "h.npz", a=np.zeros(3))
    line = one_line_error(*run(monkeypatch, capsys, "plan", pier, *points, "--planner", "pierguard",
                               "--heuristic", tmp_path / "h.npz")[::2])
    assert "a heuristic is 'model', 'whole-map', 'corridor', an .onnx model or an .npy volume" in line
    line = one_line_error(*run(monkeypatch, capsys, "plan", pier, *points, "--target-cost", -5)[::2])
    assert line == "error: --target-cost must be a positive number of metres, got -5"
    line = one_line_error(*run(monkeypatch, capsys, "plan", pier, *points, "--planner", "rrt_star", "--heuristic", "corridor")[::2])
    assert line.startswith("error: --heuristic applies to the region planners (neural_rrt_star, pierguard")
    assert line.endswith("not rrt_star")
    line = one_line_error(*run(monkeypatch, capsys, "generate", "map1", "--resolution", 0, "-o", tmp_path / "g.npz")[::2])
    assert line == "error: --resolution must be a positive number of metres, got 0"
    assert not (tmp_path / "g.npz").exists()
    line = one_line_error(*run(monkeypatch, capsys, "generate", "jetty", "--length", 500, "--resolution", 0.02, "-o",
                               tmp_path / "g.npz")[::2])
    assert line.startswith("error: the scene (25400 x 1300 x 550 = ") and "over the 8,192 MB memory cap" in line
    line = one_line_error(*run(monkeypatch, capsys, "generate", "jetty", "--length", 900, "-o", tmp_path / "g.npz")[::2])
    assert line == "error: --length must lie in 20..500 m, got 900"
    assert not (tmp_path / "g.npz").exists()
    line = one_line_error(*run(monkeypatch, capsys, "georef", pier, "--lat", 1, "--lon", 2, "-o", tmp_path / "x.3dmap")[::2])
    assert "a geo-referenced map is written as .npz" in line and not (tmp_path / "x.3dmap").exists()
    line = one_line_error(*run(monkeypatch, capsys, "georef", pier, "--lat", 1, "--lon", 2, "--surface-z", 30, "-o",
                               tmp_path / "x.npz")[::2])
    assert line == "error: --surface-z 30 m lies outside the map's height range 0 .. 10 m"
    line = one_line_error(*run(monkeypatch, capsys, "export", plan_file, "--format", "wpl", "-o", tmp_path / "x.csv",
                               "--lat", 1, "--lon", 2)[::2])
    assert "a wpl mission is written as .waypoints or .wpl or .txt, not .csv" in line
    line = one_line_error(*run(monkeypatch, capsys, "dataset", "build", "--out", tmp_path / "ds", "--samples", 4,
                               "--jobs", -1)[::2])
    assert "--jobs must be 0 (all cores) or a positive number" in line
    line = one_line_error(*run(monkeypatch, capsys, "import", tmp_path / "scan.xyz", "-o", tmp_path / "i.npz")[::2])
    assert "file not found" in line


def test_bad_plans_are_refused_by_view_and_export(monkeypatch, capsys, pier, plan_file, tmp_path):
    plan = json.loads(plan_file.read_text())
    for name, change in {"nostart": lambda p: p.pop("start"), "nan": lambda p: p.update(goal=[1.0, float("nan"), 2.0])}.items():
        broken = dict(plan)
        change(broken)
        (tmp_path / f"{name}.json").write_text(json.dumps(broken))
        line = one_line_error(*run(monkeypatch, capsys, "view", pier, "--plan", tmp_path / f"{name}.json", "-o",
                                   tmp_path / "v.html")[::2])
        assert ("has no start" in line) if name == "nostart" else ("the goal is not finite" in line)
    other = save_grid(OccupancyGrid(np.zeros((12, 10, 8), bool), 1.0), tmp_path / "other.npz")
    line = one_line_error(*run(monkeypatch, capsys, "view", other, "--plan", plan_file, "-o", tmp_path / "v.html")[::2])
    assert "was made on another map" in line and not (tmp_path / "v.html").exists()
    far = dict(plan, path=[plan["path"][0], [1e300, 2.0, 2.0], plan["path"][-1]])
    (tmp_path / "far.json").write_text(json.dumps(far))
    line = one_line_error(*run(monkeypatch, capsys, "export", tmp_path / "far.json", "--format", "wpl", "-o",
                               tmp_path / "far.waypoints", "--lat", 1, "--lon", 2)[::2])
    assert line.endswith("far.json reaches outside this map: it was made on another one")
    assert not (tmp_path / "far.waypoints").exists()
    high = dict(plan, path=[plan["path"][0], [6.5, 4.5, 7.9], plan["path"][-1]], surface_z=7.5)
    (tmp_path / "high.json").write_text(json.dumps(high))
    line = one_line_error(*run(monkeypatch, capsys, "export", tmp_path / "high.json", "--format", "csv", "-o",
                               tmp_path / "high.csv")[::2])
    assert line == "error: waypoint 1 lies 0.400 m above the water surface (z = 7.5 m)"


def test_folders_given_as_files(monkeypatch, capsys, pier, tmp_path):
    points = ("--start", 2.5, 4.5, 2.5, "--goal", 10.5, 4.5, 2.5)
    line = one_line_error(*run(monkeypatch, capsys, "plan", pier, *points, "-o", tmp_path)[::2])
    assert "unknown output type" in line
    (tmp_path / "folder.json").mkdir()
    line = one_line_error(*run(monkeypatch, capsys, "plan", pier, *points, "-o", tmp_path / "folder.json")[::2])
    assert line == f"error: {tmp_path / 'folder.json'}: is a folder; give a file name to write"
    (tmp_path / "maps.npz").mkdir()
    line = one_line_error(*run(monkeypatch, capsys, "info", tmp_path / "maps.npz")[::2])
    assert line == f"error: {tmp_path / 'maps.npz'}: is a folder, not a map file"


def test_end_points_on_the_edge_above_the_surface_or_outside(monkeypatch, capsys, tmp_path):
    empty = save_grid(OccupancyGrid(np.zeros((6, 6, 6), bool), 1.0), tmp_path / "empty.npz")
    line = one_line_error(*run(monkeypatch, capsys, "plan", empty, "--start", 6, 3, 3, "--goal", 2, 2, 2)[::2])
    assert line == "error: start (6.000, 3.000, 3.000) m lies on the map's edge; the robot must stay inside the map"
    line = one_line_error(*run(monkeypatch, capsys, "astar", empty, "--start", 2, 2, 2, "--goal", 2, 2, 9)[::2])
    assert line == "error: goal (2.000, 2.000, 9.000) m lies outside the map [0, 0, 0] - [6, 6, 6]"
    surfaced = save_grid(OccupancyGrid(np.zeros((6, 6, 6), bool), 1.0).with_surface(4.5), tmp_path / "s.npz")
    line = one_line_error(*run(monkeypatch, capsys, "plan", surfaced, "--start", 2, 2, 4.8, "--goal", 2, 2, 2,
                               "--clearance", 0)[::2])
    assert line == "error: start (2.000, 2.000, 4.800) m lies above the water surface at z = 4.5 m"


def test_huge_headers_are_refused_before_allocating(monkeypatch, capsys, tmp_path):
    (tmp_path / "huge.3dmap").write_text("voxel 100000 100000 100000\n1 2 3\n")
    for command in (["info"], ["astar", "--start", 1, 1, 1, "--goal", 2, 2, 2], ["problems"],
                    ["view", "-o", tmp_path / "v.html"]):
        args = [command[0], tmp_path / "huge.3dmap", *command[1:]]
        line = one_line_error(*run(monkeypatch, capsys, *args)[::2])
        assert "the map (100000 x 100000 x 100000 = 1,000,000,000,000,000 voxels) would need about" in line
        assert "over the 8,192 MB memory cap" in line


def test_a_crash_has_its_own_exit_code(monkeypatch, capsys, pier):
    import pierguard.cli.maps as maps

    def broken(*args, **kwargs):
        raise RuntimeError("boom\nsecond line")

    monkeypatch.setattr(maps, "load_map", broken)
    line = one_line_error(*run(monkeypatch, capsys, "info", pier)[::2], expected_code=3)
    assert line == ("error: internal error (RuntimeError: boom); rerun with PIERGUARD_DEBUG=1 for the traceback "
                    "and please report it")


def test_plans_use_the_clearance_the_map_records(monkeypatch, capsys, tmp_path):
    occ = np.zeros((16, 12, 10), bool)
    occ[6, :, :3] = True
    recorded = save_grid(OccupancyGrid(occ, 1.0, metadata={"clearance": 1.2}), tmp_path / "r.npz")
    points = ("--start", 2.5, 4.5, 2.5, "--goal", 8.5, 4.5, 1.5, "--json")
    line = one_line_error(*run(monkeypatch, capsys, "plan", recorded, *points)[::2])
    assert line == "error: goal (8.500, 4.500, 1.500) m lies within the 1.2 m clearance of an obstacle or of the map's side"
    code, out, _ = run(monkeypatch, capsys, "plan", recorded, *points, "--clearance", 0.4)
    report = json.loads(out)
    assert code == 0 and report["clearance"] == 0.4 and report["clearance_source"] == "option"
    code, out, _ = run(monkeypatch, capsys, "astar", recorded, "--start", 2.5, 4.5, 2.5, "--goal", 9.5, 4.5, 2.5,
                       "--json")
    report = json.loads(out)
    assert code == 0 and report["clearance"] == 1.2 and report["clearance_source"] == "map"
    code, out, _ = run(monkeypatch, capsys, "problems", recorded, "-n", 2, "--json")
    blocked = load_map(recorded).inflate(1.2).occupancy
    for row in json.loads(out):
        for point in (row["start"], row["goal"]):
            assert not blocked[tuple(np.floor(point).astype(int))]


def test_a_time_budget_alone_lifts_the_iteration_cap(monkeypatch, capsys, pier):
    from pierguard.planners import strategies

    now = [0.0]

    def clock():  # one millisecond per reading: the planner reads the clock once per chunk of iterations
        now[0] += 0.001
        return now[0]

    monkeypatch.setattr(strategies.time, "perf_counter", clock)
    code, out, _ = run(monkeypatch, capsys, "plan", pier, "--start", 2.5, 4.5, 2.5, "--goal", 10.5, 4.5, 2.5,
                       "--clearance", 0.4, "--time", 0.3, "--json")
    report = json.loads(out)
    assert code == 0 and report["metrics"]["iterations"] > 20000  # no hidden 20,000-iteration cap


def test_ctrl_c_writes_the_best_path_so_far(tmp_path, pier):
    output = tmp_path / "best.json"
    command = [sys.executable, "-m", "pierguard", "plan", str(pier), "--start", "2.5", "4.5", "2.5", "--goal", "10.5",
               "4.5", "2.5", "--clearance", "0.4", "--planner", "rrt_star", "--time", "60", "-o", str(output)]
    # a shell that starts the tests in the background ignores SIGINT, and children inherit that
    child = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                             env={**os.environ, "COLUMNS": "200"},
                             preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    # ready when it says a path exists and it plans on (however long a loaded machine takes to get there)
    line = child.stderr.readline()
    while line and not line.startswith("planning: a path of"):
        line = child.stderr.readline()
    assert line.startswith("planning: a path of"), "the planner never said it had a path"
    child.send_signal(signal.SIGINT)
    out, err = child.communicate(timeout=60)
    assert child.returncode == 130, err
    assert f"interrupted: wrote the best path so far to {output}" in err
    report = json.loads(output.read_text())
    assert report["status"] == "solved" and "interrupted after" in report["message"]
