"""Planning commands: ``astar``, ``plan``, ``planners``, ``problems`` and ``demo``."""

from __future__ import annotations

import json
import time
from enum import Enum
from pathlib import Path
from typing import Annotated, Optional

import numpy as np
import typer
from rich.table import Table

from pierguard.cli.common import (
    ClearanceOpt,
    GoalOpt,
    JsonOpt,
    MapArg,
    OutputOpt,
    StartOpt,
    VoxelOpt,
    clearance_of,
    compiling_notice,
    err,
    fail,
    out,
    output_file,
    output_folder,
    problem_from,
    world_point,
)
from pierguard.cli.progress import PlanProgress
from pierguard.errors import InvalidProblemError, NoPathError, PierGuardError
from pierguard.heuristic.resolve import heuristic_source
from pierguard.heuristic.runtime import ModelError
from pierguard.mission.plan_io import plan_record, rounded, write_plan
from pierguard.planners.api import POSTPROCESS
from pierguard.planners.registry import ALL_PLANNERS, MODEL_FREE
from pierguard.planners.result import DEFAULT_MAX_ITERATIONS, Budget
from pierguard.planners.route import RouteOptions, RouteResult, plan_route
from pierguard.problems.generate import sample_problems
from pierguard.problems.problem import DEFAULT_CLEARANCE, Problem
from pierguard.search.grid_planner import GridPath
from pierguard.viz.views import write_views
from pierguard.world import scenes
from pierguard.world.io import load_map, save_grid

PlannerName = Enum("PlannerName", {name: name for name in ALL_PLANNERS}, type=str)
PostProcess = Enum("PostProcess", {name: name for name in POSTPROCESS}, type=str)
CLEARANCE_SOURCES = {"option": "--clearance", "map": "recorded in the map", "default": "the default"}


def _record(problem: Problem, source: str) -> dict:
    return plan_record(problem.grid, problem.start, problem.goal, problem.clearance,
                       problem.metadata.get("clearance_source", "option"), source)


def _grid_report(problem: Problem, found: GridPath, planner: str, elapsed: float, source: str) -> dict:
    return {
        "status": "solved",
        "planner": planner,
        "cost": round(found.cost, 6),
        "path": rounded(found.path),
        **_record(problem, source),
        "metrics": {"grid_cost": round(found.grid_cost, 6), "expansions": found.expansions, "time_s": round(elapsed, 6)},
    }


def _print_plan(report: dict, as_json: bool) -> None:
    if as_json:
        print(json.dumps(report))
        return
    table = Table(title=f"{report['planner']} on {report['map']}", show_header=False)
    for key in ("status", "cost", "straight_line"):
        table.add_row(key, str(report[key]))
    table.add_row("clearance", f"{report['clearance']:g} m ({CLEARANCE_SOURCES[report['clearance_source']]})")
    table.add_row("waypoints", str(len(report["path"])))
    for key, value in report["metrics"].items():
        if not isinstance(value, dict):  # the sampler's report is in the note
            table.add_row(key, str(value))
    if report.get("message"):
        table.add_row("note", report["message"])
    out.print(table)


def _check_output(output: Path | None, map_path: Path) -> None:
    if output is not None and output.suffix.lower() not in (".json", ".csv"):
        raise PierGuardError(f"{output}: unknown output type {output.suffix or '(none)'}; use .json or .csv")
    if output is not None:
        output_file(output, map_path)


def _emit(report: dict, as_json: bool, output: Path | None) -> None:
    if report["status"] != "solved":
        if as_json:
            print(json.dumps(report))
        fail(report.get("message") or report["status"], code=1)
    if output is not None:
        write_plan(report, output)
    _print_plan(report, as_json)
    if output is not None:  # a --json report on standard output stays one JSON document
        (err if as_json else out).print(f"wrote {output}", highlight=False)


def astar(
    map_path: MapArg,
    start: StartOpt,
    goal: GoalOpt,
    voxel: VoxelOpt = False,
    clearance: ClearanceOpt = None,
    as_json: JsonOpt = False,
    output: OutputOpt = None,
) -> None:
    """Grid A* (26-connected, no corner cutting): the voxel path, exact to the grid."""
    _check_output(output, map_path)
    problem = problem_from(load_map(map_path), start, goal, clearance, voxel)
    compiling_notice()
    began = time.perf_counter()
    try:
        found = problem.grid_path(shortcut_path=False)
    except NoPathError as exc:
        _emit({"status": "no_solution", "planner": "astar", "cost": None, "path": [], "message": str(exc)}, as_json, output)
        return
    _emit(_grid_report(problem, found, "astar", time.perf_counter() - began, str(map_path)), as_json, output)


def plan(
    map_path: MapArg,
    start: StartOpt,
    goal: GoalOpt,
    planner: Annotated[PlannerName, typer.Option(help="Planner (see 'pierguard planners').")] = PlannerName(MODEL_FREE),
    max_iter: Annotated[Optional[int], typer.Option("--max-iter", min=1, help=f"Iteration budget (default {DEFAULT_MAX_ITERATIONS:,}, or none when --time is given).")] = None,
    time_s: Annotated[Optional[float], typer.Option("--time", help="Wall-time budget in seconds; alone, the run lasts this long.")] = None,
    target_cost: Annotated[Optional[float], typer.Option("--target-cost", help="Stop once the cost is at most this (m).")] = None,
    seed: Annotated[int, typer.Option(min=0, help="Random seed; the same seed gives the same path.")] = 0,
    heuristic: Annotated[Optional[str], typer.Option(help="Heuristic region for neural_rrt_star and pierguard: 'model' (the shipped network at the map's own resolution, default), 'whole-map' (the paper's network on the whole map), 'corridor' (dilated A* path), an .onnx model or an .npy volume.")] = None,
    postprocess: Annotated[PostProcess, typer.Option(help="Shortcut, or shortcut then B-spline smoothing.")] = PostProcess("shortcut"),
    voxel: VoxelOpt = False,
    clearance: ClearanceOpt = None,
    as_json: JsonOpt = False,
    output: OutputOpt = None,
    trees: Annotated[bool, typer.Option("--trees", help="Keep the final trees' edges in the plan (for 'pierguard view').")] = False,
    via: Annotated[Optional[list[str]], typer.Option("--via", help="Pass through X,Y,Z on the way (repeatable, visited in order; each leg planned with the same budget and seed).")] = None,
) -> None:
    """Plan a collision-free path with a sampling planner.

    Budget: --max-iter, --time and --target-cost stop the run, whichever comes first;
    with none of --max-iter and --time the run stops after 20,000 iterations.
    A region planner's heuristic is computed while the trees grow and sampled from a fixed
    sample count on, so an iteration budget and a seed fix the path.
    Ctrl-C stops it and writes the best path found so far to -o.
    """
    _check_output(output, map_path)
    if time_s is not None and not (np.isfinite(time_s) and time_s > 0):
        raise PierGuardError(f"--time must be a positive number of seconds, got {time_s:g}")
    if target_cost is not None and not (np.isfinite(target_cost) and target_cost > 0):
        raise PierGuardError(f"--target-cost must be a positive number of metres, got {target_cost:g}")
    spec = ALL_PLANNERS[planner.value]
    if heuristic is not None and not spec.needs_heuristic:
        raise PierGuardError(f"--heuristic applies to the region planners "
                             f"({', '.join(n for n, p in ALL_PLANNERS.items() if p.needs_heuristic)}), not {spec.name}")
    if via and trees:
        raise PierGuardError("--trees keeps one run's trees; it does not go with --via")
    grid = load_map(map_path)
    problem = problem_from(grid, start, goal, clearance, voxel)
    points = [problem.start, *(world_point(grid, _point(text), voxel, "--via") for text in via or ()), problem.goal]
    source = heuristic_source(heuristic or spec.heuristic_source) if spec.needs_heuristic else None
    options = RouteOptions(spec.name, Budget.of(max_iter, time_s, target_cost), seed, source, postprocess.value)
    compiling_notice()
    with PlanProgress(err) as progress:
        route = _route(problem, points, options, progress)
    if route.interrupted and not route.solved:  # stopped on a leg before the goal: no route to write
        err.print("interrupted: nothing written")
        raise typer.Exit(130)
    _emit({**route.to_dict(trees), **_record(problem, str(map_path))}, as_json, output)
    if route.interrupted:
        err.print(f"interrupted: {'wrote the best path so far to ' + str(output) if output and route.solved else 'nothing written'}")
        raise typer.Exit(130)


def _route(problem: Problem, points: list, options: RouteOptions, progress=None) -> RouteResult:
    """:func:`~pierguard.planners.route.plan_route`, a bad via point named by its option."""
    try:
        return plan_route(problem.checker, points, options, progress)
    except InvalidProblemError as exc:
        raise PierGuardError(f"--{exc}" if exc.endpoint == "via" else str(exc)) from None


def _point(text: str) -> tuple[float, float, float]:
    try:
        x, y, z = (float(v) for v in text.replace(" ", ",").split(",") if v)
    except ValueError:
        raise PierGuardError(f"--via {text!r}: write X,Y,Z") from None
    return x, y, z


def planners() -> None:
    """List the planners with a one-line description and citation each, and the default."""
    table = Table("name", "description", "citation",
                  caption=f"plan uses {MODEL_FREE} when --planner is not given (it needs no heuristic model)")
    for spec in ALL_PLANNERS.values():
        table.add_row(spec.name, spec.description, spec.citation)
    out.print(table)


def problems(
    map_path: MapArg,
    count: Annotated[int, typer.Option("-n", "--count", min=1, help="Number of problems.")] = 5,
    seed: Annotated[int, typer.Option(min=0, help="Random seed.")] = 0,
    hard: Annotated[bool, typer.Option(help="Blocked straight line, >= 2 % detour.")] = False,
    clearance: ClearanceOpt = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print one JSON list instead of the table: an object per "
                                          "problem with name, start, goal (m), separation_m, straight_line, astar_cost, "
                                          "shortcut_cost, line_blocked and optimum_estimate.")] = False,
) -> None:
    """Sample start/goal pairs in free space with clearance."""
    grid = load_map(map_path)
    compiling_notice()
    found = sample_problems(grid, count, seed, clearance=clearance_of(grid, clearance)[0], hard=hard)
    rows = [{"name": p.name, "start": rounded(p.start), "goal": rounded(p.goal), **p.metadata} for p in found]
    if as_json:
        print(json.dumps(rows))
        return
    table = Table("name", "start", "goal", "straight", "shortcut A*", title=str(map_path))
    for row in rows:
        table.add_row(row["name"], str(row["start"]), str(row["goal"]), f"{row['straight_line']:.2f}", f"{row['shortcut_cost']:.2f}")
    out.print(table)


def demo(
    out_dir: Annotated[Path, typer.Option("--out", help="Folder for the demo's files (created when missing).")] = Path("pierguard-demo"),
    clearance: Annotated[Optional[float], typer.Option(help=f"Robot radius plus safety margin in metres (default {DEFAULT_CLEARANCE:g}).")] = None,
    seed: Annotated[int, typer.Option(min=0, help="Random seed of the planner.")] = 0,
) -> None:
    """The main job: build the demo pier, plan across it, write the path, a summary and a 3D view."""
    grid = scenes.demo_pier()
    clearance_m, clearance_source = clearance_of(grid, clearance)
    files = [out_dir / name for name in ("demo_pier.npz", "plan.json", "path.csv", "view.html")]
    output_folder(out_dir)
    map_path = save_grid(grid, files[0])
    problem = sample_problems(grid, 1, scenes.DEMO_SEED, clearance=clearance_m, hard=True, min_separation=0.6,
                              edge_margin=clearance_m)[0]
    problem = problem.with_endpoints(problem.start, problem.goal, problem.name,
                                     {**problem.metadata, "clearance_source": clearance_source})
    compiling_notice()
    try:
        options = RouteOptions("pierguard", Budget(), seed, heuristic_source("model"), "shortcut")
    except ModelError as exc:
        options = RouteOptions(MODEL_FREE, Budget(), seed, None, "shortcut")
        out.print(f"The heuristic model cannot be used ({exc}): planned with {MODEL_FREE} (PierGuard's B-RRT* recipe "
                  "without the region).")
    report = {**plan_route(problem.checker, [problem.start, problem.goal], options).to_dict(trees=True),
              **_record(problem, str(map_path))}
    if options.heuristic is not None:
        out.print(f"Planned with pierguard (B-RRT* sampling the region of the shipped heuristic model, computed in "
                  f"{1e3 * report['metrics'].get('heuristic_time_s', 0.0):.0f} ms while the trees grew).")
    _emit(report, False, None)
    write_plan(report, files[1])
    write_plan(report, files[2])
    write_views(grid, report, files[3], heuristic=options.heuristic is not None, png=None, clearance=clearance_m,
                title="PierGuard demo pier")
    out.print(f"wrote {', '.join(map(str, files[:-1]))} and {files[-1]}")


COMMANDS = {"astar": astar, "plan": plan, "planners": planners, "problems": problems, "demo": demo}
