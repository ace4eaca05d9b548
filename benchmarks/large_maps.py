"""Time and memory of every stage on maps of real size: load, inflate (cold and from the cache), sample problems,
the native-resolution heuristic, and ``pierguard plan --time T`` as a user runs it.

Maps: the Moving AI Warframe map A1 (896 x 390 x 255 = 8.9 x 10^7 voxels, a point robot; give its path, it is not
redistributed), the generated 150 m jetty at 0.1 m (4.5 x 10^7 voxels, 0.5 m clearance) and 464^3 random boxes at
10 % (10^8 voxels, 0.5 m clearance). Each map's stages run in one fresh process, which reports the time of each
stage and the process's peak memory after it; ``plan`` runs as its own command (wall time and peak memory), with
``pierguard`` and ``pierguard_unguided`` on the same problem and seed.

    python benchmarks/large_maps.py --a1 benchmarks/suites/maps/movingai/A1.3dmap --time 5
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

STAGES = r'''
import json, resource, sys, time
import numpy as np
began = time.perf_counter()
report = []
def stage(name, **extra):
    global began
    now = time.perf_counter()
    report.append({"stage": name, "seconds": round(now - began, 3),
                   "peak_mb": round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024), **extra})
    began = time.perf_counter()
from pierguard.collision.safemap import SafeMap
from pierguard.heuristic.runtime import shipped_model
from pierguard.problems.generate import sample_problems
from pierguard.problems.problem import Problem
from pierguard.world.io import load_map
stage("import")
grid = load_map(sys.argv[1]); clearance = float(sys.argv[2])
stage("load", voxels=int(grid.occupancy.size))
SafeMap(grid, clearance, cache=False)
stage("inflate (cold)")
SafeMap(grid, clearance)
stage("inflate (to the cache)")
safe = SafeMap(grid, clearance)
stage("inflate (from the cache)", cached=safe.cache_lookup.occupancy is not None)
problems = sample_problems(grid, 2, 1, clearance=clearance)
stage("sample 2 problems")
model = shipped_model()
stage("load the model")
problem = Problem.on(safe, problems[0].start, problems[0].goal)
volume = model.heuristic(problem)
stage("heuristic (first: compiles or loads its kernels)")
volume = model.heuristic(problem)
stage("heuristic", tiles=int(getattr(volume, "tiles", 1)), region_voxels=int(len(getattr(volume, "flat", []))))
print(json.dumps({"stages": report, "start": problems[0].start.tolist(), "goal": problems[0].goal.tolist()}))
'''


def _run_stages(path: Path, clearance: float, environment: dict) -> dict:
    done = subprocess.run([sys.executable, "-c", STAGES, str(path), str(clearance)], capture_output=True, text=True,
                          env=environment, check=True)
    return json.loads(done.stdout.strip().splitlines()[-1])


def _plan(path: Path, clearance: float, start, goal, planner: str, seconds: float, environment: dict) -> dict:
    command = [sys.executable, "-m", "pierguard", "plan", str(path), "--planner", planner, "--time", str(seconds),
               "--clearance", str(clearance), "--json", "--start", *map(str, start), "--goal", *map(str, goal)]
    with tempfile.TemporaryFile("w+") as stdout, tempfile.TemporaryFile("w+") as stderr:
        began = time.perf_counter()
        child = subprocess.Popen(command, stdout=stdout, stderr=stderr, text=True, env=environment)
        _, _, usage = os.wait4(child.pid, 0)  # this command's own peak memory
        wall = time.perf_counter() - began
        stdout.seek(0)
        stderr.seek(0)
        text, errors = stdout.read(), stderr.read()
    report = json.loads(text) if text.strip() else {"status": "error", "message": errors.strip()[-200:]}
    return {"planner": planner, "wall_s": round(wall, 2), "peak_mb": round(usage.ru_maxrss / 1024), "status": report["status"],
            "cost": report.get("cost"), "initial_cost": report.get("metrics", {}).get("initial_cost"),
            "heuristic_time_s": report.get("metrics", {}).get("heuristic_time_s")}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--a1", type=Path, help="A1.3dmap (skipped when not given)")
    parser.add_argument("--time", type=float, default=5.0, help="plan's --time budget, seconds")
    parser.add_argument("--skip-random", action="store_true", help="leave out the 10^8-voxel random map")
    args = parser.parse_args()
    work = Path(tempfile.mkdtemp(prefix="pierguard-large-"))
    environment = {**os.environ, "PIERGUARD_CACHE_DIR": str(work / "cache")}
    maps = []
    if args.a1 is not None:
        maps.append(("A1 (Moving AI)", args.a1, 0.0))
    subprocess.run([sys.executable, "-m", "pierguard", "generate", "jetty", "--resolution", "0.1", "-o",
                    str(work / "jetty01.npz")], check=True, capture_output=True, env=environment)
    maps.append(("jetty 150 m at 0.1 m", work / "jetty01.npz", 0.5))
    if not args.skip_random:
        subprocess.run([sys.executable, "-m", "pierguard", "generate", "random", "--size", "464", "--density", "0.1",
                        "-o", str(work / "random464.npz")], check=True, capture_output=True, env=environment)
        maps.append(("random 464^3 at 10 %", work / "random464.npz", 0.5))
    results = []
    for label, path, clearance in maps:
        stages = _run_stages(path, clearance, environment)
        for planner in ("pierguard", "pierguard_unguided"):  # kernels compiled (or read from numba's cache) first
            _plan(path, clearance, stages["start"], stages["goal"], planner, 0.2, environment)
        plans = [_plan(path, clearance, stages["start"], stages["goal"], planner, args.time, environment)
                 for planner in ("pierguard", "pierguard_unguided")]
        results.append({"map": label, "clearance": clearance, **stages, "plans": plans})
        print(f"\n## {label} (clearance {clearance:g} m)")
        print("| stage | seconds | peak memory after it (MB) | notes |\n|---|---|---|---|")
        for s in stages["stages"]:
            notes = ", ".join(f"{k} {v}" for k, v in s.items() if k not in ("stage", "seconds", "peak_mb"))
            print(f"| {s['stage']} | {s['seconds']} | {s['peak_mb']} | {notes} |")
        print(f"\n| plan --time {args.time:g} | wall (s) | peak memory (MB) | cost (m) | first cost (m) | heuristic (s) |\n"
              "|---|---|---|---|---|---|")
        for p in plans:
            print(f"| {p['planner']} | {p['wall_s']} | {p['peak_mb']} | {p['cost']} | {p['initial_cost']} | "
                  f"{p['heuristic_time_s']} |")
        sys.stdout.flush()
    print("\n" + json.dumps(results))


if __name__ == "__main__":
    main()
