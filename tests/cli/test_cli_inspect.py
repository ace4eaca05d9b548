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


def test_inspect_export_and_view(monkeypatch, capsys, pier, mission):
    code, stdout, err = run(monkeypatch, capsys, "inspect", pier, "-o", mission, "--seed", 1, "--jobs", 1)
    assert code == 0, err
    document = json.loads(mission.read_text())
    assert document["kind"] == "inspection" and document["coverage_of_coverable"] >= 0.99
    assert "% of the coverable surface seen" in stdout and "Held-Karp bound" in stdout
    views = sum(document["capture"])
    code, _, err = run(monkeypatch, capsys, "export", mission, "--format", "wpl", "-o", pier.parent / "m.waypoints",
                       "--lat", 22.3, "--lon", 114.2)
    assert code == 0, err
    rows = [line.split("\t") for line in (pier.parent / "m.waypoints").read_text().splitlines()[1:]]
    commands = [int(r[3]) for r in rows]
    assert commands.count(203) == commands.count(205) == commands.count(115) == views
    assert commands.count(16) == len(document["waypoints"]) + 1  # and home
    first = commands.index(115)
    heading = (90.0 - np.degrees(document["yaw"][sum(1 for c in commands[1:first] if c == 16) - 1])) % 360
    assert float(rows[first][4]) == pytest.approx(heading, abs=1e-5)
    code, _, err = run(monkeypatch, capsys, "export", mission, "--format", "plan", "-o", pier.parent / "m.plan",
                       "--lat", 22.3, "--lon", 114.2)
    assert code == 0, err
    items = json.loads((pier.parent / "m.plan").read_text())["mission"]["items"]
    assert sum(i["command"] == 203 for i in items) == views
    code, _, err = run(monkeypatch, capsys, "export", mission, "--format", "json", "-o", pier.parent / "m-out.json")
    assert code == 0, err
    exported = json.loads((pier.parent / "m-out.json").read_text())
    np.testing.assert_allclose(exported["yaw"], document["yaw"])
    assert exported["capture"] == document["capture"]
    code, _, err = run(monkeypatch, capsys, "export", mission, "--format", "csv", "-o", pier.parent / "m.csv")
    assert code == 0, err
    table = np.loadtxt(pier.parent / "m.csv", delimiter=",", skiprows=1)
    np.testing.assert_allclose(table[:, 3], (90.0 - np.degrees(document["yaw"])) % 360, atol=1e-5)
    assert table[:, 5].sum() == views
    code, _, err = run(monkeypatch, capsys, "export", mission, "--format", "ros-yaml", "-o", pier.parent / "m.yaml")
    assert code == 0, err
    quaternion_z = [float(line.split(":")[1]) for line in (pier.parent / "m.yaml").read_text().splitlines()
                    if line.startswith("      z:")][1::2]  # position z, then orientation z, per pose
    np.testing.assert_allclose(quaternion_z, np.sin(np.array(document["yaw"]) / 2), atol=1e-9)
    code, _, err = run(monkeypatch, capsys, "view", pier, "--plan", mission, "-o", pier.parent / "m.html")
    assert code == 0, err
    html = (pier.parent / "m.html").read_text()
    assert "viewpoints" in html and "surface seen" in html


def test_patterns_from_the_command_line(monkeypatch, capsys, pier):
    code, stdout, err = run(monkeypatch, capsys, "inspect", pier, "-o", pier.parent / "x.json", "--list-piles")
    assert code == 0 and stdout.startswith("0: x 3.50 m, y 3.50 m") and not (pier.parent / "x.json").exists()
    out = pier.parent / "eight.json"
    code, stdout, err = run(monkeypatch, capsys, "inspect", pier, "-o", out, "--pattern", "figure-eight", "--piles", 0, 1,
                            "--standoff", 1.0, "--depth", 3.0, "--jobs", 1)
    assert code == 0, err
    assert json.loads(out.read_text())["pattern"] == "figure-eight" and stdout.startswith("figure-eight: 48 viewpoints")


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
    (["--standoff", "9"], "--standoff values must lie within"),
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
