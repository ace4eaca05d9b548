"""Speed of the nine planners on a hard 64^3 map2 problem, with OMPL side by side.

Run: ``python benchmarks/planner_speed.py`` (``--quick`` for fewer seeds and less time;
OMPL columns need ``pip install -e ".[bench]"``).

Per planner, over several seeds: iterations per second, median time to the first
solution and median time to 1 % of a reference optimum (the best cost of long
informed runs, never worse than shortcut A*). The region-based planners sample the
problem's A* corridor dilated by 4 voxels here, an oracle stand-in until a trained heuristic is
shipped, so their figures are an upper bound on what a network gives.

OMPL runs the same problem in voxel coordinates, with validity on the same inflated
grid (a Python callback, as OMPL's Python bindings require) and a motion-check
resolution of 0.1 voxel; its paths are re-checked with PierGuard's exact checker.
Each OMPL run is one ``solve`` whose termination condition reads the planner's best
cost (``bestCost``, or the problem's solution path for planners without it) and the
clock, so it records the first solution and the 1 % target as they happen.
RRTConnect does not optimise and stops at its first solution.
Finally the wall time of ``pierguard plan`` on the demo is measured with a cold and
a warm numba cache.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

from pierguard.collision import traversal
from pierguard.heuristic.labels import corridor
from pierguard.planners.api import plan
from pierguard.planners.reference import reference_optimum
from pierguard.planners.registry import PLANNERS
from pierguard.planners.result import Budget
from pierguard.planners.strategies import default_step
from pierguard.problems.generate import sample_problems
from pierguard.world import scenes


def ours(problem, target, seeds, time_limit):
    rows = {}
    heuristic = corridor(problem)
    for name, spec in PLANNERS.items():
        h = heuristic if spec.needs_heuristic else None
        rates, firsts, optimals = [], [], []
        for seed in range(seeds):
            rate_run = plan(problem, name, budget=Budget(max_iterations=20_000), rng=seed, heuristic=h)
            rates.append(rate_run.metrics.iterations / rate_run.metrics.time_s)
            run = plan(problem, name, budget=Budget(max_iterations=None, max_time_s=time_limit, target_cost=target), rng=seed, heuristic=h)
            firsts.append(run.metrics.initial_time_s if run.metrics.initial_time_s is not None else np.inf)
            optimals.append(run.metrics.optimal_time_s if run.metrics.optimal_time_s is not None else np.inf)
        rows[name] = (float(np.median(rates)), float(np.median(firsts)), float(np.median(optimals)), int(np.sum(np.isfinite(optimals))))
    return rows


def ompl_rows(problem, target, seeds, time_limit):
    """OMPL 2.x planners on the same problem; None when OMPL is not installed."""
    try:
        from ompl import base as ob, geometric as og, util as ou
    except ImportError:
        return None
    ou.setLogLevel(ou.LOG_WARN)
    grid = problem.grid
    blocked = problem.checker.blocked
    space = ob.RealVectorStateSpace(3)
    bounds = ob.RealVectorBounds(3)
    for axis, n in enumerate(grid.shape):
        bounds.setLow(axis, 0.0)
        bounds.setHigh(axis, float(n))
    space.setBounds(bounds)
    si = ob.SpaceInformation(space)
    point = np.zeros((1, 3))

    def valid(state):
        point[0, 0], point[0, 1], point[0, 2] = state[0], state[1], state[2]
        return bool(traversal.points_free(blocked, point)[0])

    si.setStateValidityChecker(valid)
    si.setStateValidityCheckingResolution(0.1 / space.getMaximumExtent())
    si.setup()
    start, goal = space.allocState(), space.allocState()
    for axis, (s, g) in enumerate(zip(grid.world_to_voxel(problem.start), grid.world_to_voxel(problem.goal))):
        start[axis], goal[axis] = float(s), float(g)
    step = default_step(problem) / grid.resolution

    target_vox = target / grid.resolution

    def run(name: str):
        """One OMPL solve, stopped by a condition that watches the best cost and the clock."""
        pdef = ob.ProblemDefinition(si)
        pdef.setStartAndGoalStates(start, goal)
        pdef.setOptimizationObjective(ob.PathLengthOptimizationObjective(si))
        planner = getattr(og, name)(si)
        if hasattr(planner, "setRange"):
            planner.setRange(step)
        planner.setProblemDefinition(pdef)
        planner.setup()
        seen = {}
        began = time.perf_counter()

        def best() -> float:
            if hasattr(planner, "bestCost"):
                return float(planner.bestCost().value())
            return float(pdef.getSolutionPath().length()) if pdef.hasExactSolution() else np.inf

        def stop() -> bool:
            now = time.perf_counter() - began
            cost = best()
            if np.isfinite(cost):
                seen.setdefault("first", now)
                if cost <= target_vox:
                    seen["optimal"] = now
                    return True
            return now > time_limit or (name == "RRTConnect" and "first" in seen)

        planner.solve(ob.PlannerTerminationCondition(stop))
        elapsed = time.perf_counter() - began
        if pdef.hasExactSolution():
            seen.setdefault("first", elapsed)
        iterations = planner.numIterations() if hasattr(planner, "numIterations") else None
        vox = None
        if pdef.hasExactSolution():
            vox = np.array([[q[0], q[1], q[2]] for q in pdef.getSolutionPath().getStates()])
        return seen.get("first", np.inf), seen.get("optimal", np.inf), (iterations / elapsed if iterations else None), vox

    ou.RNG.setSeed(1)
    rows = {}
    for name in ("RRTstar", "InformedRRTstar", "RRTConnect", "AORRTC", "BITstar"):
        rates, firsts, optimals, colliding, paths = [], [], [], 0, 0
        for _ in range(seeds):
            first, optimal, rate, vox = run(name)
            firsts.append(first)
            optimals.append(optimal)
            if rate is not None:
                rates.append(rate)
            if vox is not None:
                paths += 1
                colliding += int(not traversal.segments_free(blocked, vox[:-1].copy(), vox[1:].copy()).all())
        rows[name] = (float(np.median(rates)) if rates else np.nan, float(np.median(firsts)), float(np.median(optimals)),
                      int(np.sum(np.isfinite(optimals))), colliding, paths)
    return rows


def plan_wall_time() -> tuple[float, float]:
    """Wall time of ``pierguard plan`` on the demo with a cold, then a warm, numba cache."""
    with tempfile.TemporaryDirectory() as folder:
        demo = os.path.join(folder, "demo.npz")
        subprocess.run([sys.executable, "-m", "pierguard", "generate", "demo", "-o", demo], check=True, capture_output=True)
        problem = sample_problems(scenes.demo_pier(), 1, scenes.DEMO_SEED, hard=True, min_separation=0.6)[0]
        command = [sys.executable, "-m", "pierguard", "plan", demo, "--start", *map(str, problem.start), "--goal", *map(str, problem.goal), "--json"]
        env = {**os.environ, "NUMBA_CACHE_DIR": os.path.join(folder, "numba-cache")}
        times = []
        for _ in range(2):
            began = time.perf_counter()
            subprocess.run(command, check=True, capture_output=True, env=env)
            times.append(time.perf_counter() - began)
    return times[0], times[1]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="3 seeds and 3 s per run instead of 10 and 10 s")
    args = parser.parse_args()
    seeds, time_limit = (3, 3.0) if args.quick else (10, 10.0)
    grid = scenes.map2(1, shape=(64, 64, 64))
    problem = sample_problems(grid, 1, rng=3, hard=True)[0]
    plan(problem, "rrt_star", budget=Budget(max_iterations=100), rng=0)
    reference = reference_optimum(problem, seeds=2 if args.quick else 4, seconds=5.0 if args.quick else 20.0)
    target = 1.01 * reference
    print(f"problem: map2 64^3 at 0.5 m, straight line {problem.straight_line_distance:.3f} m, shortcut A* "
          f"{problem.metadata['shortcut_cost']:.3f} m, reference optimum {reference:.3f} m, target (1 %) {target:.3f} m")
    print(f"{seeds} seeds, {time_limit:g} s per run; medians; 'inf' = not reached")
    rows = ours(problem, target, seeds, time_limit)
    print(f"\n{'planner':20s} {'iter/s':>10s} {'t_first s':>10s} {'t_1% s':>9s} {'reached':>8s}")
    for name, (rate, first, optimal, reached) in rows.items():
        print(f"{name:20s} {rate:10,.0f} {first:10.4f} {optimal:9.3f} {reached:5d}/{seeds}")
    omp = ompl_rows(problem, target, seeds, time_limit)
    if omp is None:
        print("\nOMPL is not installed (pip install -e '.[bench]'): no side-by-side figures")
    else:
        print(f"\n{'OMPL planner':20s} {'iter/s':>10s} {'t_first s':>10s} {'t_1% s':>9s} {'reached':>8s} {'colliding':>10s}")
        for name, (rate, first, optimal, reached, colliding, paths) in omp.items():
            print(f"{name:20s} {rate:10,.0f} {first:10.4f} {optimal:9.3f} {reached:5d}/{seeds} {colliding:5d}/{paths}")
        print("\nratios (ours / OMPL, same problem, same process):")
        print(f"  rrt_star iterations/s over OMPL RRTstar: {rows['rrt_star'][0] / omp['RRTstar'][0]:.1f}x (target >= 1)")
        ratio = omp["AORRTC"][2] / rows["rrt_star_connect"][2] if np.isfinite(rows["rrt_star_connect"][2]) else 0.0
        print(f"  OMPL AORRTC time to 1 % over rrt_star_connect's: {ratio:.2f}x (target >= 1)")
        for name in omp:
            if np.isfinite(rows["pierguard"][2]):
                print(f"  OMPL {name} time to 1 % over pierguard's: {omp[name][2] / rows['pierguard'][2]:.2f}x")
    cold, warm = plan_wall_time()
    print(f"\npierguard plan on the demo: cold numba cache {cold:.1f} s (target <= 30), warm {warm:.2f} s (target <= 2)")


if __name__ == "__main__":
    main()
