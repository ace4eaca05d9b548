"""Inspection missions measured against ground truth: the demo pier and three seeded map 2 piers, planned, exported for
ArduSub, flown in the simulator from the exported items, and scored by the independent visibility test.

For each map (clearance 0.5 m, default camera, video mode, seed 0, segments joined by the shipped
PierGuard recipe as ``pierguard inspect`` does):

- piles found against every pile the generator placed (``metadata["structure"]``);
- coverage of all pile surface below the deck and of the deck underside, by the product and by the
  independent test (``tests/inspection/independent_visibility.py``, sampled sight lines) from the mission's
  own camera poses; the least-seen pile; the depth bands;
- the tour's length over its lower bound (passes' lengths plus a 1-tree over straight gaps);
- ArduSub items and parts (at most 654 items each), stills and video;
- the flight of the mission's items in the simulator (ArduSub's AUTO semantics): time including holds and
  turns, energy, hull contacts, coverage re-scored from the flown camera poses;
- planning time and the process's peak resident memory.

    python benchmarks/inspection.py [--maps demo map2-1 ...] [--no-flight MAP ...] [--no-check MAP ...]

A second table gives each stage's wall time and peak memory against map size.
"""

from __future__ import annotations

import argparse
import importlib.util
import multiprocessing
import resource
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from pierguard.collision.safemap import SafeMap
from pierguard.heuristic.resolve import heuristic_source
from pierguard.inspection import Camera, default_launch, default_targets, find_structure, plan_inspection
from pierguard.inspection.join import PlannedJoin
from pierguard.inspection.passes import SAMPLE_STEP
from pierguard.mission.ardusub import MAX_ITEMS, acceptance_radius, interpret, mission_items, split
from pierguard.mission.geo import GeoOrigin
from pierguard.mission.mission import Mission
from pierguard.sim.flight import flown_coverage
from pierguard.sim.run import Route, simulate
from pierguard.world import scenes

_HELPER = Path(__file__).resolve().parents[1] / "tests" / "inspection" / "independent_visibility.py"
_spec = importlib.util.spec_from_file_location("independent_visibility", _HELPER)
independent = importlib.util.module_from_spec(_spec)
sys.modules["independent_visibility"] = independent
_spec.loader.exec_module(independent)  # the test suite's independent visibility test, written apart from the product
Cam, seen_by_any = independent.Cam, independent.seen_by_any

MAPS = {"demo": scenes.demo_pier, **{f"map2-{s}": (lambda s=s: scenes.map2(s)) for s in (1, 2, 3)},
        "jetty-150m-0.25": lambda: scenes.SCENES["jetty"].make(0, length=150.0, resolution=0.25),
        "jetty-150m-0.1": lambda: scenes.SCENES["jetty"].make(0, length=150.0, resolution=0.1)}
DEFAULT_MAPS = ["demo", "map2-1", "map2-2", "map2-3", "jetty-150m-0.25"]


def poses(ins):
    """The mission's camera poses read independently: each still, and every SAMPLE_STEP m along video legs."""
    points, yaw, tilt = [], [], []
    for i in np.flatnonzero(ins.capture):
        points.append(ins.waypoints[i]), yaw.append(ins.yaw[i]), tilt.append(ins.tilt[i])
    for i in np.flatnonzero(ins.video):
        a, b = ins.waypoints[i], ins.waypoints[i + 1]
        for t in np.linspace(0, 1, max(1, int(np.ceil(np.linalg.norm(b - a) / SAMPLE_STEP))) + 1):
            points.append(a * (1 - t) + b * t), yaw.append(ins.yaw[i]), tilt.append(ins.tilt[i])
    return np.array(points), np.array(yaw), np.array(tilt)


def found_share(grid, structure) -> tuple[int, int]:
    placed = grid.metadata["structure"]["piles"]
    hit = 0
    for pile in placed:
        i, j = (min(max(int((c - o) / grid.resolution), 0), n - 1)
                for c, o, n in zip((pile["x"], pile["y"]), grid.origin[:2], grid.shape[:2]))
        hit += int(structure.pile_label[i, j].max() > 0)
    return hit, len(placed)


class Stages:
    """A progress callback that records each stage's wall time and the process's peak resident memory after it."""

    def __init__(self):
        self.rows: list[list] = []  # [stage, seconds, peak MB after it]
        self._began = time.perf_counter()

    def __call__(self, stage: str, done: int = 0, total: int = 0) -> None:
        if not self.rows or self.rows[-1][0] != stage:
            self.close()
            self.rows.append([stage, 0.0, 0.0])
            print(f"  {stage} ...", file=sys.stderr, flush=True)

    def close(self) -> None:
        now = time.perf_counter()
        if self.rows:
            self.rows[-1][1] += now - self._began
            self.rows[-1][2] = peak_mb()
        self._began = now


def peak_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def measure(name: str, make, join, fly: bool = True, check: bool = True) -> dict:
    stages = Stages()
    stages("generate")
    grid = make()
    began = time.perf_counter()
    stages("clearance")
    safe = SafeMap(grid, 0.5)
    stages("structure")
    structure = find_structure(grid)
    stages("targets")
    surface = default_targets(grid, structure)
    ins = plan_inspection(safe, surface, camera=Camera(), launch=default_launch(safe), join=join, structure=structure,
                          jobs=2, progress=stages)
    stages.close()
    planning = time.perf_counter() - began
    c = ins.report["coverage"]
    points, yaw, tilt = poses(ins)
    if check:
        independent = seen_by_any(grid.occupancy, grid.resolution, grid.origin, Cam(face_incidence=90.0), points, yaw,
                                  tilt, surface.voxels, surface.faces, fitted=surface.normals)
    else:
        independent = np.full(len(surface), np.nan)
    piles = surface.owner >= 0
    origin = GeoOrigin(22.3, 114.2, grid.surface_z)
    mission = Mission(ins.waypoints, origin, speed=ins.report["speed"], yaw=ins.yaw, tilt=ins.tilt,
                      capture=ins.capture, video=ins.video).checked(safe)
    items = mission_items(mission)
    flight = interpret(items, origin)
    found, placed = found_share(grid, structure)
    if fly:
        stages("flight")
        run = simulate(grid, Route(flight.targets, None, mission.speed, 0.5), plan=flight,
                       radius=acceptance_radius(mission))
        flown = flown_coverage(grid, run, Camera(), 0.5)
        stages.close()
    else:
        run, flown = None, {"pile_surface": {"seen": np.nan}, "all": {"seen": np.nan}}
    return {"size": grid.shape, "resolution": grid.resolution, "stages": stages.rows, "map": name, "found": found, "placed": placed, "piles_seen": c["pile_surface"]["seen"],
            "piles_independent": float(independent[piles].mean()), "piles_reachable": c["pile_surface"]["reachable"],
            "deck_seen": c["deck_underside"]["seen"], "deck_independent": float(independent[surface.owner == -1].mean()),
            "worst": c["worst_pile"], "bands": {k: v["seen"] for k, v in c["bands"].items()},
            "flown_piles": flown["pile_surface"]["seen"], "flown_all": flown["all"]["seen"], "planned_all": c["all"]["seen"],
            "over_bound": ins.report["length_over_bound"], "length": ins.report["length_m"],
            "items": len(items), "parts": len(split(items)), "stills": ins.report["stills"],
            "video_min": ins.report["video_min"], "flight_min": run.duration / 60.0 if run else np.nan,
            "energy_wh": run.energy / 3600.0 if run else np.nan, "contact": run is not None and run.contact is not None,
            "outcome": run.outcome if run else "not flown", "planning_s": planning, "peak_mb": peak_mb(),
            "workers_peak_mb": resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024.0}


def _measure_apart(name: str, fly: bool, check: bool) -> dict:
    """One map in a fresh process, so the peak resident memory is that map's alone."""
    return measure(name, MAPS[name], PlannedJoin("pierguard", heuristic_source("model")), fly, check)


def _dashes(row: str) -> str:
    """A table row with what was not measured said so, not printed as NaN."""
    return (row.replace("nan / nan %", "not flown").replace("(nan %)", "(not run)").replace("| nan ", "| - ")
            .replace("none (not flown)", "-"))


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--maps", nargs="*", default=DEFAULT_MAPS, choices=list(MAPS))
    parser.add_argument("--no-flight", nargs="*", default=[], choices=list(MAPS), metavar="MAP",
                        help="maps planned and scored but not flown (the 0.1 m jetty's flight takes hours)")
    parser.add_argument("--no-check", nargs="*", default=[], choices=list(MAPS), metavar="MAP",
                        help="maps whose coverage is not re-checked by the independent visibility test (it is a "
                             "Python brute force: an hour on the 0.1 m jetty)")
    args = parser.parse_args(argv)
    print("| map | piles found | pile surface seen (independent) | reachable | least-seen pile | mudline / mid / deck band "
          "| deck underside (independent) | flown: piles / all (planned all) | tour / bound | items (parts) | stills | "
          "video min | flight min | energy Wh | hull | planning s | peak MB |")
    print("|" + "---|" * 18)
    results = []
    context = multiprocessing.get_context("spawn")
    for name in args.maps:
        # not a multiprocessing.Pool: its workers are daemons and may not start the tour's segment workers
        with ProcessPoolExecutor(1, mp_context=context) as pool:
            r = pool.submit(_measure_apart, name, name not in args.no_flight, name not in args.no_check).result()
        results.append(r)
        bands = " / ".join(f"{100 * v:.1f}" for v in r["bands"].values())
        print(_dashes(f"| {r['map']} | {r['found']}/{r['placed']} | {100 * r['piles_seen']:.2f} % ({100 * r['piles_independent']:.2f} %) "
              f"| {100 * r['piles_reachable']:.2f} % | {r['worst']['number']}: {100 * r['worst']['seen']:.1f} % | {bands} % "
              f"| {100 * r['deck_seen']:.2f} % ({100 * r['deck_independent']:.2f} %) "
              f"| {100 * r['flown_piles']:.2f} / {100 * r['flown_all']:.2f} % ({100 * r['planned_all']:.2f} %) "
              f"| {r['over_bound']:.3f} | {r['items']} ({r['parts']}) | {r['stills']} | {r['video_min']:.1f} "
              f"| {r['flight_min']:.1f} | {r['energy_wh']:.0f} | {'CONTACT' if r['contact'] else 'none'} ({r['outcome']}) "
              f"| {r['planning_s']:.0f} | {r['peak_mb']:.0f} |"), flush=True)
    print(f"\nArduSub items per part at most {MAX_ITEMS}; flight times from the simulator (holds, turns and stops at "
          "every waypoint included).\n")
    names = list(dict.fromkeys(stage for r in results for stage, _, _ in r["stages"]))
    print("| map | voxels | " + " | ".join(names) + " |")
    print("|" + "---|" * (len(names) + 2))
    for r in results:
        cells = {stage: f"{seconds:.1f} s, {mb:.0f} MB" for stage, seconds, mb in r["stages"]}
        print(f"| {r['map']} | {int(np.prod(r['size'])):,} ({' x '.join(map(str, r['size']))}, {r['resolution']:g} m) | "
              + " | ".join(cells.get(stage, "-") for stage in names) + " |")
    workers = ", ".join(f"{r['map']} {r['workers_peak_mb']:.0f} MB" for r in results)
    print("\nEach stage: wall seconds, and the process's peak resident memory after it (one process per map); the "
          f"two tour-segment worker processes peaked at: {workers}.")
    return 0


if __name__ == "__main__":
    sys.exit(main())
