"""The simulator's targets: real-time factor, tracking under currents, and fault detection over seeded runs.

The plan is the one ``pierguard demo`` writes (the demo pier, the shipped model, the
default 0.5 m clearance), flown at the default 0.5 m/s.

1. Speed: simulated seconds per wall second of the loop (target: at least 50).
2. Tracking: RMS and largest cross-track error under a cross current (north, across the
   route's main easterly direction) and a head current (west) of 0, 0.25 and 0.5 m/s, each
   over ``SEEDS`` seeds of the gust disturbance and sensor noise, and hull contacts of the
   real BlueROV2 Heavy box.
3. Faults: ``RUNS`` seeded runs per fault kind, the fault at a random time along the
   route; detection latency against the protocol's stated bound, whether the escape
   route passes the exact re-check, whether the run ended surfaced in open water,
   and hull contacts.

    python benchmarks/sim_benchmark.py [--runs 100] [--seeds 10]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from pierguard.sim import FAULTS, Current, Fault, Route, SafetyLimits, simulate
from pierguard.sim.frames import rotation
from pierguard.sim.hull import hull_touches
from pierguard.sim.run import CONTROL_RATE, GUARD_MARGIN, escape_is_safe
from pierguard.world.io import load_map


def demo_plan(folder: Path) -> tuple:
    subprocess.run([sys.executable, "-m", "pierguard", "demo", "--out", str(folder)], check=True, capture_output=True)
    grid = load_map(folder / "demo_pier.npz")
    return grid, Route.from_document(json.loads((folder / "plan.json").read_text()))


def crossing(run, grid, fault: Fault, limits: SafetyLimits) -> float:
    """When the fault's condition first held in the true state (the fault time for sensor faults and comm loss)."""
    if fault.kind == "attitude":
        over = (np.max(np.abs(run.state[:, 3:5]), axis=1) > limits.max_tilt) | \
               (np.max(np.abs(run.state[:, 9:12]), axis=1) > limits.max_rate)
        return float(run.time[np.argmax(over)]) if over.any() else np.inf
    if fault.kind == "deviation":
        inside = np.array([hull_touches(grid, p, rotation(*s[3:6]), GUARD_MARGIN) for p, s in zip(run.position, run.state)])
        over = (np.nan_to_num(run.cross_track) > limits.max_deviation) | inside
        return float(run.time[np.argmax(over)]) if over.any() else np.inf
    return fault.time


def speed(grid, route) -> None:
    simulate(grid, route, rng=0)
    runs = [simulate(grid, route, rng=seed) for seed in range(3)]
    factor = sum(r.duration for r in runs) / sum(r.wall_time for r in runs)
    print(f"\n## Speed\n\n{runs[0].duration:.1f} s of flight per run; {factor:.0f}x real time "
          f"(loop only, mean of 3 runs; target 50x)\n")


def tracking(grid, route, seeds: int) -> None:
    print("## Tracking\n\n| current | m/s | RMS cross-track (mean) m | max cross-track (worst) m | arrived | hull contacts |")
    print("|---|---|---|---|---|---|")
    for name, direction in (("cross (north)", (0.0, 1.0, 0.0)), ("head (west)", (-1.0, 0.0, 0.0))):
        for magnitude in (0.0, 0.25, 0.5):
            runs = [simulate(grid, route, current=Current(tuple(magnitude * np.array(direction))), rng=s)
                    for s in range(seeds)]
            rms = np.mean([r.summary()["cross_track_rms_m"] for r in runs])
            worst = max(r.summary()["cross_track_max_m"] for r in runs)
            arrived = sum(r.outcome == "arrived" for r in runs)
            contacts = sum(r.contact is not None for r in runs)
            print(f"| {name} | {magnitude:g} | {rms:.3f} | {worst:.3f} | {arrived}/{seeds} | {contacts} |")
    print()


def faults(grid, route, count: int) -> None:
    limits = SafetyLimits()
    period = 1.0 / CONTROL_RATE
    length = float(np.sum(np.linalg.norm(np.diff(route.waypoints, axis=0), axis=1)))
    latest = 0.8 * length / route.speed
    print(f"## Faults ({count} seeded runs each, fault time uniform in [2, {latest:.0f}] s)\n")
    print("| fault | trigger | bound s | detected | within bound | latency max s | escape re-checked | "
          "surfaced in open water | hull contacts |")
    print("|---|---|---|---|---|---|---|---|---|")
    for kind in FAULTS:
        rng = np.random.default_rng(hash(kind) % 2**32)
        bound = limits.bound("frozen" if kind == "imu-frozen" else FAULTS[kind], period)
        detected = within = escaped = surfaced = contacts = before = 0
        worst = 0.0
        for seed in range(count):
            fault = Fault(kind, float(rng.uniform(2.0, latest)))
            run = simulate(grid, route, faults=(fault,), rng=seed, limits=limits)
            trigger = next((e for e in run.events if e.kind == f"trigger:{fault.trigger}"), None)
            if trigger is None:
                continue
            detected += 1
            latency = trigger.time - crossing(run, grid, fault, limits)
            worst = max(worst, latency)
            within += -1e-9 <= latency <= bound + 1e-9
            escaped += escape_is_safe(run, grid)
            end = grid.voxel_of(run.position[-1])
            surfaced += run.outcome == "surfaced" and not grid.occupancy[end[0], end[1], end[2]:].any()
            contacts += run.contact is not None
            before += run.contact is not None and run.contact.time < trigger.time
        print(f"| {kind} | {FAULTS[kind]} | {bound:.2f} | {detected}/{count} | {within}/{count} | {worst:.2f} | "
              f"{escaped}/{count} | {surfaced}/{count} | {contacts} ({before} before the trigger) |")
    print()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=100, help="seeded runs per fault kind")
    parser.add_argument("--seeds", type=int, default=10, help="seeds per current")
    args = parser.parse_args()
    started = time.perf_counter()
    with tempfile.TemporaryDirectory() as folder:
        grid, route = demo_plan(Path(folder))
    print(f"# Simulation benchmark\n\nDemo plan: {len(route.waypoints)} waypoints, "
          f"{np.sum(np.linalg.norm(np.diff(route.waypoints, axis=0), axis=1)):.1f} m, clearance {route.clearance:g} m")
    speed(grid, route)
    tracking(grid, route, args.seeds)
    faults(grid, route, args.runs)
    print(f"({time.perf_counter() - started:.0f} s in all)")


if __name__ == "__main__":
    main()
