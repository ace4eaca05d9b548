"""Does the region ever make PierGuard fail where its own strategy succeeds? Solves on OMPL.app's meshes.

OMPL.app's ``cubicles`` and ``Twistycool`` environments (``resources/3D/cubicles_env.dae``
and ``Twistycool_env.dae`` in the OMPL.app repository, not redistributed here) are
voxelised by PierGuard's importer, as surfaces, with no seabed (they are rooms, not
water) and the environment files' own volumes as bounds, for a point robot. Each gets
five problems: the environment file's start and goal (its rigid robot's, used as
points; left out, with the reason, where the voxels block them), then for cubicles
hard problems sampled with seed 0 up to five, for Twistycool its passage through the
wall shifted by 30 units four ways. ``rrt_star_connect``, ``pierguard`` (the shipped
model, its region computed while the trees grow) and ``pierguard_unguided`` each plan
every problem with five seeds and 20,000 iterations; the script prints the solved runs.

    python benchmarks/mesh_solves.py --meshes PATH/TO/omplapp/resources/3D
"""

from __future__ import annotations

import argparse
import functools
from pathlib import Path

import numpy as np

from pierguard.errors import PierGuardError
from pierguard.heuristic.runtime import shipped_model
from pierguard.planners.api import plan
from pierguard.planners.result import Budget
from pierguard.problems.generate import sample_problems
from pierguard.problems.problem import Problem
from pierguard.world.importers import WaterModel, import_map

ENVIRONMENTS = {
    # name: (mesh, voxel edge, volume min, volume max, start, goal), from OMPL.app's .cfg files
    "cubicles": ("cubicles_env.dae", 8.0, (-508.88, -230.13, -123.75), (319.62, 531.87, 101.0),
                 (-4.96, -40.62, 70.57), (200.0, -40.62, 70.57)),
    "twistycool": ("Twistycool_env.dae", 5.0, (53.46, -21.25, -476.86), (402.96, 269.25, -91.0),
                   (270.0, 160.0, -200.0), (270.0, 160.0, -400.0)),
}
PLANNERS = ("rrt_star_connect", "pierguard", "pierguard_unguided")
SEEDS = range(5)
BUDGET = Budget(max_iterations=20_000)


def problems(name: str, meshes: Path) -> list[Problem]:
    """The five problems of environment ``name``."""
    mesh, edge, lo, hi, start, goal = ENVIRONMENTS[name]
    grid = import_map(meshes / mesh, edge, 0.0, water=WaterModel("none", None, np.array([lo, hi])))
    found = [Problem(grid, start, goal, clearance=0.0, name=f"{name}-cfg")]
    try:
        found[0].validate()
    except PierGuardError as exc:  # at this voxel edge the rigid robot's start may touch the geometry
        print(f"{name}-cfg left out: {exc}")
        found = []
    if name == "cubicles":
        return found + sample_problems(grid, 5 - len(found), 0, clearance=0.0, hard=True)
    shifted = ((-30, -30), (30, -30), (-30, 30), (30, 30))
    return found + [Problem(grid, np.add(start, (dx, dy, 0)), np.subtract(goal, (dx, dy, 0)), clearance=0.0,
                            name=f"{name}-shift{k}") for k, (dx, dy) in enumerate(shifted)]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--meshes", type=Path, required=True, help="folder with cubicles_env.dae and Twistycool_env.dae")
    args = parser.parse_args()
    model = shipped_model(threads=1)
    print(f"solved runs of {len(SEEDS)} seeds, {BUDGET.max_iterations:,} iterations each")
    for name in ENVIRONMENTS:
        totals = dict.fromkeys(PLANNERS, 0)
        chosen = problems(name, args.meshes)
        for problem in chosen:
            row = []
            for planner in PLANNERS:
                heuristic = functools.partial(model.heuristic, problem) if planner == "pierguard" else None
                solved = sum(plan(problem, planner, budget=BUDGET, rng=seed, heuristic=heuristic).solved for seed in SEEDS)
                totals[planner] += solved
                row.append(f"{planner} {solved}/{len(SEEDS)}")
            print(f"{problem.name:<20}" + "  ".join(row), flush=True)
        print(f"{name}: " + ", ".join(f"{p} {n}/{len(chosen) * len(SEEDS)}" for p, n in totals.items()), flush=True)


if __name__ == "__main__":
    main()
