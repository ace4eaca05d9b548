"""Inspection missions on the demo pier and three seeded map 2 piers: coverage, tour quality and planning time.

For each map: the default targets (pile faces and deck underside), the default camera,
clearance 0.5 m and launch point, coverage 0.99, seed 0, segments joined by the shipped
PierGuard recipe as ``pierguard inspect`` does. Reported: coverage of the coverable
surface, the tour's cost over the Held-Karp bound of the same cost matrix and over
nearest-neighbour and 2-opt orders, planning time (in this process, kernels and model
already loaded) and the exact re-check of the flown waypoints. A warm ``pierguard
inspect`` of the demo pier is timed too, as a user runs it.

    python benchmarks/inspection.py
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
import time
from pathlib import Path

from pierguard.cli.inspect import PlannedJoin
from pierguard.collision.safemap import SafeMap
from pierguard.inspection import Camera, default_launch, default_targets, plan_inspection
from pierguard.world import scenes
from pierguard.world.io import save_grid

MAPS = {"demo pier (64x64x24, 0.5 m)": scenes.demo_pier, **{f"map2 seed {s} (64^3, 0.5 m)": (lambda s=s: scenes.map2(s))
                                                            for s in (1, 2, 3)}}


def main() -> None:
    join = PlannedJoin()
    print("| map | targets | viewpoints | coverage of coverable | tour / bound | tour / nearest-neighbour | "
          "tour / 2-opt | length m | planning s | re-check |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for name, make in MAPS.items():
        grid = make()
        surface = default_targets(grid)
        launch = default_launch(grid, 0.5)
        if name.startswith("demo"):  # warm-up: compile and load everything once
            plan_inspection(grid, surface, camera=Camera(), clearance=0.5, launch=launch, join=join, jobs=2)
        began = time.perf_counter()
        result = plan_inspection(grid, surface, camera=Camera(), clearance=0.5, launch=launch, join=join, jobs=2)
        seconds = time.perf_counter() - began
        r = result.report
        ok = SafeMap(grid, 0.5).path_free(result.waypoints)
        print(f"| {name} | {r['targets']} | {r['viewpoints']} | {100 * r['coverage_of_coverable']:.2f} % | "
              f"{r['tour_over_bound']:.4f} | {r['tour_over_nearest_neighbour']:.3f} | "
              f"{r['tour_cost_m'] / r['two_opt_m']:.3f} | {r['length_m']:.0f} | {seconds:.1f} | {'free' if ok else 'COLLIDES'} |")
    with tempfile.TemporaryDirectory() as folder:
        pier = save_grid(scenes.demo_pier(), Path(folder) / "demo.npz")
        began = time.perf_counter()
        subprocess.run([sys.executable, "-m", "pierguard", "inspect", str(pier), "-o", str(Path(folder) / "m.json")],
                       check=True, capture_output=True)
        print(f"\n`pierguard inspect` of the demo pier, warm: {time.perf_counter() - began:.1f} s wall (target 20 s)")


if __name__ == "__main__":
    main()
