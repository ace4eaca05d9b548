"""Run folders and telemetry logs: the .tlog through pymavlink, IMU readers for every source, bad logs refused."""

import json
import struct

import numpy as np
import pytest
from sim.worlds import ROUTE, pier

from pierguard.errors import PierGuardError
from pierguard.mission.geo import GeoOrigin
from pierguard.sim import Fault, Route, simulate
from pierguard.sim.imu_logs import read_imu
from pierguard.sim.logs import EPOCH, FILES, IMU_COLUMNS, RATES, STATE_COLUMNS, read_run, write_run
from pierguard.sim.vehicle import GRAVITY


@pytest.fixture(scope="module")
def run():
    route = Route(ROUTE, clearance=0.5, origin=GeoOrigin(22.42, 114.21, 8.0))
    return simulate(pier(), route, faults=(Fault("imu-frozen", 20.0),), rng=5)


@pytest.fixture(scope="module")
def folder(run, tmp_path_factory):
    return write_run(run, tmp_path_factory.mktemp("runs") / "run")


def test_the_folder_holds_every_file_and_nothing_half_written(folder):
    # every file of a run with an escape (its planned escape as a mission); runs.jsonl is a run set's alone
    assert sorted(p.name for p in folder.iterdir()) == sorted(set(FILES) - {"runs.jsonl"})
    assert not any(p.name.startswith(".") for p in folder.parent.iterdir())
    summary = json.loads((folder / "summary.json").read_text())
    assert summary["outcome"] == "surfaced" and summary["trigger"]["kind"] == "trigger:sensor"


def test_tlog_opens_with_pymavlink_and_carries_ardusub_messages_at_their_rates(run, folder):
    from pymavlink import mavutil

    log = mavutil.mavlink_connection(str(folder / "run.tlog"))
    counts, first, texts, heartbeat = {}, None, [], None
    while (message := log.recv_match()) is not None:
        kind = message.get_type()
        counts[kind] = counts.get(kind, 0) + 1
        first = first if first is not None else message._timestamp
        if kind == "STATUSTEXT":
            texts.append(message.text)
        if kind == "HEARTBEAT" and heartbeat is None:
            heartbeat = message
    assert "BAD_DATA" not in counts
    assert heartbeat.type == mavutil.mavlink.MAV_TYPE_SUBMARINE
    assert heartbeat.autopilot == mavutil.mavlink.MAV_AUTOPILOT_ARDUPILOTMEGA
    assert first == pytest.approx(EPOCH)
    for kind, rate in RATES.items():
        if kind == "HEARTBEAT":
            continue
        expected = int(np.floor(run.duration * rate + 1e-9)) + 1
        assert counts[kind] == expected, kind
    changes = int(np.count_nonzero(np.diff(run.mode)))  # escape, then surfaced: a heartbeat at each change as well
    assert changes == 2 and counts["HEARTBEAT"] == int(np.floor(run.duration + 1e-9)) + 1 + changes
    assert any(text.startswith("trigger:sensor") for text in texts)


def test_global_positions_follow_the_geo_origin(folder):
    from pymavlink import mavutil

    log = mavutil.mavlink_connection(str(folder / "run.tlog"))
    message = log.recv_match(type="GLOBAL_POSITION_INT")
    assert message.lat == pytest.approx(22.42e7, abs=2e3) and message.lon == pytest.approx(114.21e7, abs=2e3)
    assert message.relative_alt == pytest.approx((ROUTE[0][2] - 8.0) * 1000, abs=20)


def test_imu_series_agree_across_the_run_folder_and_the_tlog(run, folder):
    from_csv = read_imu(folder)
    from_tlog = read_imu(folder / "run.tlog")
    assert len(from_csv.time) == len(run.time)
    np.testing.assert_allclose(from_csv.accel[:, 2].mean(), -GRAVITY, atol=0.05)
    # The tlog holds 25 Hz samples rounded to milli-g and mrad/s.
    assert len(from_tlog.time) == int(np.floor(run.duration * RATES["SCALED_IMU2"] + 1e-9)) + 1
    picked = np.searchsorted(from_csv.time, from_tlog.time - 1e-6)
    np.testing.assert_allclose(from_tlog.accel, from_csv.accel[picked], atol=GRAVITY * 5e-4 + 1e-9)
    np.testing.assert_allclose(from_tlog.gyro, from_csv.gyro[picked], atol=5e-4 + 1e-9)


def write_dataflash(path, rows):
    """A dataflash log with one FMT and IMU messages, packed with pymavlink's own format table."""
    from pymavlink.DFReader import FORMAT_TO_STRUCT

    head = b"\xa3\x95"
    fmt, columns = "QBffffff", "TimeUS,I,GyrX,GyrY,GyrZ,AccX,AccY,AccZ"
    body = "<" + "".join(FORMAT_TO_STRUCT[c][0] for c in fmt)
    length = 3 + struct.calcsize(body)
    fmt_body = "<" + "".join(FORMAT_TO_STRUCT[c][0] for c in "BBnNZ")
    data = head + bytes([128]) + struct.pack(fmt_body, 128, 89, b"FMT", b"BBnNZ", b"Type,Length,Name,Format,Columns")
    data += head + bytes([128]) + struct.pack(fmt_body, 200, length, b"IMU", fmt.encode(), columns.encode())
    for row in rows:
        data += head + bytes([200]) + struct.pack(body, *row)
    path.write_bytes(data)


def test_dataflash_imu_messages_are_read_in_si_units(tmp_path):
    rows = [(1_000_000 + 2500 * k, 0, 0.01 * k, 0.0, -0.01, 0.1, 0.2, -9.8) for k in range(40)]
    rows += [(1_000_000 + 2500 * k, 1, 9.0, 9.0, 9.0, 9.0, 9.0, 9.0) for k in range(40)]  # a second IMU: ignored
    write_dataflash(tmp_path / "flight.bin", rows)
    series = read_imu(tmp_path / "flight.bin")
    assert len(series.time) == 40 and series.source == "dataflash IMU"
    np.testing.assert_allclose(series.time, 0.0025 * np.arange(40))
    np.testing.assert_allclose(series.gyro[:, 0], 0.01 * np.arange(40), rtol=1e-6)
    np.testing.assert_allclose(series.accel[-1], [0.1, 0.2, -9.8], rtol=1e-6)


def test_the_csv_columns_are_the_records_fields_in_the_documented_layout(run, folder):
    assert STATE_COLUMNS == ["t", "x", "y", "z", "roll", "pitch", "yaw", "u", "v", "w", "p", "q", "r",
                             *(f"thrust{i}" for i in range(1, 9)), "cross_track", "mode"]
    assert IMU_COLUMNS == ["t", "xacc", "yacc", "zacc", "xgyro", "ygyro", "zgyro", "pressure_mbar", "depth_m",
                           "heading_rad"]
    state = np.loadtxt(folder / "state.csv", delimiter=",", skiprows=1)
    imu = np.loadtxt(folder / "imu.csv", delimiter=",", skiprows=1)
    column = {name: i for i, name in enumerate(STATE_COLUMNS)}
    np.testing.assert_allclose(state[:, column["roll"]:column["yaw"] + 1], run.states["attitude"], rtol=1e-8, atol=1e-9)
    np.testing.assert_allclose(state[:, column["thrust1"]:column["thrust8"] + 1], run.state[:, 12:20], rtol=1e-8,
                               atol=1e-9)
    np.testing.assert_allclose(imu[:, 7], run.imu["pressure"], rtol=1e-8)
    np.testing.assert_allclose(imu[:, 4:7], run.imu["gyro"], rtol=1e-8, atol=1e-12, equal_nan=True)


def test_run_folder_reads_back_the_trajectory(run, folder):
    flown = read_run(folder)
    np.testing.assert_allclose(flown["position"], run.position, rtol=1e-5, atol=1e-5)
    assert flown["events"][0]["kind"] == "trigger:sensor"


@pytest.mark.parametrize("name, content, message", [
    ("empty.tlog", b"", "empty"),
    ("noise.tlog", bytes(range(256)) * 8, "no IMU messages"),
    ("noise.bin", b"\x00\x01garbage" * 50, "not an ArduPilot dataflash log"),
    ("damaged.bin", b"\xa3\x95" + bytes(range(256)) * 8, "no IMU messages|damaged dataflash"),
    ("short.csv", b"t,xacc,yacc,zacc,xgyro,ygyro,zgyro\n0,1,2,3,4,5,6\n", "at least two"),
    ("cols.csv", b"t,a\n0,1\n", "missing xacc"),
    ("words.csv", b"t,xacc\nx,y\n", "not a numeric CSV"),
    ("log.txt", b"hello", "unknown log type"),
])
def test_bad_logs_get_one_line_errors(tmp_path, capsys, name, content, message):
    (tmp_path / name).write_bytes(content)
    with pytest.raises(PierGuardError, match=message) as caught:
        read_imu(tmp_path / name)
    assert "\n" not in str(caught.value)
    assert capsys.readouterr().out == ""  # the readers' own chatter stays off the terminal


def test_a_folder_with_other_files_is_not_overwritten(run, tmp_path):
    (tmp_path / "notes.txt").write_text("keep me")
    with pytest.raises(PierGuardError, match="holds other files"):
        write_run(run, tmp_path)
    assert (tmp_path / "notes.txt").read_text() == "keep me"


def test_an_interrupted_write_keeps_the_previous_run_and_leaves_no_partial_files(run, tmp_path, monkeypatch):
    import pierguard.sim.logs as logs

    destination = write_run(run, tmp_path / "run")
    before = (destination / "summary.json").read_text()

    def interrupted(_run):
        raise KeyboardInterrupt

    monkeypatch.setattr(logs, "tlog_bytes", interrupted)
    with pytest.raises(KeyboardInterrupt):
        write_run(run, destination)
    assert (destination / "summary.json").read_text() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]
