"""A run as the MAVLink telemetry log (``.tlog``) QGroundControl and MAVProxy record from an ArduSub vehicle.

Each MAVLink 2 packet is preceded by its receive time, a big-endian 64-bit count of
microseconds since the Unix epoch. The log is one stream: the messages are put in
time order first and then packed, so the sequence numbers run 0, 1, 2, ... mod 256
and a reader counts no lost packets. The vehicle speaks as ArduSub does (system 1,
component 1, ``MAV_TYPE_SUBMARINE``), with ArduSub's conventions:

- Position, attitude and heading as the vehicle believes them (its navigation
  estimate), as a real vehicle's log has them; velocities as flown.
- ``LOCAL_POSITION_NED`` from an origin on the water surface above the map origin,
  z down (z is the depth); ``GLOBAL_POSITION_INT`` where the run has a geo origin.
- The Bar30 (external pressure) as ``SCALED_PRESSURE2``, the enclosure's barometer as
  ``SCALED_PRESSURE``; IMU and magnetometer as ``SCALED_IMU2``.
- A reading that is NaN is sent as the driver would: a float field carries NaN; an
  integer message (``SCALED_IMU2``) is not sent while its reading is NaN.
- ``STATUSTEXT`` longer than 50 characters in chunks with ``id`` and ``chunk_seq``.
- ``VFR_HUD``, ``SYS_STATUS``, ``BATTERY_STATUS`` (:mod:`pierguard.sim.battery`) and
  ``SERVO_OUTPUT_RAW`` (PWM from thrust), so a replay shows depth, heading, battery and thrusters.
- HEARTBEAT's system status turns CRITICAL from the first safety trigger; SYS_STATUS
  clears a sensor's health bit while it reads NaN or beyond its range.
- The mode as flown: AUTO while the mission runs, GUIDED along the escape route,
  then POSHOLD at the mission's end or SURFACE once the escape reaches open water;
  after an ArduSub failsafe, disarmed (the armed flag cleared), SURFACE, ALT_HOLD or MANUAL;
  a HEARTBEAT goes out at each change of mode as well as at its rate.

Rates follow ArduSub's stream groups at :data:`RATES`; times start at :data:`EPOCH` so
that the same seed gives the same file.
"""

from __future__ import annotations

import struct
from typing import NamedTuple

import numpy as np

from pierguard.mission.geo import to_geodetic
from pierguard.sim.frames import enu_to_ned, ned_to_enu, rotation, wrap
from pierguard.sim.sensors import ATMOSPHERE, PRESSURE_RANGE
from pierguard.sim.simrun import MODES, SimRun
from pierguard.sim.thrusters import thrust_share
from pierguard.sim.vehicle import GRAVITY

EPOCH = 1_767_225_600.0
"""s: 2026-01-01T00:00:00Z, the start time written into logs."""
RATES = {"HEARTBEAT": 1.0, "SYS_STATUS": 1.0, "BATTERY_STATUS": 1.0, "ATTITUDE": 10.0, "VFR_HUD": 4.0,
         "SCALED_IMU2": 25.0, "SCALED_PRESSURE": 5.0, "SCALED_PRESSURE2": 5.0, "LOCAL_POSITION_NED": 5.0,
         "GLOBAL_POSITION_INT": 5.0, "SERVO_OUTPUT_RAW": 10.0}
"""Hz of each message (ArduSub's SRn_EXTRA1, SRn_EXTRA2, SRn_EXT_STAT, SRn_RAW_SENS, SRn_POSITION, SRn_RC_CHAN)."""
ARDUSUB_MODE = {"ALT_HOLD": 2, "AUTO": 3, "GUIDED": 4, "SURFACE": 9, "POSHOLD": 16, "MANUAL": 19}
"""ArduSub's custom mode numbers (``ArduSub/mode.h``)."""
FIELD_NED = np.array([350.0, 0.0, 400.0])
"""mG: the Earth's field model, north and down (350 mG horizontal, as the heading noise assumes; 49 degrees dip)."""
SENSORS = 0x1 | 0x2 | 0x4 | 0x8 | 0x8000
"""SYS_STATUS sensor bits present, enabled and healthy: 3D gyro, accelerometer, magnetometer, absolute pressure,
motor outputs."""
PWM_DEADBAND = 25.0
PWM_SPAN = 400.0
"""us: the T200 ESC's dead band around 1500 us and the span to full thrust (1100 .. 1900 us); thrust grows about
as the square of the command beyond the dead band (Blue Robotics' published curve, approximated)."""
TEXT_LENGTH = 50
INT16 = 32767


def _every(times: np.ndarray, rate: float) -> np.ndarray:
    """Indices of the samples that start each 1/rate window."""
    slots = np.floor(times * rate + 1e-9).astype(np.int64)
    return np.flatnonzero(np.r_[True, np.diff(slots) > 0])


def flown_modes(run: SimRun) -> list[str]:
    """ArduSub's mode name at each sample (see the module notes)."""
    names = {"mission": "AUTO", "escape": "GUIDED", "done": "POSHOLD" if run.outcome == "arrived" else "SURFACE",
             "disarmed": "AUTO", "surface": "SURFACE", "depth-hold": "ALT_HOLD", "manual": "MANUAL"}
    return [names[MODES[m]] for m in run.mode]


def health(reading: np.ndarray) -> int:
    """SYS_STATUS health bits of one IMU record (:data:`~pierguard.sim.sensors.IMU_DTYPE`): a sensor reading NaN or
    beyond its range is unhealthy."""
    bits = SENSORS
    if not np.all(np.isfinite(reading["gyro"])):
        bits &= ~0x1
    if not np.all(np.isfinite(reading["accel"])):
        bits &= ~0x2
    if not np.isfinite(reading["heading"]):
        bits &= ~0x4
    if not (np.isfinite(reading["pressure"]) and PRESSURE_RANGE[0] <= reading["pressure"] <= PRESSURE_RANGE[1]):
        bits &= ~0x8
    return bits


def pwm(thrusts: np.ndarray) -> np.ndarray:
    """T200 command (..., 8) us for thrusts (..., 8) N (see :data:`PWM_SPAN`)."""
    share = np.clip(thrust_share(thrusts), 0.0, 1.0)
    step = np.where(share > 0, PWM_DEADBAND + (PWM_SPAN - PWM_DEADBAND) * np.sqrt(share), 0.0)
    return np.round(1500.0 + np.sign(thrusts) * step).astype(np.int64)


def text_chunks(text: str, ident: int) -> list[tuple[bytes, int, int]]:
    """``(text, id, chunk_seq)`` of a STATUSTEXT: one with id 0 when it fits, else 50-byte chunks sharing ``ident``,
    the last shorter than 50 (an empty one follows a text of whole chunks) so a reader knows it ended."""
    data = text.encode("ascii", "replace")
    if len(data) <= TEXT_LENGTH:
        return [(data, 0, 0)]
    pieces = [data[k:k + TEXT_LENGTH] for k in range(0, len(data), TEXT_LENGTH)]
    if len(pieces[-1]) == TEXT_LENGTH:
        pieces.append(b"")
    return [(piece, ident, k) for k, piece in enumerate(pieces)]


def _int16(values) -> list[int]:
    return [int(np.clip(round(float(v)), -INT16, INT16)) for v in values]


class Series(NamedTuple):
    """A run's samples as the log reports them (n rows each)."""

    time: np.ndarray
    """s (n,)."""
    states: np.ndarray
    """The true states (n,) of :data:`~pierguard.sim.vehicle.STATE_DTYPE`."""
    imu: np.ndarray
    """The readings (n,) of :data:`~pierguard.sim.sensors.IMU_DTYPE`."""
    believed: np.ndarray
    """NED position (n, 3) m the vehicle believes."""
    attitude: np.ndarray
    """Euler angles (n, 3) rad the vehicle believes."""
    depth: np.ndarray
    """m (n,) below the simulated surface (which the Bar30 reads from), as believed."""
    velocity: np.ndarray
    """NED velocity (n, 3) m/s as flown."""
    modes: list
    """ArduSub's mode name at each sample (:func:`flown_modes`)."""
    pack: dict
    """The battery over the run (:attr:`SimRun.pack`)."""

    @classmethod
    def of(cls, run: SimRun) -> Series:
        states = run.states
        origin = run.route.origin
        surface_z = float(run.settings.get("surface_z", origin.surface_z if origin is not None else 0.0))
        believed = enu_to_ned(run.estimate[:, :3]) if run.estimate is not None else states["position"]
        attitude = run.estimate[:, 3:6] if run.estimate is not None else states["attitude"]
        rotations = np.array([rotation(*angles) for angles in states["attitude"]])
        velocity = np.einsum("nij,nj->ni", rotations, states["velocity"])
        return cls(run.time, states, run.imu, believed, attitude, believed[:, 2] + surface_z, velocity,
                   flown_modes(run), run.pack)

    def boot(self, i: int) -> int:
        """ms since boot of sample ``i``."""
        return int(round(1000 * self.time[i]))


class Records:
    """The log's messages with their times, in the order they are added (the tie-break of equal times)."""

    def __init__(self) -> None:
        self.records: list[tuple[float, int, object]] = []

    def add(self, when: float, message) -> None:
        self.records.append((float(when), len(self.records), message))

    def packed(self, mav) -> bytes:
        """The messages in time order, each after its receive time, numbered 0, 1, 2, ... mod 256."""
        out = bytearray()
        for when, _, message in sorted(self.records, key=lambda r: (r[0], r[1])):
            out += struct.pack(">Q", int(round((EPOCH + when) * 1e6))) + message.pack(mav)
            mav.seq = (mav.seq + 1) % 256
        return bytes(out)


def tlog_bytes(run: SimRun) -> bytes:
    """The run as a MAVLink 2 telemetry log (see the module notes)."""
    from pymavlink.dialects.v20 import ardupilotmega as mavlink

    mav = mavlink.MAVLink(None, srcSystem=1, srcComponent=1)
    series = Series.of(run)
    log = Records()
    _add_status(log, mav, mavlink, run, series)
    _add_motion(log, mav, series)
    _add_sensors(log, mav, series)
    _add_position(log, mav, run, series)
    _add_texts(log, mav, mavlink, run)
    return log.packed(mav)


def _add_status(log: Records, mav, mavlink, run: SimRun, series: Series) -> None:
    """HEARTBEAT (at its rate and at each change of mode, so the last one shows), SYS_STATUS and BATTERY_STATUS."""
    t, pack = series.time, series.pack
    changes = np.flatnonzero(np.diff(run.mode)) + 1
    tripped = min((e.time for e in run.events if e.kind.startswith(("trigger", "contact"))), default=np.inf)
    flags = (mavlink.MAV_MODE_FLAG_SAFETY_ARMED | mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
             | mavlink.MAV_MODE_FLAG_STABILIZE_ENABLED | mavlink.MAV_MODE_FLAG_GUIDED_ENABLED)
    for i in np.union1d(_every(t, RATES["HEARTBEAT"]), changes):
        status = mavlink.MAV_STATE_CRITICAL if t[i] >= tripped else mavlink.MAV_STATE_ACTIVE
        armed = flags if MODES[run.mode[i]] != "disarmed" else flags & ~mavlink.MAV_MODE_FLAG_SAFETY_ARMED
        log.add(t[i], mav.heartbeat_encode(mavlink.MAV_TYPE_SUBMARINE, mavlink.MAV_AUTOPILOT_ARDUPILOTMEGA, armed,
                                           ARDUSUB_MODE[series.modes[i]], status))
    for i in _every(t, RATES["SYS_STATUS"]):
        log.add(t[i], mav.sys_status_encode(SENSORS, SENSORS, health(series.imu[i]), 0,
                                            int(round(pack["voltage"][i] * 1000)), int(round(pack["current"][i] * 100)),
                                            int(round(100 * pack["charge"][i])), 0, 0, 0, 0, 0, 0))
    for i in _every(t, RATES["BATTERY_STATUS"]):
        cells = [int(round(pack["voltage"][i] * 1000))] + [65535] * 9
        log.add(t[i], mav.battery_status_encode(0, mavlink.MAV_BATTERY_FUNCTION_ALL, mavlink.MAV_BATTERY_TYPE_LION,
                                                INT16, cells, int(round(pack["current"][i] * 100)),
                                                int(round(pack["used_ah"][i] * 1000)),
                                                int(round(pack["energy_wh"][i] * 36)),
                                                int(round(100 * pack["charge"][i]))))


def _add_motion(log: Records, mav, series: Series) -> None:
    """ATTITUDE (believed angles, true rates) and VFR_HUD."""
    t, states, velocity = series.time, series.states, series.velocity
    for i in _every(t, RATES["ATTITUDE"]):
        log.add(t[i], mav.attitude_encode(series.boot(i), *map(float, wrap(series.attitude[i])),
                                          *map(float, states["rates"][i])))
    for i in _every(t, RATES["VFR_HUD"]):
        share = thrust_share(states["thrust"][i])
        heading = int(np.degrees(series.attitude[i, 2]) % 360) % 360
        speed = float(np.hypot(velocity[i, 0], velocity[i, 1]))
        log.add(t[i], mav.vfr_hud_encode(speed, speed, heading, int(round(100 * min(share.max(), 1.0))),
                                         float(-series.depth[i]), float(-velocity[i, 2])))


def _add_sensors(log: Records, mav, series: Series) -> None:
    """SCALED_IMU2 (IMU and magnetometer; none while a reading is NaN), SCALED_PRESSURE and SCALED_PRESSURE2."""
    t, imu, states = series.time, series.imu, series.states
    for i in _every(t, RATES["SCALED_IMU2"]):
        reading = imu[i]
        if not (np.all(np.isfinite(reading["accel"])) and np.all(np.isfinite(reading["gyro"]))
                and np.isfinite(reading["heading"])):
            continue  # the driver sends no integer sample for a reading it does not have
        acc = reading["accel"] / GRAVITY * 1000.0
        gyro = reading["gyro"] * 1000.0
        roll, pitch, _ = states["attitude"][i]
        measured = rotation(float(roll), float(pitch), float(reading["heading"]))
        mag = measured.T @ FIELD_NED
        log.add(t[i], mav.scaled_imu2_encode(series.boot(i), *_int16(acc), *_int16(gyro), *_int16(mag)))
    for i in _every(t, RATES["SCALED_PRESSURE"]):
        log.add(t[i], mav.scaled_pressure_encode(series.boot(i), ATMOSPHERE, 0.0, 2500))
    for i in _every(t, RATES["SCALED_PRESSURE2"]):
        log.add(t[i], mav.scaled_pressure2_encode(series.boot(i), float(imu["pressure"][i]), 0.0, 1500))


def _add_position(log: Records, mav, run: SimRun, series: Series) -> None:
    """LOCAL_POSITION_NED, SERVO_OUTPUT_RAW and, where the run has a geo origin, GLOBAL_POSITION_INT."""
    t, believed, depth, velocity = series.time, series.believed, series.depth, series.velocity
    for i in _every(t, RATES["LOCAL_POSITION_NED"]):
        log.add(t[i], mav.local_position_ned_encode(series.boot(i), float(believed[i, 0]), float(believed[i, 1]),
                                                    float(depth[i]), *map(float, velocity[i])))
    for i in _every(t, RATES["SERVO_OUTPUT_RAW"]):
        log.add(t[i], mav.servo_output_raw_encode(int(round(1e6 * t[i])) % 2**32, 0,
                                                  *map(int, pwm(series.states["thrust"][i]))))
    if run.route.origin is None:
        return
    geodetic = to_geodetic(ned_to_enu(believed), run.route.origin)
    for i in _every(t, RATES["GLOBAL_POSITION_INT"]):
        lat, lon, alt = geodetic[i]
        heading = int(round(np.degrees(series.attitude[i, 2]) % 360 * 100)) % 36000
        log.add(t[i], mav.global_position_int_encode(series.boot(i), int(round(lat * 1e7)), int(round(lon * 1e7)),
                                                     int(round(alt * 1000)), int(round(-depth[i] * 1000)),  # home: surface
                                                     *_int16(velocity[i] * 100), heading))


def _add_texts(log: Records, mav, mavlink, run: SimRun) -> None:
    """Every event as STATUSTEXT: triggers and contacts critical, camera actions information, the rest warnings."""
    for ident, event in enumerate(run.events, start=1):
        severity = (mavlink.MAV_SEVERITY_CRITICAL if event.kind.startswith(("trigger", "contact"))
                    else mavlink.MAV_SEVERITY_INFO if event.kind.startswith("camera") else mavlink.MAV_SEVERITY_WARNING)
        for text, chunk_id, seq in text_chunks(f"{event.kind}: {event.message}", ident % 65536 or 1):
            log.add(event.time, mav.statustext_encode(severity, text, chunk_id, seq))
