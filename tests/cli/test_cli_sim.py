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


def test_a_lost_tether_under_the_deck_with_ardusubs_defaults_ends_against_the_deck(monkeypatch, capsys, files, plan):
    out = files["dir"] / "faulted"
    code, stdout, err = run(monkeypatch, capsys, "simulate", plan, "--map", files["map"], "-o", out,
                            "--fault", "comm-loss@5", "--seed", 3)
    assert code == 1, err  # a contact: the plan's failsafe outcome under the deck
    # Heartbeats at 1 Hz: the last one at 4 s, the 3 s timeout passed at the first sample after 7 s.
    assert "safety: comm-loss at 7.02 s" in stdout
    assert "response (ardusub): disarm (FS_PILOT_INPUT = 2), outcome contact" in stdout and "hull: CONTACT" in stdout
    summary = json.loads((out / "summary.json").read_text())
    assert summary["failsafe"]["outcome"] == "contact" and summary["navigation"] == "ekf"
    assert not (out / "escape.waypoints").exists()


def test_the_planned_escape_is_flown_by_the_companion_and_written_as_a_mission(monkeypatch, capsys, files, plan):
    from pierguard.mission.formats import read_mission_file

    out = files["dir"] / "escaped"
    code, stdout, err = run(monkeypatch, capsys, "simulate", plan, "--map", files["map"], "-o", out,
                            "--fault", "comm-loss@5", "--seed", 3, "--response", "pierguard")
    assert code == 0, err
    assert stdout.startswith("surfaced after") and "response (pierguard): escape, outcome surfaced" in stdout
    events = json.loads((out / "events.json").read_text())
    assert [e["kind"] for e in events[:3]] == ["trigger:comm-loss", "failsafe", "escape"]
    summary = json.loads((out / "summary.json").read_text())
    home, items, parameters = read_mission_file(out / "escape.waypoints")
    assert len(items) == len(summary["escape_route"]) and parameters["FS_GCS_ENABLE"] == 1


def test_runs_report_the_contact_probability_and_resume(monkeypatch, capsys, files, plan):
    out = files["dir"] / "runs"
    code, stdout, err = run(monkeypatch, capsys, "simulate", plan, "--map", files["map"], "-o", out, "--runs", 3,
                            "--max-current", 0.2)
    assert code == 0, err
    summary = json.loads((out / "summary.json").read_text())
    rows = [json.loads(line) for line in (out / "runs.jsonl").read_text().splitlines()]
    assert summary["runs"] == 3 and len(rows) == 3 and summary["contact_probability"]["contacts"] == 0
    assert summary["min_hull_clearance_m"]["min"] == min(r["min_hull_clearance_m"] for r in rows)
    assert "3 runs: 0 with a hull contact" in stdout
    code, stdout, err = run(monkeypatch, capsys, "simulate", plan, "--map", files["map"], "-o", out, "--runs", 3,
                            "--max-current", 0.2)
    assert code == 0, err
    assert len((out / "runs.jsonl").read_text().splitlines()) == 3  # nothing flown again
    assert json.loads((out / "summary.json").read_text())["min_hull_clearance_m"] == summary["min_hull_clearance_m"]


def test_runs_flown_on_ray_are_the_runs_flown_here(monkeypatch, capsys, files, plan, ray_local):
    rows = {}
    for where, extra in (("here", []), ("ray", ["--ray", ray_local])):
        out = files["dir"] / f"runs-{where}"
        code, stdout, err = run(monkeypatch, capsys, "simulate", plan, "--map", files["map"], "-o", out, "--runs", 2,
                                "--max-current", 0.2, "--seed", 4, *extra)
        assert code == 0, err
        rows[where] = sorted((json.loads(line) for line in (out / "runs.jsonl").read_text().splitlines()),
                             key=lambda r: r["index"])
    assert [r["index"] for r in rows["here"]] == [0, 1] and rows["here"] == rows["ray"]


def test_a_ray_address_that_does_not_answer_is_one_line_and_writes_nothing(monkeypatch, capsys, files, plan):
    out = files["dir"] / "runs-nowhere"
    code, _, err = run(monkeypatch, capsys, "simulate", plan, "--map", files["map"], "-o", out, "--runs", 2,
                       "--ray", "127.0.0.1:1")
    assert "no Ray cluster answers" in one_line_error(code, err)
    assert not out.exists()


@pytest.mark.parametrize("extra, message", [
    (["--fault", "gust@4"], "KIND@SECONDS"),
    (["--current", "nan", "0", "0"], "--current must be three finite numbers"),
    (["--current", "100", "0", "0"], "--current 100 0 0: 100.00 m/s is beyond the 0.69 m/s"),
    (["--current", "0", "0.75", "0"], "is beyond the 0.69 m/s"),
    (["--speed", "0"], "speed must lie in"),
    (["--speed", "3"], "speed must lie in"),
    (["--navigation", "kalman"], "--navigation 'kalman'"),
    (["--dvl", "none"], "needs a position source"),
    (["--navigation", "ideal", "--dvl", "a50"], "need --navigation ekf"),
    (["--usbl", "lbl"], "--usbl 'lbl'"),
    (["--response", "panic"], "--response 'panic'"),
    (["--runs", "0"], "--runs 0: give 1 to"),
    (["--runs", "5", "--max-current", "3"], "is beyond the 0.69 m/s"),
    (["--params", "missing.param"], "no such .param file"),
])
def test_bad_options_are_one_line_errors(monkeypatch, capsys, files, plan, extra, message):
    out = files["dir"] / "bad"
    code, _, err = run(monkeypatch, capsys, "simulate", plan, "--map", files["map"], "-o", out, *extra)
    assert message in one_line_error(code, err)
    assert not out.exists()


def test_a_param_file_with_an_unknown_name_is_refused(monkeypatch, capsys, files, plan, tmp_path):
    params = tmp_path / "typo.param"
    params.write_text("FS_GCS_ENABLE,1\nFS_GSC_TIMEOUT,9\n")
    code, _, err = run(monkeypatch, capsys, "simulate", plan, "--map", files["map"], "-o", tmp_path / "r", "--params",
                       params)
    assert "unknown ArduSub parameter FS_GSC_TIMEOUT" in one_line_error(code, err)
    assert not (tmp_path / "r").exists()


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


def test_a_flight_the_battery_cannot_last_is_refused_before_it_flies(monkeypatch, capsys, files, tmp_path):
    back_and_forth = [[1.25, 6.25, 4.25], [12.25, 6.25, 4.25]] * 700  # 15 km: over four hours at 0.5 m/s
    long = tmp_path / "long.json"
    long.write_text(json.dumps({"status": "solved", "path": back_and_forth, "clearance": 0.5}))
    code, _, err = run(monkeypatch, capsys, "simulate", long, "--map", files["map"], "-o", tmp_path / "r")
    assert "beyond the pack's usable 207 Wh: fly it in parts" in one_line_error(code, err)
    assert not (tmp_path / "r").exists()
