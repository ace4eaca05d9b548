"""The .tlog replayed as QGroundControl and mavlogdump read it: one stream, no lost packets, ArduSub's conventions,
every field in its MAVLink range and equal to the simulated state it reports."""

import dataclasses

import numpy as np
import pytest
from sim.worlds import ROUTE, pier

from pierguard.mission.geo import GeoOrigin
from pierguard.sim import Fault, Route, simulate
from pierguard.sim.battery import HOTEL_LOAD_W
from pierguard.sim.frames import rotation
from pierguard.sim.safety import Event
from pierguard.sim.sensors import ATMOSPHERE
from pierguard.sim.tlog import EPOCH, FIELD_NED, RATES, text_chunks, tlog_bytes, wrap
from pierguard.sim.vehicle import GRAVITY

SURFACE = 8.0  # the test pier's top, where the geo origin puts the surface


def replay(tmp_path, run, name):
    """Every message of the run's .tlog through pymavlink's streaming log reader (what mavlogdump and MAVProxy replay
    read with), and its count of lost packets. (``mavlink_connection`` picks the memory-mapped reader, whose index
    pass reads one message of each type ahead and so counts a loss when the stream restarts, on any log.)"""
    from pymavlink import mavutil

    path = tmp_path / f"{name}.tlog"
    path.write_bytes(tlog_bytes(run))
    log = mavutil.mavlogfile(str(path))
    messages = []
    while (message := log.recv_match()) is not None:
        messages.append(message)
    return messages, log.mav_loss


def of(messages, kind):
    return [m for m in messages if m.get_type() == kind]


@pytest.fixture(scope="module")
def clean():
    return simulate(pier(), Route(ROUTE, clearance=0.5, origin=GeoOrigin(22.42, 114.21, SURFACE)), rng=3)


@pytest.fixture(scope="module")
def escaped():
    return simulate(pier(), Route(ROUTE, clearance=0.5, origin=GeoOrigin(22.42, 114.21, SURFACE)),
                    faults=(Fault("imu-nan", 8.0),), rng=3)


def at(run, message):
    """The run's sample index a message was sent from (its boot time in ms)."""
    return int(np.argmin(np.abs(run.time - message.time_boot_ms / 1000.0)))


def test_one_stream_with_consecutive_sequence_numbers_and_no_lost_packets(tmp_path, clean, escaped):
    for name, run in (("clean", clean), ("escaped", escaped)):
        messages, lost = replay(tmp_path, run, name)
        assert lost == 0 and not of(messages, "BAD_DATA")
        seqs = np.array([m.get_seq() for m in messages])
        assert np.all(np.diff(seqs) % 256 == 1) and seqs[0] == 0
        stamps = np.array([m._timestamp for m in messages])
        assert np.all(np.diff(stamps) >= 0) and stamps[0] == pytest.approx(EPOCH)


def test_every_stream_at_its_rate_with_the_hud_messages(tmp_path, clean):
    messages, _ = replay(tmp_path, clean, "clean")
    for kind, rate in RATES.items():
        extra = 1 if kind == "HEARTBEAT" else 0  # the one at the mission's end, when the mode changes to POSHOLD
        assert len(of(messages, kind)) == int(np.floor(clean.duration * rate + 1e-9)) + 1 + extra, kind


def test_positions_count_from_the_surface_z_down_and_agree_with_the_global_altitude(tmp_path, clean):
    messages, _ = replay(tmp_path, clean, "clean")
    local = of(messages, "LOCAL_POSITION_NED")
    for m in local:
        i = at(clean, m)
        depth = SURFACE - clean.position[i, 2]
        assert m.z == pytest.approx(depth, abs=1e-5)
        assert m.x == pytest.approx(clean.position[i, 1], abs=1e-5) and m.y == pytest.approx(clean.position[i, 0], abs=1e-5)
    for g in of(messages, "GLOBAL_POSITION_INT"):
        depth = SURFACE - clean.position[at(clean, g), 2]
        assert g.relative_alt == pytest.approx(-1000 * depth, abs=1.0) and 0 <= g.hdg < 36000
    hud = of(messages, "VFR_HUD")
    assert all(0 <= h.heading < 360 and 0 <= h.throttle <= 100 for h in hud)
    assert hud[len(hud) // 2].alt == pytest.approx(-(SURFACE - clean.position[at(clean, local[len(local) // 2]), 2]), abs=0.2)


def test_attitude_is_wrapped_and_equals_the_state(tmp_path, clean):
    messages, _ = replay(tmp_path, clean, "clean")
    for m in of(messages, "ATTITUDE"):
        s = clean.state[at(clean, m)]
        assert -np.pi <= m.yaw <= np.pi and -np.pi <= m.roll <= np.pi and -np.pi <= m.pitch <= np.pi
        assert abs(wrap(m.yaw - s[5])) < 1e-5 and m.roll == pytest.approx(s[3], abs=1e-6)


def test_wrap_keeps_angles_in_one_turn():
    angles = np.array([3.5, -3.5, 2 * np.pi, 7.0, -np.pi, 0.1])
    wrapped = wrap(angles)
    assert np.all((wrapped >= -np.pi) & (wrapped < np.pi))
    np.testing.assert_allclose(np.cos(wrapped), np.cos(angles), atol=1e-12)
    np.testing.assert_allclose(np.sin(wrapped), np.sin(angles), atol=1e-12)


def test_bar30_is_the_second_pressure_sensor_and_the_enclosure_reads_the_atmosphere(tmp_path, clean):
    messages, _ = replay(tmp_path, clean, "clean")
    inside, bar30 = of(messages, "SCALED_PRESSURE"), of(messages, "SCALED_PRESSURE2")
    assert all(m.press_abs == pytest.approx(ATMOSPHERE, abs=1e-3) for m in inside)
    for m in bar30:
        depth = SURFACE - clean.position[at(clean, m), 2]
        hydrostatic = ATMOSPHERE + 1025.0 * GRAVITY * depth / 100.0  # hPa of seawater at that depth
        assert m.press_abs == pytest.approx(hydrostatic, abs=2.0)


def test_the_magnetometer_points_at_the_field_model_and_gives_the_heading(tmp_path, clean):
    messages, _ = replay(tmp_path, clean, "clean")
    for m in of(messages, "SCALED_IMU2")[::5]:
        s = clean.state[at(clean, m)]
        body = np.array([m.xmag, m.ymag, m.zmag], dtype=float)
        assert np.linalg.norm(body) == pytest.approx(np.linalg.norm(FIELD_NED), abs=2.0)
        north = rotation(s[3], s[4], 0.0) @ body  # levelled: yaw is what remains between it and the field
        assert abs(wrap(-np.arctan2(north[1], north[0]) - s[5])) < 0.02


def test_servo_pwm_follows_the_thrust_sign_within_the_esc_range(tmp_path, clean):
    messages, _ = replay(tmp_path, clean, "clean")
    for m in of(messages, "SERVO_OUTPUT_RAW"):
        i = int(np.argmin(np.abs(clean.time - m.time_usec / 1e6)))
        raw = np.array([getattr(m, f"servo{k}_raw") for k in range(1, 9)])
        thrust = clean.states["thrust"][i]
        assert np.all((raw >= 1100) & (raw <= 1900))
        assert np.all(np.sign(raw - 1500) == np.sign(np.round(thrust, 12)))
        assert np.all((np.abs(raw - 1500) >= 25) | (thrust == 0))


def test_the_battery_drains_by_the_energy_the_summary_reports(tmp_path, clean):
    messages, _ = replay(tmp_path, clean, "clean")
    status, battery = of(messages, "SYS_STATUS"), of(messages, "BATTERY_STATUS")
    remaining = [b.battery_remaining for b in battery]
    assert all(0 <= r <= 100 for r in remaining) and remaining == sorted(remaining, reverse=True)
    assert all(13000 < s.voltage_battery < 16900 and s.current_battery >= 0 for s in status)
    used_wh = battery[-1].energy_consumed / 36.0  # hJ
    last = battery[-1]._timestamp - EPOCH
    drawn = clean.energy / 3600.0 * last / clean.duration + HOTEL_LOAD_W * last / 3600.0  # thrusters and hotel load
    assert used_wh == pytest.approx(drawn, rel=0.05, abs=0.03)
    consumed = sum(s.current_battery / 100.0 for s in status[:-1]) / 3.6  # mAh: 1 s between reports
    assert battery[-1].current_consumed == pytest.approx(consumed, rel=0.1)


def test_the_depth_is_the_simulated_surface_s_even_when_the_geo_origin_puts_it_elsewhere(tmp_path):
    run = simulate(pier(), Route(ROUTE, clearance=0.5, origin=GeoOrigin(22.42, 114.21, SURFACE - 1.0)), rng=3)
    messages, _ = replay(tmp_path, run, "shifted")
    for m, p in zip(of(messages, "LOCAL_POSITION_NED"), of(messages, "SCALED_PRESSURE2")):
        bar30_depth = (p.press_abs - ATMOSPHERE) * 100.0 / (1025.0 * GRAVITY)
        assert m.z == pytest.approx(SURFACE - run.position[at(run, m), 2], abs=1e-5)
        assert m.z == pytest.approx(bar30_depth, abs=0.02)


def test_imu_samples_are_the_simulated_readings_in_milli_units(tmp_path, clean):
    messages, _ = replay(tmp_path, clean, "clean")
    for m in of(messages, "SCALED_IMU2"):
        reading = clean.imu[at(clean, m)]
        np.testing.assert_allclose([m.xacc, m.yacc, m.zacc], reading["accel"] / GRAVITY * 1000.0, atol=0.5 + 1e-9)
        np.testing.assert_allclose([m.xgyro, m.ygyro, m.zgyro], reading["gyro"] * 1000.0, atol=0.5 + 1e-9)


def test_modes_as_flown_and_no_imu_sample_while_it_reads_nan(tmp_path, clean, escaped):
    messages, _ = replay(tmp_path, escaped, "escaped")
    modes = [m.custom_mode for m in of(messages, "HEARTBEAT")]
    assert modes[0] == 3 and 4 in modes  # AUTO, then GUIDED along the escape route
    assert list(dict.fromkeys(modes)) == [3, 4, 9] and escaped.outcome == "surfaced"
    times = [m._timestamp - EPOCH for m in of(messages, "HEARTBEAT")]
    assert all((mode == 3) == (when <= 8.0) for mode, when in zip(modes, times))  # the escape starts after 8 s
    assert modes[-1] == 9 and times[-1] == pytest.approx(escaped.duration)  # SURFACE once in open water
    imu = of(messages, "SCALED_IMU2")
    assert max(m.time_boot_ms for m in imu) < 8000
    for m in of(messages, "SYS_STATUS"):  # gyro and accelerometer unhealthy while they read NaN
        assert (m.onboard_control_sensors_health & 0x3 == 0) == (m._timestamp - EPOCH >= 8.0)
    states = [(m.system_status, m._timestamp - EPOCH) for m in of(messages, "HEARTBEAT")]
    assert all((status == 5) == (when >= 8.0) for status, when in states)  # CRITICAL (5) after the trigger
    assert {status for status, _ in states} == {4, 5}
    assert len(imu) == int(np.floor(8.0 * RATES["SCALED_IMU2"] - 1e-9)) + 1
    clean_modes = {m.custom_mode for m in of(replay(tmp_path, clean, "clean")[0], "HEARTBEAT")}
    assert clean_modes == {3, 16} and clean.outcome == "arrived"  # AUTO, then POSHOLD at the end


def test_long_status_texts_come_in_chunks_a_reader_joins(tmp_path, escaped):
    long = Event(9.0, "contact", "the hull touched blocked voxel (10, 4, 3) at (5.01, 2.26, 1.75) m " + "x" * 44, (5.0, 2.3, 1.8))
    escaped = dataclasses.replace(escaped, events=[*escaped.events, long])
    messages, _ = replay(tmp_path, escaped, "escaped")
    texts = of(messages, "STATUSTEXT")
    joined, parts = [], {}
    for m in texts:
        if m.id == 0:
            joined.append(m.text)
            continue
        parts.setdefault(m.id, []).append(m)
    for chunks in parts.values():
        assert [c.chunk_seq for c in chunks] == list(range(len(chunks)))
        assert all(len(c.text) == 50 for c in chunks[:-1]) and len(chunks[-1].text) < 50
        joined.append("".join(c.text for c in chunks))
    expected = [f"{e.kind}: {e.message}" for e in escaped.events]
    assert sorted(joined) == sorted(expected) and len(parts) == 1 and len(next(iter(parts.values()))) == 3


def test_a_text_of_whole_chunks_ends_with_an_empty_one():
    assert text_chunks("x" * 50, 7) == [(b"x" * 50, 0, 0)]
    assert text_chunks("x" * 100, 7) == [(b"x" * 50, 7, 0), (b"x" * 50, 7, 1), (b"", 7, 2)]
    assert text_chunks("y" * 51, 2) == [(b"y" * 50, 2, 0), (b"y", 2, 1)]


def test_an_ardusub_failsafe_shows_as_the_firmware_reports_it(tmp_path):
    from pymavlink.dialects.v20 import ardupilotmega as mavlink

    from pierguard.sim.navigation import Navigation

    route = Route(ROUTE, clearance=0.5, origin=GeoOrigin(22.42, 114.21, SURFACE))
    disarmed = simulate(pier(), route, faults=(Fault("comm-loss", 4.0),), rng=3, navigation=Navigation.of(),
                        response="ardusub")
    held = simulate(pier(), route, faults=(Fault("comm-loss", 4.0),), rng=3, navigation=Navigation.of(),
                    response="ardusub", parameters={"FS_PILOT_INPUT": 0, "FS_GCS_ENABLE": 3})
    for run, mode, armed in ((disarmed, 3, False), (held, 2, True)):
        messages, lost = replay(tmp_path, run, f"failsafe-{mode}")
        beats = of(messages, "HEARTBEAT")
        after = beats[-1]  # the last: after the failsafe        assert lost == 0
        assert after.custom_mode == mode
        assert bool(after.base_mode & mavlink.MAV_MODE_FLAG_SAFETY_ARMED) == armed
        assert beats[0].custom_mode == 3 and beats[0].base_mode & mavlink.MAV_MODE_FLAG_SAFETY_ARMED


def test_the_log_reports_the_estimate_not_the_truth(tmp_path):
    from pierguard.sim.navigation import Navigation

    run = simulate(pier(), Route(ROUTE, clearance=0.5, origin=GeoOrigin(22.42, 114.21, SURFACE)), rng=3,
                   navigation=Navigation.of(), current=None)
    messages, _ = replay(tmp_path, run, "estimate")
    local = of(messages, "LOCAL_POSITION_NED")
    times = np.array([m.time_boot_ms for m in local]) / 1000.0
    index = np.searchsorted(run.time, times - 1e-9)
    believed = run.estimate[index, :3]
    assert np.allclose([m.x for m in local], believed[:, 1], atol=1e-5)  # north = map y
    assert np.allclose([m.y for m in local], believed[:, 0], atol=1e-5)
    assert not np.allclose([m.x for m in local], run.position[index, 1], atol=1e-4)  # the truth differs
