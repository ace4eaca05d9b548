"""``pierguard simulate``, ``plot-imu`` and ``view --run`` end to end, and every bad input refused in one line."""

import json

import numpy as np
import pytest
from sim.worlds import pier

from pierguard.world.grid import OccupancyGrid
from pierguard.world.io import save_grid

from cli_helpers import one_line_error, run


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    folder = tmp_path_factory.mktemp("sim")
    return {"map": save_grid(pier(), folder / "pier.npz"), "dir": folder}


@pytest.fixture
def plan(monkeypatch, capsys, files):
    path = files["dir"] / "plan.json"
    if not path.exists():
        code, _, err = run(monkeypatch, capsys, "plan", files["map"], "--start", 1.25, 6.25, 4.25, "--goal", 20.25, 9.25,
                           4.75, "--planner", "rrt_star_connect", "--max-iter", 3000, "--seed", 1, "-o", path)
        assert code == 0, err
    return path


def test_plan_simulate_plot_and_view(monkeypatch, capsys, files, plan):
    out = files["dir"] / "run"
    code, stdout, err = run(monkeypatch, capsys, "simulate", plan, "--map", files["map"], "-o", out, "--current", 0.1, 0, 0,
                            "--seed", 2)
    assert code == 0, err
    assert stdout.startswith("arrived after") and "hull: no contact" in stdout
    summary = json.loads((out / "summary.json").read_text())
    assert summary["outcome"] == "arrived" and summary["current"] == [0.1, 0.0, 0.0]
    code, stdout, err = run(monkeypatch, capsys, "plot-imu", out / "run.tlog", "-o", files["dir"] / "imu.png",
                            "--html", files["dir"] / "imu.html")
    assert code == 0, err
    assert (files["dir"] / "imu.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    html = (files["dir"] / "imu.html").read_text()
    assert "Accelerometer" in html and "Gyroscope" in html
    code, _, err = run(monkeypatch, capsys, "view", files["map"], "--plan", plan, "--run", out, "-o", files["dir"] / "v.html")
    assert code == 0, err
    assert "cross-track (m)" in (files["dir"] / "v.html").read_text()


def test_a_fault_triggers_surfacing_and_is_logged(monkeypatch, capsys, files, plan):
    out = files["dir"] / "faulted"
    code, stdout, err = run(monkeypatch, capsys, "simulate", plan, "--map", files["map"], "-o", out,
                            "--fault", "comm-loss@5", "--seed", 3)
    assert code == 0, err
    # Heartbeats at 1 Hz: the last one at 4 s, the 3 s timeout passed at the first sample after 7 s.
    assert stdout.startswith("surfaced after") and "safety: comm-loss at 7.02 s" in stdout
    events = json.loads((out / "events.json").read_text())
    assert [e["kind"] for e in events[:2]] == ["trigger:comm-loss", "escape"]


@pytest.mark.parametrize("extra, message", [
    (["--fault", "gust@4"], "KIND@SECONDS"),
    (["--current", "nan", "0", "0"], "--current must be three finite numbers"),
    (["--current", "100", "0", "0"], "--current 100 0 0: 100.00 m/s is beyond the 0.72 m/s"),
    (["--current", "0", "0.75", "0"], "is beyond the 0.72 m/s"),
    (["--speed", "0"], "speed must lie in"),
    (["--speed", "3"], "speed must lie in"),
])
def test_bad_options_are_one_line_errors(monkeypatch, capsys, files, plan, extra, message):
    out = files["dir"] / "bad"
    code, _, err = run(monkeypatch, capsys, "simulate", plan, "--map", files["map"], "-o", out, *extra)
    assert message in one_line_error(code, err)
    assert not out.exists()


def test_bad_files_are_one_line_errors(monkeypatch, capsys, files, plan, tmp_path):
    other = save_grid(OccupancyGrid(np.zeros((48, 24, 16), bool), 0.5), tmp_path / "other.npz")
    code, _, err = run(monkeypatch, capsys, "simulate", plan, "--map", other, "-o", tmp_path / "r")
    assert "made on another map" in one_line_error(code, err)
    (tmp_path / "busy").mkdir()
    (tmp_path / "busy" / "keep.txt").write_text("x")
    code, _, err = run(monkeypatch, capsys, "simulate", plan, "--map", files["map"], "-o", tmp_path / "busy")
    assert "holds other files" in one_line_error(code, err)
    unsolved = tmp_path / "unsolved.json"
    unsolved.write_text(json.dumps({"status": "no_path", "path": [], "start": [1, 1, 1], "goal": [2, 2, 2]}))
    code, _, err = run(monkeypatch, capsys, "simulate", unsolved, "--map", files["map"], "-o", tmp_path / "r")
    assert "no solved path" in one_line_error(code, err)
    code, _, err = run(monkeypatch, capsys, "plot-imu", tmp_path / "missing.tlog", "-o", tmp_path / "x.png")
    assert "not found" in one_line_error(code, err)
    code, _, err = run(monkeypatch, capsys, "plot-imu", files["dir"], "-o", tmp_path / "x.jpg")
    assert ".png" in one_line_error(code, err)
    assert not (tmp_path / "r").exists()


def test_a_fault_after_the_run_ended_is_reported_as_never_injected(monkeypatch, capsys, files, plan, tmp_path):
    code, stdout, err = run(monkeypatch, capsys, "simulate", plan, "--map", files["map"], "-o", tmp_path / "late",
                            "--fault", "imu-nan@9999")
    assert code == 0, err
    assert "note: --fault imu-nan@9999 came after the run ended" in stdout and stdout.startswith("arrived")


@pytest.mark.parametrize("row, message", [
    ("1\t0\t3\t115\t90\t0\t0\t0\t0\t0\t0\t1", "command 115 is not one this mission reader knows"),
    ("1\t0\t3\t16\t0\t0\t0\t0\t{lat}\t{lon}\t2.5\t1", "altitude 2.5 m; ArduSub refuses a positive altitude"),
    ("1\t0\t0\t16\t0\t0\t0\t0\t{lat}\t{lon}\t-2.5\t1", "a NAV item in frame 0"),
    ("1\t0\t3\t16\t0\t0", "not 12 tab-separated fields"),
])
def test_exported_missions_ardusub_would_refuse_are_refused_in_one_line(monkeypatch, capsys, files, tmp_path, row,
                                                                        message):
    lat, lon = 22.3, 114.2
    home = f"0\t1\t0\t16\t0\t0\t0\t0\t{lat}\t{lon}\t0\t1"
    path = tmp_path / "bad.waypoints"
    path.write_text("QGC WPL 110\n" + home + "\n" + row.format(lat=lat + 1e-5, lon=lon + 1e-5) + "\n")
    code, _, err = run(monkeypatch, capsys, "simulate", path, "--map", files["map"], "-o", tmp_path / "r",
                       "--lat", lat, "--lon", lon)
    assert message in one_line_error(code, err)
    assert not (tmp_path / "r").exists()
