"""``pierguard inspect`` -> ``export`` -> ``view`` end to end, ``plan --via``, and every bad input refused in one line."""

import json

import numpy as np
import pytest
from inspection.worlds import small_pier

from pierguard.world.io import save_grid

from cli_helpers import one_line_error, run


@pytest.fixture(scope="module")
def pier(tmp_path_factory):
    return save_grid(small_pier(), tmp_path_factory.mktemp("inspect") / "pier.npz")


@pytest.fixture(scope="module")
def mission(pier):
    return pier.parent / "mission.json"


def test_inspect_export_simulate_and_view(monkeypatch, capsys, pier, mission):
    code, stdout, err = run(monkeypatch, capsys, "inspect", pier, "-o", mission, "--seed", 1, "--jobs", 1)
    assert code == 0, err
    stdout_inspect = stdout
    document = json.loads(mission.read_text())
    assert document["kind"] == "inspection" and document["coverage"]["pile_surface"]["seen"] >= 0.98
    assert len(document["video"]) == len(document["waypoints"]) - 1 and any(document["video"])
    assert "of all target surface" in stdout and "the lower bound" in stdout
    code, _, err = run(monkeypatch, capsys, "export", mission, "--format", "wpl", "-o", pier.parent / "m.waypoints",
                       "--lat", 22.3, "--lon", 114.2)
    assert code == 0, err
    rows = [line.split("\t") for line in (pier.parent / "m.waypoints").read_text().splitlines()[1:]]
    commands = [int(r[3]) for r in rows]
    assert commands.count(2500) == commands.count(2501) >= 1 and commands.count(203) == sum(document["capture"])
    assert not {115, 205} & set(commands)  # items ArduSub would refuse
    assert (pier.parent / "m.param").read_text().count("WPNAV_RADIUS") == 1
    code, _, err = run(monkeypatch, capsys, "export", mission, "--format", "plan", "-o", pier.parent / "m.plan",
                       "--lat", 22.3, "--lon", 114.2)
    assert code == 0, err
    items = json.loads((pier.parent / "m.plan").read_text())["mission"]["items"]
    assert [i["command"] for i in items] == commands[1:]
    code, _, err = run(monkeypatch, capsys, "export", mission, "--format", "json", "-o", pier.parent / "m-out.json")
    assert code == 0, err
    exported = json.loads((pier.parent / "m-out.json").read_text())
    assert exported["capture"] == document["capture"] and exported["video"] == document["video"]
    code, _, err = run(monkeypatch, capsys, "export", mission, "--format", "csv", "-o", pier.parent / "m.csv")
    assert code == 0, err
    table = np.loadtxt(pier.parent / "m.csv", delimiter=",", skiprows=1)
    np.testing.assert_allclose(table[:, 3], (90.0 - np.degrees(document["yaw"])) % 360, atol=1e-5)
    code, stdout, err = run(monkeypatch, capsys, "simulate", pier.parent / "m.waypoints", "--map", pier, "-o",
                            pier.parent / "run", "--lat", 22.3, "--lon", 114.2, "--navigation", "ideal")
    assert code == 0, err
    summary = json.loads((pier.parent / "run" / "summary.json").read_text())
    assert summary["outcome"] == "arrived" and summary["hull_contact"] is None
    flown = summary["flown_coverage"]["all"]["seen"]
    assert flown == pytest.approx(document["coverage"]["all"]["seen"], abs=0.01)  # the items flown as planned
    # inspect flew the same items in still water: the same stops and camera actions, so the same stills, a flight
    # as long within the gusts' effect, and the battery counting the thrusters and the hotel load
    flight = document["flight"]
    assert flight["outcome"] == "arrived" and flight["hull_contact"] is None and flight["stills"] == summary["stills"]
    assert flight["flight_min"] * 60 == pytest.approx(flight["duration_s"], abs=0.3)  # minutes to two decimals
    assert flight["duration_s"] == pytest.approx(summary["duration_s"], rel=0.02)
    assert flight["battery_energy_wh"] == pytest.approx(flight["energy_wh"] + flight["hotel_energy_wh"], rel=0.01)
    # ... on its own estimate (a DVL): the camera sees from where the vehicle is, not where it believes it is
    assert 0 < flight["position_error_max_m"] < 0.5
    assert document["coverage"]["all"]["seen"] - 0.03 <= flight["flown_seen"]["all"] <= document["coverage"]["all"]["seen"] + 0.01
    assert "flown in the simulator" in stdout_inspect
    code, _, err = run(monkeypatch, capsys, "view", pier, "--plan", mission, "-o", pier.parent / "m.html")
    assert code == 0, err


def test_patterns_from_the_command_line(monkeypatch, capsys, pier):
    code, stdout, err = run(monkeypatch, capsys, "inspect", pier, "-o", pier.parent / "x.json", "--list-piles")
    assert code == 0 and stdout.startswith("0: pile at x 3.50 m, y 3.50 m") and not (pier.parent / "x.json").exists()
    assert "from 7.50 to 1.00 m deep" in stdout and "room around it" in stdout
    out = pier.parent / "eight.json"
    code, stdout, err = run(monkeypatch, capsys, "inspect", pier, "-o", out, "--pattern", "figure-eight", "--piles", 0, 1,
                            "--standoff", 1.0, "--depth", 4.0, "--jobs", 1)
    assert code == 0, err
    assert json.loads(out.read_text())["pattern"] == "figure-eight" and stdout.startswith("figure-eight: 1 video passes")


def test_plan_via_points_visits_them_in_order(monkeypatch, capsys, pier):
    out = pier.parent / "via.json"
    code, _, err = run(monkeypatch, capsys, "plan", pier, "--start", 1.25, 10.25, 3.25, "--goal", 14.25, 10.25, 3.25,
                       "--via", "5.25,1.25,3.25", "--via", "9.75,10.25,2.25", "--planner", "rrt_star_connect",
                       "--max-iter", 3000, "-o", out)
    assert code == 0, err
    plan = json.loads(out.read_text())
    path = np.array(plan["path"])
    hits = [int(np.flatnonzero(np.all(np.isclose(path, v), axis=1))[0]) for v in ([5.25, 1.25, 3.25], [9.75, 10.25, 2.25])]
    assert hits == sorted(hits) and len(plan["legs"]) == 3
    assert plan["cost"] == pytest.approx(sum(leg["cost"] for leg in plan["legs"]))
    code, _, err = run(monkeypatch, capsys, "plan", pier, "--start", 1.25, 10.25, 3.25, "--goal", 14.25, 10.25, 3.25,
                       "--via", "3.25,3.25,3.25")
    assert "--via 1" in one_line_error(code, err) and "inside an obstacle" in err


@pytest.mark.parametrize("extra, message", [
    (["--coverage", "1.5"], "--coverage must lie in (0, 1]"),
    (["--coverage", "0"], "--coverage must lie in (0, 1]"),
    (["--launch", "3.5", "3.5", "3.0"], "inside an obstacle"),
    (["--launch", "50", "3", "3"], "outside the map"),
    (["--pile", "99,1,0.5"], "outside the map"),
    (["--pile", "1,10,0.3"], "no obstacle stands"),
    (["--pile", "1,2"], "X,Y,RADIUS"),
    (["--box", "50", "50", "0", "60", "60", "1"], "outside the map"),
    (["--pattern", "figure-eight"], "needs --piles"),
    (["--pattern", "lawnmower", "--piles", "0", "9"], "two different pile numbers"),
    (["--standoff", "9"], "--standoff 9 m lies outside the camera's range"),
    (["--mode", "sideways"], "--mode 'sideways'"),
    (["--speed", "3"], "--speed must lie in"),
])
def test_bad_inputs_are_one_line_errors_and_nothing_is_written(monkeypatch, capsys, pier, extra, message):
    out = pier.parent / "bad.json"
    code, _, err = run(monkeypatch, capsys, "inspect", pier, "-o", out, "--jobs", 1, *extra)
    assert message in one_line_error(code, err)
    assert not out.exists()


def test_bad_camera_and_target_files(monkeypatch, capsys, pier, tmp_path):
    (tmp_path / "cam.toml").write_text("horizontal_fov = 0\n")
    code, _, err = run(monkeypatch, capsys, "inspect", pier, "-o", tmp_path / "m.json", "--camera", tmp_path / "cam.toml")
    assert "strictly between 0 and 180" in one_line_error(code, err)
    (tmp_path / "cam.toml").write_text("vertical_fov = 200\n")
    code, _, err = run(monkeypatch, capsys, "inspect", pier, "-o", tmp_path / "m.json", "--camera", tmp_path / "cam.toml")
    assert "strictly between 0 and 180" in one_line_error(code, err)
    np.save(tmp_path / "empty.npy", np.zeros((32, 24, 16), dtype=bool))
    code, _, err = run(monkeypatch, capsys, "inspect", pier, "-o", tmp_path / "m.json", "--targets", tmp_path / "empty.npy")
    assert "selects no exposed surface" in one_line_error(code, err)
    np.save(tmp_path / "pickled.npy", np.array([{"a": 1}], dtype=object))
    code, _, err = run(monkeypatch, capsys, "inspect", pier, "-o", tmp_path / "m.json", "--targets", tmp_path / "pickled.npy")
    assert "pickled arrays are refused" in one_line_error(code, err)
    assert not (tmp_path / "m.json").exists()


def test_inspect_refuses_before_it_allocates_past_the_memory_cap(monkeypatch, capsys, pier, tmp_path):
    monkeypatch.setenv("PIERGUARD_MAX_MEMORY_MB", "0.1")  # the small pier's structure needs about 0.25 MB
    code, _, err = run(monkeypatch, capsys, "inspect", pier, "-o", tmp_path / "m.json", "--jobs", 1)
    line = one_line_error(code, err)
    assert line.startswith("error: finding the structure of the map (32 x 24 x 16 = 12,288 voxels) would need about")
    assert not (tmp_path / "m.json").exists()
