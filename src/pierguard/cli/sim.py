"""The ``simulate`` and ``plot-imu`` commands: fly a plan on the BlueROV2 model, plot a run's IMU."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import numpy as np
import typer

from pierguard.cli.common import (
    ClearanceOpt,
    RayOpt,
    bar_callback,
    clearance_of,
    compiling_notice,
    out,
    output_file,
    progress_bar,
    ray_option,
)
from pierguard.errors import PierGuardError
from pierguard.mission.formats import read_params
from pierguard.mission.mission import DEFAULT_SPEED
from pierguard.sim.aiding import DVLS, USBLS
from pierguard.sim.current import Current
from pierguard.sim.failsafe import check_parameters, check_policy
from pierguard.sim.faults import FAULTS, Fault
from pierguard.sim.flight import flown_coverage, load_flight, origin_of
from pierguard.sim.logs import check_run_dir, write_run
from pierguard.sim.montecarlo import check_runs, fly_runs
from pierguard.sim.navigation import MODES as NAV_MODES
from pierguard.sim.navigation import Navigation
from pierguard.sim.preflight import flight_energy
from pierguard.sim.run import check_holdable
from pierguard.sim.run import simulate as fly
from pierguard.world.io import load_map


def simulate(
    plan_path: Annotated[Path, typer.Argument(help="Plan JSON ('pierguard plan'), mission JSON ('pierguard inspect') or an "
                                                    "exported mission (.waypoints, .wpl, .txt, .plan) to fly as ArduSub runs it.")],
    map_path: Annotated[Path, typer.Option("--map", help="The map the plan was made on (.npz or .3dmap).")],
    output: Annotated[Path, typer.Option("-o", "--output", help="Run folder to write (state.csv, imu.csv, events.json, "
                                                                 "summary.json, run.tlog).")],
    current: Annotated[tuple[float, float, float], typer.Option("--current", help="Mean water current VX VY VZ, m/s, map frame.")] = (0.0, 0.0, 0.0),
    fault: Annotated[Optional[list[str]], typer.Option("--fault", help=f"Inject KIND@SECONDS (repeatable); KIND: {', '.join(FAULTS)}.")] = None,
    seed: Annotated[int, typer.Option(min=0, help="Seed of the current's disturbance and the sensor noise.")] = 0,
    speed: Annotated[Optional[float], typer.Option(help="Cruise speed, m/s (default: the mission's WPNAV_SPEED or speed, else "
                                                        f"{DEFAULT_SPEED:g}).")] = None,
    lat: Annotated[Optional[float], typer.Option(help="Latitude of the map origin an exported mission was written with.")] = None,
    lon: Annotated[Optional[float], typer.Option(help="Longitude of the map origin.")] = None,
    surface_z: Annotated[Optional[float], typer.Option("--surface-z", help="Map z of the surface the mission's altitudes count from (default: the map's).")] = None,
    clearance: ClearanceOpt = None,
    navigation: Annotated[str, typer.Option("--navigation", help=f"What the vehicle steers by: {' or '.join(NAV_MODES)} "
                                                                 "(its own estimate; ideal: the true state).")] = "ekf",
    dvl: Annotated[Optional[str], typer.Option("--dvl", help=f"DVL fitted: {', '.join([*DVLS, 'none'])} (default a50).")] = None,
    usbl: Annotated[Optional[str], typer.Option("--usbl", help=f"USBL fitted: {', '.join([*USBLS, 'none'])} (default none).")] = None,
    response: Annotated[str, typer.Option("--response", help="After a safety trigger: ardusub (the firmware's own failsafe "
                                                             "under the parameters) or pierguard (the planned escape "
                                                             "an on-board companion flies).")] = "ardusub",
    params: Annotated[Optional[Path], typer.Option("--params", help="ArduSub .param file (NAME,VALUE lines) the vehicle "
                                                                   "flies with (default: the mission's own, else ArduSub's defaults).")] = None,
    runs: Annotated[int, typer.Option("--runs", help="Fly N seeded runs (random currents to --max-current, gusts, noise) "
                                                     "in parallel and write DIR/summary.json with the contact probability.")] = 1,
    max_current: Annotated[float, typer.Option("--max-current", help="With --runs: the strongest mean current drawn, m/s.")] = 0.5,
    ray: RayOpt = None,
) -> None:
    """Fly a plan or mission on a 6-DOF BlueROV2 Heavy with its navigation and ArduSub's failsafes; write logs.

    The vehicle steers by its own estimate (IMU, Bar30, compass, DVL, optional USBL); after a safety trigger it does
    what ArduSub does with the mission's parameters (or --response pierguard: the planned escape).

    Inspection missions and exported mission files are flown as ArduSub's AUTO mode runs their items (stops, holds,
    headings, camera actions); the summary re-scores coverage from the flown camera poses.
    """
    import pymavlink  # noqa: F401  (the .tlog needs it: say so before simulating, not after)

    faults = tuple(Fault.parse(text) for text in fault or ())
    nav, extra = _vehicle(navigation, dvl, usbl, response, params)
    check_runs(runs, max_current)
    if ray is not None and runs == 1:
        raise PierGuardError("--ray spreads the runs of --runs N over a cluster; give --runs")
    address = ray_option(ray)
    _check_inputs(output, plan_path, map_path, params)
    grid = load_map(map_path)
    flight = load_flight(plan_path, grid, origin_of(grid, lat, lon, surface_z), speed, clearance_of(grid, clearance)[0])
    parameters = {**flight.parameters, **extra}
    check_holdable(Current(current) if runs == 1 else Current((max_current, 0.0, 0.0)))
    check_energy(flight, max_current if runs > 1 else float(np.linalg.norm(current)))
    check_run_dir(output)
    compiling_notice()
    if runs > 1:
        with progress_bar() as bar:
            report = fly_runs(map_path, grid, plan_path, flight, runs, seed=seed, max_current=max_current, faults=faults,
                              navigation=nav, response=response, parameters=parameters, folder=output,
                              progress=bar_callback(bar), ray=address)
        _print_runs(report, output)
        return
    with progress_bar() as bar:
        run = fly(grid, flight.route, current=Current(current), faults=faults, rng=seed, progress=bar_callback(bar),
                  plan=flight.plan, radius=flight.radius, navigation=nav, response=response, parameters=parameters)
    summary = run.summary()
    if flight.plan is not None:
        summary["flown_coverage"] = flown_coverage(grid, run, flight.camera, flight.route.clearance)
        run.settings["flown_coverage"] = summary["flown_coverage"]
    existed = output.is_dir()
    write_run(run, output)
    _print_run(summary, response)
    for late in (f for f in faults if f.time > run.duration):
        out.print(f"note: --fault {late} came after the run ended at {run.duration:.1f} s; it was never injected")
    out.print(f"wrote {output}" + ("" if existed else " (a new folder)"))
    if summary["hull_contact"] is not None:
        raise typer.Exit(1)


def _vehicle(navigation: str, dvl: str | None, usbl: str | None, response: str, params: Path | None):
    """The navigation the options fit and the ArduSub parameters of ``--params`` (checked)."""
    if navigation == "ideal" and (dvl not in (None, "none") or usbl not in (None, "none")):
        raise PierGuardError("--dvl and --usbl fit sensors to the estimator: they need --navigation ekf")
    nav = Navigation.of(navigation, "a50" if dvl is None else dvl, usbl)
    check_policy(response)
    if params is not None and not params.is_file():
        raise PierGuardError(f"{params}: no such .param file")
    return nav, (check_parameters(read_params(params), params) if params is not None else {})


def _check_inputs(output: Path, *inputs: Path | None) -> None:
    """The run folder is none of the files read (a missing run folder is made, and said so)."""
    for source in inputs:
        if source is not None and source.exists() and output.resolve() == source.resolve():
            raise PierGuardError(f"{output}: is an input this command reads; give a new run folder")


def _print_run(summary: dict, response: str) -> None:
    """A single run's outcome, camera, battery, navigation, safety and hull lines."""
    trigger, contact = summary["trigger"], summary["hull_contact"]
    out.print(f"{summary['outcome']} after {summary['duration_s']:.1f} s; cross-track RMS {summary['cross_track_rms_m']:.3f} m, "
              f"max {summary['cross_track_max_m']:.3f} m; energy {summary['energy_wh']:.2f} Wh; "
              f"{summary['real_time_factor']:.0f}x real time")
    if "flown_coverage" in summary:
        flown = summary["flown_coverage"]
        out.print(f"camera: {summary['stills']} stills, {summary['video_s'] / 60:.1f} min of video; seen from the flown poses: "
                  f"{100 * flown['all']['seen']:.1f} % of all target surface, piles {100 * flown['pile_surface']['seen']:.1f} %, "
                  f"deck underside {100 * flown['deck_underside']['seen']:.1f} %")
    out.print(f"battery: {summary['battery_energy_wh']:.0f} Wh (thrusters {summary['energy_wh']:.0f}, lights and "
              f"electronics {summary['hotel_energy_wh']:.0f}), {100 * summary['battery_charge_end']:.0f} % charge left"
              + ("; WARNING: this run draws into the pack's reserve: fly it in parts, changing the pack between"
                 if summary["battery_exceeded"] else ""))
    out.print(f"navigation: {summary['navigation']}" + ("" if summary["navigation"] == "ideal" else
              f" (DVL {summary['dvl'] or 'none'}, USBL {summary['usbl'] or 'none'}); position error RMS "
              f"{summary['position_error_rms_m']:.2f} m, max {summary['position_error_max_m']:.2f} m")
              + f"; least hull clearance {summary['min_hull_clearance_m']:.2f} m")
    if trigger:
        out.print(f"safety: {trigger['kind'].removeprefix('trigger:')} at {trigger['time']:.2f} s ({trigger['message']})")
        fs = summary["failsafe"]
        how = "" if fs["parameter"] is None else f" ({fs['parameter']} = {fs['value']:g})"
        out.print(f"response ({response}): {fs['action']}{how}, outcome {fs['outcome']}")
    out.print("hull: no contact" if contact is None else
              f"hull: CONTACT at {contact['time']:.2f} s, ({', '.join(f'{v:.2f}' for v in contact['position'])}) m")


def check_energy(flight, current_speed: float) -> None:
    """Refuse a flight the battery cannot last (an upper estimate, :func:`~pierguard.sim.preflight.flight_energy`)."""
    need = flight_energy(flight.route, flight.plan, current_speed)
    if not need["headway"]:
        raise PierGuardError(f"a {current_speed:g} m/s current leaves the vehicle no headway at "
                             f"{flight.route.speed:g} m/s: it cannot fly this route")
    if need["exceeds"]:
        raise PierGuardError(f"this flight needs up to {need['energy_wh']:.0f} Wh ({need['duration_s'] / 60:.0f} min), "
                             f"beyond the pack's usable {need['usable_wh']:.0f} Wh: fly it in parts ('pierguard export' "
                             "splits an inspection), changing the pack between")


def _print_runs(report: dict, output: Path) -> None:
    p = report["contact_probability"]
    low, high = p["interval_95"]
    out.print(f"{report['runs']} runs: {p['contacts']} with a hull contact, probability {100 * p['estimate']:.1f} % "
              f"(95 % interval {100 * low:.1f}-{100 * high:.1f} %)")
    c, e = report["min_hull_clearance_m"], report["position_error_max_m"]
    out.print(f"least hull clearance: min {c['min']:.3f} m, 5 % {c['p05']:.3f} m, median {c['median']:.3f} m; "
              f"largest position error: median {e['median']:.3f} m, max {e['max']:.3f} m")
    at_least = "at least " if report["clearance_is_lower_bound"] else ""
    out.print(f"the clearance that kept every run clear: {at_least}{report['clearance_for_every_run_m']:.2f} m "
              f"(planned {report['clearance_m']:.2f} m)")
    out.print(f"wrote {output / 'summary.json'}")
    if p["contacts"]:
        raise typer.Exit(1)


def plot_imu(
    source: Annotated[Path, typer.Argument(help="A run folder, or an IMU log: .csv, .tlog (MAVLink) or .bin (ArduPilot dataflash).")],
    output: Annotated[Path, typer.Option("-o", "--output", help="PNG to write.")],
    html: Annotated[Optional[Path], typer.Option("--html", help="Also write an interactive HTML view.")] = None,
) -> None:
    """Plot accelerometer and gyroscope time series (three axes each) of a run or a vehicle log."""
    from pierguard.sim.imu_logs import read_imu
    from pierguard.viz.imu import imu_html, imu_png

    if output.suffix.lower() != ".png":
        raise PierGuardError(f"{output}: the figure is a .png file")
    if html is not None and html.suffix.lower() not in (".html", ".htm"):
        raise PierGuardError(f"{html}: --html writes an .html file")
    output_file(output, source)
    output_file(html, source)
    series = read_imu(source)
    imu_png(series, output, title=f"IMU: {source.name}")
    if html is not None:
        imu_html(series, html, title=f"IMU: {source.name}")
    out.print(f"wrote {output}" + (f" and {html}" if html else "") + f" ({len(series.time)} samples, {series.source})")


COMMANDS = {"simulate": simulate, "plot-imu": plot_imu}
