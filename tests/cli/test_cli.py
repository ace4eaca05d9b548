import json
import subprocess
import sys

import numpy as np
import pytest
from scipy import ndimage

from pierguard.world.grid import OccupancyGrid
from pierguard.world.io import load_map, save_grid

from cli_helpers import one_line_error, run


@pytest.fixture
def room(tmp_path):
    """A 10 m cube at 1 m with a wall across x = 5 and a 2 x 2 window at the top corner."""
    occ = np.zeros((10, 10, 10), bool)
    occ[5, :, :] = True
    occ[5, 7:9, 7:9] = False
    return save_grid(OccupancyGrid(occ, 1.0, (0, 0, 0), {"name": "room"}), tmp_path / "room.npz")


def test_generate_then_info(monkeypatch, capsys, tmp_path):
    target = tmp_path / "m.npz"
    code, out, _ = run(monkeypatch, capsys, "generate", "random", "--size", 32, "--density", 0.3, "--seed", 4, "-o", target)
    assert code == 0 and "wrote" in out
    grid = load_map(target)
    assert grid.shape == (32, 32, 32) and grid.metadata["seed"] == 4
    code, out, _ = run(monkeypatch, capsys, "info", target, "--json", "--clearance", 0.5)
    facts = json.loads(out)
    assert facts["shape"] == [32, 32, 32] and facts["occupied_fraction"] == round(grid.occupied_fraction, 6)
    assert facts["free_volume_m3"] == grid.free_volume
    assert facts["inflated_free_volume_m3"] == grid.inflate(0.5).free_volume < 0.25 * grid.free_volume


def test_generate_3dmap_then_astar_by_voxel(monkeypatch, capsys, tmp_path):
    target = tmp_path / "m.3dmap"
    assert run(monkeypatch, capsys, "generate", "random", "--size", 16, "--seed", 1, "-o", target)[0] == 0
    grid = load_map(target)
    assert grid.resolution == 1.0 and grid.shape == (16, 16, 16)
    labels, _ = ndimage.label(~grid.inflate(0.5).occupancy)
    largest = np.argmax(np.bincount(labels.reshape(-1))[1:]) + 1  # the water both ends can reach
    start, goal = np.argwhere(labels == largest)[[0, -1]]
    code, out, _ = run(monkeypatch, capsys, "astar", target, "--start", *start, "--goal", *goal, "--voxel", "--json")
    report = json.loads(out)
    assert code == 0 and report["path"][0] == (start + 0.5).tolist() and report["path"][-1] == (goal + 0.5).tolist()
    assert report["cost"] >= np.linalg.norm(goal - start)


def test_astar_json_is_exact_through_the_window(monkeypatch, capsys, room):
    code, out, _ = run(monkeypatch, capsys, "astar", room, "--start", 1.5, 7.5, 7.5, "--goal", 8.5, 7.5, 7.5, "--json", "--clearance", 0)
    report = json.loads(out)
    assert code == 0 and report["status"] == "solved"
    assert report["cost"] == 7.0 and len(report["path"]) == 8
    assert report["path"][0] == [1.5, 7.5, 7.5] and report["path"][-1] == [8.5, 7.5, 7.5]


def test_plan_writes_csv_and_json(monkeypatch, capsys, room, tmp_path):
    csv_path, json_path = tmp_path / "p.csv", tmp_path / "p.json"
    args = ["plan", room, "--start", 1.5, 1.5, 1.5, "--goal", 8.5, 1.5, 1.5, "--clearance", 0]
    code, stdout, _ = run(monkeypatch, capsys, *args, "-o", csv_path)
    assert code == 0 and stdout.endswith(f"wrote {csv_path}\n")
    code, stdout, _ = run(monkeypatch, capsys, *args, "-o", json_path, "--json")
    assert code == 0 and json.loads(stdout)["cost"] > 0  # standard output stays one JSON document
    report = json.loads(json_path.read_text())
    rows = np.loadtxt(csv_path, delimiter=",", skiprows=1)
    assert np.allclose(rows, report["path"])
    assert report["cost"] > 7.0 and report["planner"] == "pierguard_unguided"
    metrics = report["metrics"]
    for key in ("initial_iteration", "initial_nodes", "initial_time_s", "initial_cost", "optimal_iteration", "optimal_nodes", "optimal_time_s"):
        assert key in metrics
    assert metrics["optimal_iteration"] is None and metrics["initial_iteration"] >= 1
    assert csv_path.read_text().splitlines()[0] == "x,y,z"


@pytest.mark.parametrize("name", ["rrt_star", "informed_rrt_star", "guild_rrt_star", "rrt_star_connect", "brrt_star_dwa", "cyl_irrt_star", "rbi_rrt_star"])
def test_plan_runs_every_geometric_planner(monkeypatch, capsys, room, name):
    args = ["plan", room, "--start", 1.5, 1.5, 1.5, "--goal", 8.5, 1.5, 1.5, "--clearance", 0, "--planner", name, "--json", "--seed", 2]
    code, out, _ = run(monkeypatch, capsys, *args)
    first = json.loads(out)
    assert code == 0 and first["planner"] == name and first["status"] == "solved"
    assert json.loads(run(monkeypatch, capsys, *args)[1])["path"] == first["path"]


def test_region_planners_use_the_shipped_model_or_a_given_heuristic(monkeypatch, capsys, room, tmp_path):
    base = ["plan", room, "--start", 1.5, 1.5, 1.5, "--goal", 8.5, 1.5, 1.5, "--clearance", 0, "--json"]
    code, out, _ = run(monkeypatch, capsys, *base, "--planner", "pierguard")
    report = json.loads(out)
    assert code == 0 and report["status"] == "solved" and report["metrics"]["heuristic_time_s"] > 0
    code, _, err = run(monkeypatch, capsys, *base, "--planner", "pierguard", "--heuristic", tmp_path / "none.onnx")
    assert code == 2 and "heuristic file not found" in err
    broken = tmp_path / "broken.onnx"
    broken.write_bytes(b"\x08\x07garbage")
    code, _, err = run(monkeypatch, capsys, *base, "--planner", "pierguard", "--heuristic", broken)
    assert code == 2 and "truncated or corrupt" in err and len(err.strip().splitlines()) == 1
    code, out, _ = run(monkeypatch, capsys, *base, "--planner", "pierguard", "--heuristic", "corridor")
    assert code == 0 and json.loads(out)["planner"] == "pierguard"
    volume = tmp_path / "h.npy"
    np.save(volume, np.ones((10, 10, 10)))
    code, out, _ = run(monkeypatch, capsys, *base, "--planner", "neural_rrt_star", "--heuristic", volume)
    assert code == 0 and json.loads(out)["status"] == "solved"
    np.save(volume, np.ones((3, 3, 3)))
    code, _, err = run(monkeypatch, capsys, *base, "--planner", "neural_rrt_star", "--heuristic", volume)
    assert code == 2 and "shape" in err


def test_planners_lists_all_nine(monkeypatch, capsys):
    code, out, _ = run(monkeypatch, capsys, "planners")
    assert code == 0
    for name in ("rrt_star", "informed_rrt_star", "guild_rrt_star", "rrt_star_connect", "brrt_star_dwa", "cyl_irrt_star", "rbi_rrt_star", "neural_rrt_star", "pierguard"):
        assert name in out
    assert "plan uses pierguard_unguided when --planner is not given" in " ".join(out.split())


@pytest.mark.parametrize(
    "args, message",
    [
        (["--start", -1, 1, 1], "outside the map"),
        (["--start", "nan", 1, 1], "non-finite"),
        (["--start", "inf", 1, 1], "non-finite"),
        (["--start", 5.5, 1.5, 1.5], "inside an obstacle"),
        (["--start", 4.5, 1.5, 1.5, "--clearance", 1.0], "clearance"),
        (["--start", 1.5, 1.5, 1.5, "-o", "plan.txt"], "unknown output type"),
        (["--start", 1, 1, 1.5, "--goal", 8, 1, 1, "--voxel"], "whole voxel"),
        (["--start", 10, 1, 1, "--goal", 8, 1, 1, "--voxel"], "outside"),
    ],
)
def test_bad_start_is_one_line_and_exit_2(monkeypatch, capsys, room, args, message):
    code, out, err = run(monkeypatch, capsys, "plan", room, "--goal", 8.5, 1.5, 1.5, *args)
    assert code == 2 and out == ""
    assert len(err.strip().splitlines()) == 1 and message in err and "Traceback" not in err


def test_unreachable_goal_exits_1_with_no_solution(monkeypatch, capsys, tmp_path):
    occ = np.zeros((6, 6, 6), bool)
    occ[3, :, :] = True
    sealed = save_grid(OccupancyGrid(occ), tmp_path / "sealed.npz")
    code, out, err = run(monkeypatch, capsys, "plan", sealed, "--start", 1.5, 1.5, 1.5, "--goal", 4.5, 4.5, 4.5, "--json", "--clearance", 0, "-o", tmp_path / "p.json")
    assert code == 1 and json.loads(out)["status"] == "no_solution"
    assert "no solution within the budget" in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "p.json").exists()
    code, out, err = run(monkeypatch, capsys, "astar", sealed, "--start", 1.5, 1.5, 1.5, "--goal", 4.5, 4.5, 4.5, "--json", "--clearance", 0)
    assert code == 1 and json.loads(out)["status"] == "no_solution" and "no collision-free path" in err


@pytest.mark.parametrize("content, message", [(None, "not found"), (b"PK\x03\x04junk", "truncated"), (b"\x80\x04K\x01.", "not an .npz")])
def test_bad_map_files(monkeypatch, capsys, tmp_path, content, message):
    path = tmp_path / "m.npz"
    if content is not None:
        path.write_bytes(content)
    code, _, err = run(monkeypatch, capsys, "info", path)
    assert code == 2 and message in err and len(err.strip().splitlines()) == 1


def test_problems_lists_seeded_pairs(monkeypatch, capsys, tmp_path):
    target = tmp_path / "m.npz"
    run(monkeypatch, capsys, "generate", "map1", "--shape", 32, 32, 16, "-o", target)
    first = json.loads(run(monkeypatch, capsys, "problems", target, "-n", 2, "--seed", 3, "--json")[1])
    second = json.loads(run(monkeypatch, capsys, "problems", target, "-n", 2, "--seed", 3, "--json")[1])
    assert first == second and len(first) == 2


def test_demo_writes_map_plan_and_path(monkeypatch, capsys, tmp_path):
    code, out, _ = run(monkeypatch, capsys, "demo", "--out", tmp_path / "demo")
    assert code == 0
    report = json.loads((tmp_path / "demo" / "plan.json").read_text())
    assert report["status"] == "solved" and report["planner"] == "pierguard"
    assert report["metrics"]["heuristic_time_s"] > 0
    assert load_map(tmp_path / "demo" / "demo_pier.npz").metadata["name"] == "demo_pier"
    assert "rrt_star_connect" not in out and "Planned with pierguard" in out
    assert "collision_checks" in out and "sampler" not in out
    assert {"deferred_build_s", "deferred_samples"} <= set(report["metrics"]["sampler"])  # the region came beside the search
    assert report["clearance_source"] == "default" and "0.5 m (the default)" in out
    assert len(report["trees"]) == 2 and '"name":"heuristic region"' in (tmp_path / "demo" / "view.html").read_text()


def test_demo_falls_back_without_a_usable_model(monkeypatch, capsys, tmp_path):
    from pierguard.heuristic import runtime

    monkeypatch.setattr(runtime, "SHIPPED_MODEL", "absent.onnx")
    code, out, _ = run(monkeypatch, capsys, "demo", "--out", tmp_path / "demo")
    assert code == 0 and json.loads((tmp_path / "demo" / "plan.json").read_text())["planner"] == "pierguard_unguided"
    assert "planned with pierguard_unguided" in " ".join(out.split())


def test_module_entry_point_and_help():
    done = subprocess.run([sys.executable, "-m", "pierguard", "--help"], capture_output=True, text=True)
    assert done.returncode == 0
    for command in ("generate", "info", "astar", "plan", "problems", "demo", "dataset", "train", "ablation"):
        assert command in done.stdout
    bad = subprocess.run([sys.executable, "-m", "pierguard", "generate", "map9", "-o", "x.npz"], capture_output=True, text=True)
    assert bad.returncode == 2 and "Traceback" not in bad.stderr and "map9" in bad.stderr


def test_crop_writes_the_box_as_3dmap_and_refuses_a_box_outside(monkeypatch, capsys, room, tmp_path):
    target = tmp_path / "box.3dmap"
    code, out, _ = run(monkeypatch, capsys, "crop", room, "-o", target, "--lo", 2, 1, 0, "--shape", 5, 6, 4, "--clearance", 0)
    assert code == 0 and "wrote" in out
    assert np.array_equal(load_map(target).occupancy, load_map(room).occupancy[2:7, 1:7, 0:4])
    code, out, _ = run(monkeypatch, capsys, "crop", room, "-o", tmp_path / "box.npz", "--lo", 6, 1, 0, "--shape", 4, 6, 4)
    held = load_map(tmp_path / "box.npz")
    assert code == 0 and held.metadata["clearance"] == 0.5 == held.metadata["crop"]["clearance"]  # the default
    assert held.occupancy[0].all() and not held.occupancy[1:].any()  # the wall at x = 5 lies beyond the box
    code, _, err = run(monkeypatch, capsys, "crop", room, "-o", target, "--lo", 2, 1, 0, "--shape", 50, 6, 4)
    assert "does not lie inside" in one_line_error(code, err)


def test_the_command_index_is_each_module_s_own_and_help_imports_none_of_them():
    import importlib

    from pierguard.cli import AREAS, INDEX

    found = {}
    for area in AREAS:
        module = importlib.import_module(f"pierguard.cli.{area}")
        for name, command in module.COMMANDS.items():
            found[name] = (area, command.__doc__.strip().splitlines()[0])
        for name, group in getattr(module, "GROUPS", {}).items():
            found[name] = (area, group.info.help)
    assert found == INDEX and list(found) == list(INDEX)  # the same commands, areas, help and order
    probe = ("import sys\nfrom pierguard.cli import main\nsys.argv = ['pierguard', '--help']\ntry:\n    main()\n"
             "except SystemExit:\n    pass\nprint(' '.join(sorted(m for m in sys.modules if m.startswith('pierguard.'))))")
    done = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True)
    loaded = set(done.stdout.split()[-1000:])
    assert done.returncode == 0 and "inspect" in done.stdout
    assert not loaded & {f"pierguard.cli.{area}" for area in AREAS}
    assert not loaded & {"pierguard.problems.generate", "pierguard.planners.api", "pierguard.collision.safemap"}


def test_version(monkeypatch, capsys):
    from pierguard import __version__

    code, stdout, _ = run(monkeypatch, capsys, "--version")
    assert code == 0 and stdout == f"pierguard {__version__}\n"


@pytest.mark.parametrize("command", [
    ["dataset", "build", "--samples", "8", "--size", "16"],
    ["bench", "SUITE"],
    ["ablation", "--data", "nowhere"],
])
def test_a_ray_address_that_does_not_answer_is_refused_before_any_work(monkeypatch, capsys, tmp_path, command):
    suite = tmp_path / "mini.toml"
    suite.write_text('planners = ["rrt_star"]\n[[problems]]\nname = "m"\nbuiltin = "map1"\n')
    out = tmp_path / "out"
    args = [str(suite) if a == "SUITE" else a for a in command]
    code, _, err = run(monkeypatch, capsys, *args, "--out", out, "--ray", "127.0.0.1:1")
    assert "--ray 127.0.0.1:1: no Ray cluster answers there" in one_line_error(code, err)
    assert not out.exists()
