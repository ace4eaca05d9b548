"""A newcomer's first commands: outputs never replace inputs nor land in folders that do not exist, every written
file is named, the help says what is printed, the table names the clearance's real source, and errors by cause."""

import json
from importlib import metadata

import numpy as np
import pytest

from pierguard.world.grid import OccupancyGrid
from pierguard.world.io import load_map, save_grid

from cli_helpers import one_line_error, run


@pytest.fixture
def room(tmp_path):
    occ = np.zeros((10, 10, 10), bool)
    occ[5, :, :6] = True
    return save_grid(OccupancyGrid(occ, 1.0), tmp_path / "room.npz")


POINTS = ("--start", 1.5, 1.5, 1.5, "--goal", 8.5, 1.5, 1.5, "--clearance", 0, "--max-iter", 2000)


def test_an_output_onto_its_own_input_is_refused(monkeypatch, capsys, room, tmp_path):
    plan = tmp_path / "plan.json"
    assert run(monkeypatch, capsys, "plan", room, *POINTS, "-o", plan)[0] == 0
    before = plan.read_bytes()
    code, _, err = run(monkeypatch, capsys, "export", plan, "--format", "json", "-o", tmp_path / "." / "plan.json")
    assert "is the input this command reads" in one_line_error(code, err)
    assert plan.read_bytes() == before
    assert run(monkeypatch, capsys, "export", plan, "--format", "json", "-o", tmp_path / "m.json")[0] == 0
    held = load_map(room).occupancy.copy()
    code, _, err = run(monkeypatch, capsys, "crop", room, "-o", room, "--lo", 0, 0, 0, "--shape", 4, 4, 4)
    assert "is the input this command reads" in one_line_error(code, err)
    assert np.array_equal(load_map(room).occupancy, held)
    code, _, err = run(monkeypatch, capsys, "plan", room, *POINTS, "-o", room.with_suffix(".json"))
    assert code == 0, err
    code, _, err = run(monkeypatch, capsys, "view", room, "--plan", plan, "-o", plan)
    assert "is the input this command reads" in one_line_error(code, err)


@pytest.mark.parametrize("command", [
    ["plan", "MAP", *POINTS, "-o", "OUT/p.json"],
    ["astar", "MAP", *POINTS[:-2], "-o", "OUT/p.csv"],
    ["generate", "map1", "--shape", 16, 16, 8, "-o", "OUT/m.npz"],
    ["crop", "MAP", "--lo", 0, 0, 0, "--shape", 4, 4, 4, "-o", "OUT/c.npz"],
    ["view", "MAP", "-o", "OUT/v.html"],
])
def test_a_file_output_in_a_missing_folder_is_refused(monkeypatch, capsys, room, tmp_path, command):
    missing = tmp_path / "no" / "such"
    args = [room if a == "MAP" else str(a).replace("OUT", str(missing)) for a in command]
    line = one_line_error(*run(monkeypatch, capsys, *args)[::2])
    assert f"the folder {missing} does not exist" in line and not missing.exists()


def test_plan_names_the_file_it_wrote_and_json_stays_one_document(monkeypatch, capsys, room, tmp_path):
    target = tmp_path / "p.json"
    code, stdout, err = run(monkeypatch, capsys, "plan", room, *POINTS, "-o", target)
    assert code == 0 and f"wrote {target}" in stdout
    code, stdout, err = run(monkeypatch, capsys, "plan", room, *POINTS, "-o", target, "--json")
    assert code == 0 and json.loads(stdout)["status"] == "solved" and f"wrote {target}" in err


def test_problems_json_is_the_list_its_help_describes(monkeypatch, capsys, room):
    code, stdout, _ = run(monkeypatch, capsys, "problems", room, "-n", 2, "--clearance", 0, "--json")
    rows = json.loads(stdout)
    assert code == 0 and isinstance(rows, list) and len(rows) == 2
    code, text, _ = run(monkeypatch, capsys, "problems", "--help")
    described = " ".join(text.split())
    assert code == 0 and "Print one JSON list" in described
    for key in rows[0]:
        assert key in described.replace("(m)", "")


@pytest.mark.parametrize("given, source", [([], "the default"), (["--clearance", 0.6], "--clearance")])
def test_the_demo_names_where_its_clearance_came_from(monkeypatch, capsys, tmp_path, given, source):
    folder = tmp_path / "new" / "demo"
    code, stdout, err = run(monkeypatch, capsys, "demo", "--out", folder, *given)
    assert code == 0, err
    assert f"created the folder {folder}" in err
    clearance = given[1] if given else 0.5
    assert f"{clearance:g} m ({source})" in stdout
    assert json.loads((folder / "plan.json").read_text())["clearance_source"] == ("default" if not given else "option")


@pytest.mark.parametrize("flag", ["--version", "-V"])
def test_version_is_the_installed_package_s(monkeypatch, capsys, flag):
    code, stdout, _ = run(monkeypatch, capsys, flag)
    assert code == 0 and stdout == f"pierguard {metadata.version('pierguard')}\n"


def test_a_value_error_inside_a_command_is_an_internal_error(monkeypatch, capsys, room):
    import pierguard.cli.maps as maps

    def broken(path):
        raise ValueError("a bug, not bad input")

    monkeypatch.setattr(maps, "load_map", broken)
    code, _, err = run(monkeypatch, capsys, "info", room)
    line = one_line_error(code, err, expected=3)
    assert line.startswith("error: internal error (ValueError: a bug, not bad input)") and "PIERGUARD_DEBUG=1" in line


def test_a_map_recording_a_bad_clearance_is_bad_input(monkeypatch, capsys, tmp_path):
    path = save_grid(OccupancyGrid(np.zeros((6, 6, 6), bool), 1.0, (0, 0, 0), {"clearance": "wide"}), tmp_path / "m.npz")
    code, _, err = run(monkeypatch, capsys, "problems", path, "-n", 1)
    assert "records a clearance of 'wide'" in one_line_error(code, err)


def test_a_plan_recording_a_bad_clearance_is_bad_input(monkeypatch, capsys, room, tmp_path):
    plan = tmp_path / "plan.json"
    assert run(monkeypatch, capsys, "plan", room, *POINTS, "-o", plan)[0] == 0
    plan.write_text(json.dumps({**json.loads(plan.read_text()), "clearance": "wide"}))
    code, _, err = run(monkeypatch, capsys, "export", plan, "--format", "csv", "-o", tmp_path / "m.csv")
    assert "the clearance 'wide' is not a non-negative number of metres" in one_line_error(code, err)


@pytest.mark.parametrize("command, message", [
    (["import", "MAP", "-o", "OUT/i.npz", "--clearance", -1], "--clearance must be a non-negative number of metres"),
    (["import", "MAP", "-o", "OUT/i.npz", "--resolution", "nan"], "--resolution must be a positive number of metres"),
    (["view", "MAP", "-o", "OUT/v.html", "--clearance", "nan"], "--clearance must be a non-negative number of metres"),
    (["generate", "random", "--size", 2, "-o", "OUT/g.npz"], "size must be at least 4 voxels"),
    (["generate", "map1", "--shape", 2, 2, 2, "-o", "OUT/g.npz"], "at least 4 voxels along each axis"),
    (["generate", "jetty", "--resolution", 2, "-o", "OUT/g.npz"], "a jetty's resolution"),
    (["crop", "MAP", "--lo", -1, 0, 0, "--shape", 3, 3, 3, "-o", "OUT/c.npz"], "does not lie inside"),
    (["georef", "MAP", "--lat", 1, "--lon", 2, "--surface-z", 1000, "-o", "OUT/g.npz"], "--surface-z 1000 m lies outside"),
])
def test_values_the_library_checks_are_bad_input(monkeypatch, capsys, room, tmp_path, command, message):
    args = [room if a == "MAP" else str(a).replace("OUT", str(tmp_path)) for a in command]
    assert message in one_line_error(*run(monkeypatch, capsys, *args)[::2])
    assert not [p for p in tmp_path.iterdir() if p.name != room.name]


def test_a_plan_recording_a_bad_clearance_is_bad_input_to_simulate_too(monkeypatch, capsys, room, tmp_path):
    plan = tmp_path / "plan.json"
    assert run(monkeypatch, capsys, "plan", room, *POINTS, "-o", plan)[0] == 0
    for recorded in ("wide", None):
        plan.write_text(json.dumps({**json.loads(plan.read_text()), "clearance": recorded}))
        code, _, err = run(monkeypatch, capsys, "simulate", plan, "--map", room, "-o", tmp_path / "run")
        assert f"the clearance {recorded!r} is not a non-negative number of metres" in one_line_error(code, err)


@pytest.mark.parametrize("command, message", [
    (["generate", "map1", "--seed", -1, "-o", "OUT/g.npz"], "--seed"),
    (["plan", "MAP", *POINTS, "--seed", -5], "--seed"),
    (["problems", "MAP", "--seed", -1], "--seed"),
    (["info", "MAP", "--clearance", 1e6], "exceeds the map's own diagonal"),
    (["plan", "MAP", *POINTS[:-4], "--clearance", 1e6], "exceeds the map's own diagonal"),
])
def test_negative_seeds_and_clearances_past_the_map_are_bad_input(monkeypatch, capsys, room, tmp_path, command,
                                                                  message):
    args = [room if a == "MAP" else str(a).replace("OUT", str(tmp_path)) for a in command]
    code, _, err = run(monkeypatch, capsys, *args)
    assert code == 2 and message in err and "internal error" not in err and "Traceback" not in err
    assert not [p for p in tmp_path.iterdir() if p.name != room.name]


def test_a_heuristic_volume_with_no_weight_in_free_water_is_bad_input(monkeypatch, capsys, room, tmp_path):
    volume = load_map(room).occupancy.astype(np.float32)  # weight on the blocked voxels only
    np.save(tmp_path / "blocked.npy", volume)
    code, _, err = run(monkeypatch, capsys, "plan", room, *POINTS, "--planner", "pierguard", "--heuristic",
                       tmp_path / "blocked.npy")
    assert "no weight in free water" in one_line_error(code, err)
