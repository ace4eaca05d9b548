"""The simulator's targets: speed against a baseline revision's loop, how safe the clearance is, and every fault's outcome.

The plan is the one ``pierguard demo`` writes (the demo pier, the shipped model, the
default 0.5 m clearance), flown at 0.5 m/s; the inspection mission is part 1 of the
demo pier's inspection as ``pierguard export`` writes it for ArduSub. The vehicle
navigates on its estimate (IMU, Bar30, compass and a DVL unless said otherwise).

1. Speed: simulated seconds per wall second of one process, this loop against the loop
   of ``--baseline`` (a git revision, run from its own source in the same command), on
   the demo plan and the inspection part (target: at least 50x).
2. Clearance: ``--runs`` seeded runs (currents to 0.5 m/s of random direction, gusts,
   sensor noise, DVL scale errors and bottom-lock losses) of the demo plan with a DVL,
   with a USBL only, and of the inspection part; the contact probability, the least
   hull clearance and the clearance that kept every run clear; then the demo plan
   re-planned at the clearance recommended for each fit and flown again.
3. Faults: ``--runs`` seeded runs per fault kind, at a random time along the route, under
   ArduSub's defaults, under PierGuard's parameters and with PierGuard's companion escape:
   detection latency against the monitor's bound, the outcome, hull contacts.

    python benchmarks/sim_benchmark.py [--runs 100] [--baseline REVISION]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context
from pathlib import Path

import numpy as np

from pierguard.mission.ardusub import vehicle_parameters
from pierguard.mission.mission import Mission
from pierguard.sim import FAULTS, Fault, SafetyLimits, simulate
from pierguard.sim.flight import load_flight, origin_of
from pierguard.sim.montecarlo import fly_runs
from pierguard.sim.navigation import Navigation
from pierguard.sim.run import CONTROL_RATE
from pierguard.world.io import load_map

ROOT = Path(__file__).resolve().parents[1]
LAT, LON = 22.42, 114.21
"""The geo origin the inspection is exported with (a made-up one: the map has none)."""
BASELINE_PROBE = """
import json, sys, time
import numpy as np
from pierguard.world.io import load_map
from pierguard.sim.flight import load_flight, origin_of
from pierguard.sim.run import simulate
grid = load_map(sys.argv[1])
out = {}
for name, path in (("plan", sys.argv[2]), ("mission", sys.argv[3])):
    flight = load_flight(path, grid, origin_of(grid, 22.42, 114.21, None), None, 0.5)
    simulate(grid, flight.route, plan=flight.plan, radius=flight.radius, rng=0, max_time=5.0)
    run = simulate(grid, flight.route, plan=flight.plan, radius=flight.radius, rng=1)
    out[name] = [run.duration, run.wall_time]
print(json.dumps(out))
"""


def cli(*args: str) -> None:
    subprocess.run([sys.executable, "-m", "pierguard", *map(str, args)], check=True, capture_output=True)


def prepare(folder: Path) -> dict:
    cli("demo", "--out", folder)
    cli("inspect", folder / "demo_pier.npz", "-o", folder / "inspection.json", "--no-fly")
    cli("export", folder / "inspection.json", "--format", "wpl", "-o", folder / "inspection.waypoints", "--lat", LAT,
        "--lon", LON)
    return {"map": folder / "demo_pier.npz", "plan": folder / "plan.json", "mission": folder / "inspection-1.waypoints",
            "folder": folder}


def flight_of(files: dict, which: str):
    grid = load_map(files["map"])
    return grid, load_flight(files[which], grid, origin_of(grid, LAT, LON, None), None, 0.5)


def speed(files: dict, baseline: str, repo: Path) -> None:
    print("## Speed (one process, loop only)\n\n| flight | simulated s | this loop | baseline loop | ratio |")
    print("|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as old:
        archive = subprocess.run(["git", "-C", str(repo), "archive", baseline, "src"], check=True, capture_output=True)
        subprocess.run(["tar", "x", "-C", old], input=archive.stdout, check=True)
        env = {**os.environ, "PYTHONPATH": str(Path(old) / "src")}
        done = subprocess.run([sys.executable, "-c", BASELINE_PROBE, str(files["map"]), str(files["plan"]),
                               str(files["mission"])], env=env, capture_output=True, text=True, check=True)
        before = json.loads(done.stdout.splitlines()[-1])
    for which in ("plan", "mission"):
        grid, flight = flight_of(files, which)
        kwargs = {"plan": flight.plan, "radius": flight.radius, "navigation": Navigation.of(), "response": "ardusub",
                  "parameters": flight.parameters}
        simulate(grid, flight.route, rng=0, max_time=5.0, **kwargs)
        run = simulate(grid, flight.route, rng=1, **kwargs)
        now = run.duration / run.wall_time
        then = before[which][0] / before[which][1]
        print(f"| {which} | {run.duration:.0f} | {now:.0f}x | {then:.0f}x | {now / then:.2f} |")
    print()


CASES = {"plan-dvl": ("plan", "DVL", ("a50", None)), "plan-usbl": ("plan", "USBL only", ("none", "ugps")),
         "mission-dvl": ("mission", "DVL", ("a50", None)), "mission-dvl-usbl": ("mission", "DVL and USBL", ("a50", "ugps"))}


def clearance_runs(files: dict, runs: int, cases: list[str], recommended: dict[str, float], mission_runs: int) -> None:
    print(f"## Clearance ({runs} seeded runs each unless said, mean currents up to 0.5 m/s)\n")
    print("| flight | fit | clearance m | contacts | 95 % interval | least hull clearance m (min / 5 % / median) | "
          "largest position error m (median / max) | clearance that kept every run clear m |")
    print("|---|---|---|---|---|---|---|---|")
    for case in cases:
        which, fit, (dvl, usbl) = CASES[case]
        count = runs if which == "plan" else mission_runs
        row = _runs_row(files, which, fit, Navigation.of("ekf", dvl, usbl), count, files[which])
        if which == "plan" and case not in recommended:
            recommended[case] = float(np.ceil((row["clearance_for_every_run_m"] + 0.05) * 20) / 20)  # 5 cm more
    document = json.loads(files["plan"].read_text())
    for case, clearance in recommended.items():
        which, fit, (dvl, usbl) = CASES[case]
        plan = files["folder"] / f"plan-{clearance:.2f}.json"
        start, goal = (_inside(files, document[k], clearance) for k in ("start", "goal"))
        cli("plan", files["map"], "--start", *start, "--goal", *goal, "--clearance", clearance, "--seed", 0, "-o", plan)
        _runs_row(files, "plan", f"{fit} (recommended)", Navigation.of("ekf", dvl, usbl), runs, plan)
    print()


def _inside(files: dict, point: list[float], clearance: float) -> list[float]:
    """``point`` moved along x, by whole quarter metres, to where it has ``clearance`` (the demo's start is 0.75 m
    from the map's side)."""
    from pierguard.collision.safemap import SafeMap

    safe = SafeMap(load_map(files["map"]), clearance)
    for shift in (0.0, 0.25, -0.25, 0.5, -0.5, 0.75, -0.75, 1.0, -1.0):
        moved = [point[0] + shift, point[1], point[2]]
        if safe.point_free(np.array(moved)):
            return moved
    raise SystemExit(f"no point near {point} has the {clearance} m clearance")


def _runs_row(files: dict, which: str, fit: str, nav, runs: int, path: Path) -> dict:
    grid = load_map(files["map"])
    flight = load_flight(path, grid, origin_of(grid, LAT, LON, None), None, 0.5)
    with tempfile.TemporaryDirectory() as out:
        r = fly_runs(files["map"], grid, path, flight, runs, seed=11, max_current=0.5, faults=(), navigation=nav,
                     response="ardusub", parameters=flight.parameters, folder=Path(out))
    p, c, e = r["contact_probability"], r["min_hull_clearance_m"], r["position_error_max_m"]
    print(f"| {which} | {fit} | {r['clearance_m']:.2f} | {p['contacts']}/{runs} | {100 * p['interval_95'][0]:.1f}-"
          f"{100 * p['interval_95'][1]:.1f} % | {c['min']:.3f} / {c['p05']:.3f} / {c['median']:.3f} | "
          f"{e['median']:.3f} / {e['max']:.3f} | {r['clearance_for_every_run_m']:.2f} |", flush=True)
    return r


def crossing(run, grid, fault: Fault, limits: SafetyLimits) -> float:
    """When the fault's condition first held (the fault time for sensor faults and comm loss; for the attitude and
    deviation faults, in the true state)."""
    if fault.kind == "attitude":
        over = (np.max(np.abs(run.state[:, 3:5]), axis=1) > limits.max_tilt) | \
               (np.max(np.abs(run.state[:, 9:12]), axis=1) > limits.max_rate)
        return float(run.time[np.argmax(over)]) if over.any() else np.inf
    if fault.kind == "deviation":
        return fault.time  # the predictive trigger may fire before the hull is near: count from the push
    return fault.time


_FAULT: dict = {}


def _fault_start(files: dict, recommended: dict) -> None:
    grid, flight = flight_of(files, "plan")
    _FAULT.update(grid=grid, flight=flight, recommended=recommended)


def _fault_run(task: tuple) -> dict:
    kind, when, seed, config = task
    grid, flight = _FAULT["grid"], _FAULT["flight"]
    response, parameters = ("pierguard", {}) if config == "pierguard" else \
        ("ardusub", {} if config == "defaults" else _FAULT["recommended"])
    limits = SafetyLimits()
    fault = Fault(kind, when)
    run = simulate(grid, flight.route, faults=(fault,), rng=seed, limits=limits, navigation=Navigation.of(),
                   response=response, parameters=parameters)
    trigger = next((e for e in run.events if e.kind.startswith("trigger:")), None)
    latency = None if trigger is None else trigger.time - crossing(run, grid, fault, limits)
    before = run.contact is not None and (trigger is None or run.contact.time < trigger.time)
    return {"kind": kind, "config": config, "trigger": None if trigger is None else trigger.kind[8:],
            "latency": latency, "outcome": run.outcome, "contact": run.contact is not None, "before": before,
            "action": None if run.failsafe is None else run.failsafe["action"]}


def faults(files: dict, count: int) -> None:
    grid, flight = flight_of(files, "plan")
    length = float(np.sum(np.linalg.norm(np.diff(flight.route.waypoints, axis=0), axis=1)))
    latest = 0.8 * length / flight.route.speed
    recommended = vehicle_parameters(Mission(flight.route.waypoints, speed=flight.route.speed), 0.2)
    limits = SafetyLimits()
    tasks = []
    for kind in FAULTS:
        rng = np.random.default_rng(sum(map(ord, kind)))
        times = rng.uniform(2.0, latest, count)
        tasks += [(kind, float(t), seed, config) for seed, t in enumerate(times)
                  for config in ("defaults", "recommended", "pierguard")]
    with ProcessPoolExecutor(os.cpu_count(), mp_context=get_context("spawn"), initializer=_fault_start,
                             initargs=(files, recommended)) as pool:
        results = list(pool.map(_fault_run, tasks, chunksize=8))
    print(f"## Faults ({count} seeded runs each, fault time uniform in [2, {latest:.0f}] s)\n")
    print("| fault | response | detected | within bound | latency max s | action | outcomes | hull contacts "
          "(before the trigger) |")
    print("|---|---|---|---|---|---|---|---|")
    period = 1.0 / CONTROL_RATE
    for kind in FAULTS:
        bound = limits.bound("frozen" if kind == "imu-frozen" else FAULTS[kind], period)
        for config in ("defaults", "recommended", "pierguard"):
            rows = [r for r in results if r["kind"] == kind and r["config"] == config]
            hit = [r for r in rows if r["trigger"] == FAULTS[kind]]
            within = sum(-1e-9 <= r["latency"] <= bound + 1e-9 for r in hit) if kind != "deviation" else len(hit)
            worst = max((r["latency"] for r in hit), default=float("nan"))
            actions = sorted({str(r["action"]) for r in rows})
            outcomes: dict[str, int] = {}
            for r in rows:
                outcomes[r["outcome"]] = outcomes.get(r["outcome"], 0) + 1
            name = {"defaults": "ArduSub defaults", "recommended": "PierGuard's .param",
                    "pierguard": "companion escape"}[config]
            print(f"| {kind} | {name} | {len(hit)}/{count} | {within}/{count} | {worst:.2f} | {', '.join(actions)} | "
                  f"{', '.join(f'{k} {v}' for k, v in sorted(outcomes.items()))} | "
                  f"{sum(r['contact'] for r in rows)} ({sum(r['before'] for r in rows)}) |")
    print()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=100, help="seeded runs per case")
    parser.add_argument("--baseline", default="209be1d", help="git revision whose loop the speed is compared with")
    parser.add_argument("--repo", type=Path, default=ROOT, help="git repository holding --baseline")
    parser.add_argument("--skip", nargs="*", default=[], choices=("speed", "clearance", "faults"))
    parser.add_argument("--cases", nargs="*", default=list(CASES), choices=list(CASES), help="clearance cases to fly")
    parser.add_argument("--mission-runs", type=int, default=None, help="runs of each mission case (default: --runs)")
    parser.add_argument("--recommend", nargs="*", default=[], metavar="CASE=CLEARANCE",
                        help="re-plan and fly these (default: from the plan cases flown)")
    args = parser.parse_args()
    started = time.perf_counter()
    with tempfile.TemporaryDirectory() as folder:
        files = prepare(Path(folder))
        _, plan = flight_of(files, "plan")
        _, mission = flight_of(files, "mission")
        print(f"# Simulation benchmark\n\nDemo plan: {len(plan.route.waypoints)} waypoints, clearance "
              f"{plan.route.clearance:g} m; inspection part 1: {len(mission.plan.targets)} targets\n")
        if "speed" not in args.skip:
            speed(files, args.baseline, args.repo)
        if "clearance" not in args.skip:
            recommend = {k: float(v) for k, v in (item.split("=") for item in args.recommend)}
            clearance_runs(files, args.runs, args.cases, recommend, args.mission_runs or args.runs)
        if "faults" not in args.skip:
            faults(files, args.runs)
    print(f"({time.perf_counter() - started:.0f} s in all)")


if __name__ == "__main__":
    main()
