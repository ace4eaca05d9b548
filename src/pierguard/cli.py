"""The ``pierguard`` command line: parses, calls the library, prints.

Exit status: 0 on success, 1 when no path exists, 2 for bad input (a bad file,
option or start/goal). Errors are one line on standard error.
"""

from __future__ import annotations

import json
import sys
import time
from enum import Enum
from pathlib import Path
from typing import Annotated, Optional

import numpy as np
import typer
from rich.console import Console
from rich.markup import escape
from rich.table import Table

from pierguard.errors import NoPathError, PierGuardError
from pierguard.plan_io import write_plan
from pierguard.problems.generate import sample_problems
from pierguard.problems.problem import DEFAULT_CLEARANCE, Problem
from pierguard.search.grid_planner import GridPath, solve_grid
from pierguard.world import scenes
from pierguard.world.grid import OccupancyGrid
from pierguard.world.io import load_map, save_grid
from pierguard.world.movingai import write_3dmap

app = typer.Typer(
    help="PierGuard: plan fast, safe, collision-free 3D paths under coastal piers.",
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,
    add_completion=False,
)
out = Console()
err = Console(stderr=True)

MapArg = Annotated[Path, typer.Argument(help="Map file: PierGuard .npz or Moving AI .3dmap.")]
Point = tuple[float, float, float]
StartOpt = Annotated[Point, typer.Option("--start", help="Start X Y Z (metres, or voxel indices with --voxel).")]
GoalOpt = Annotated[Point, typer.Option("--goal", help="Goal X Y Z (metres, or voxel indices with --voxel).")]
ClearanceOpt = Annotated[
    float, typer.Option("--clearance", help="Robot radius plus safety margin in metres (BlueROV2 default).")
]
JsonOpt = Annotated[bool, typer.Option("--json", help="Print one JSON object instead of a table.")]
OutputOpt = Annotated[Optional[Path], typer.Option("-o", "--output", help="Write the plan: .json (all) or .csv (path).")]


class SceneKind(str, Enum):
    map1 = "map1"
    map2 = "map2"
    random = "random"
    demo = "demo"


class PlannerName(str, Enum):
    astar = "astar"


def _error(message: str) -> None:
    err.print(f"[bold red]error:[/] {escape(message)}", highlight=False, soft_wrap=True)


def _fail(message: str, code: int = 2) -> None:
    _error(message)
    raise typer.Exit(code)


def _round(path: np.ndarray) -> list[list[float]]:
    return np.round(np.asarray(path, dtype=np.float64), 6).tolist()


def _problem(grid: OccupancyGrid, start: Point, goal: Point, clearance: float, voxel: bool) -> Problem:
    points = np.array([start, goal], dtype=np.float64)
    if voxel:
        if not np.all(np.isfinite(points)) or np.any(points != np.round(points)):
            raise PierGuardError("--voxel coordinates must be whole voxel indices")
        if not np.all(grid.index_in_bounds(points.astype(np.int64))):
            raise PierGuardError(f"a --voxel coordinate lies outside the {grid.shape} grid")
        points = grid.index_to_world(points)
    return Problem(grid, points[0], points[1], clearance).validate()


def _report(problem: Problem, found: GridPath, planner: str, elapsed: float, source: str) -> dict:
    return {
        "status": "solved",
        "planner": planner,
        "map": source,
        "start": _round(problem.start),
        "goal": _round(problem.goal),
        "clearance": problem.clearance,
        "cost": round(found.cost, 6),
        "straight_line": round(problem.straight_line_distance, 6),
        "path": _round(found.path),
        "metrics": {"grid_cost": round(found.grid_cost, 6), "expansions": found.expansions, "time_s": round(elapsed, 6)},
    }


def _print_plan(report: dict, as_json: bool) -> None:
    if as_json:
        print(json.dumps(report))
        return
    table = Table(title=f"{report['planner']} on {report['map']}", show_header=False)
    for key in ("status", "cost", "straight_line", "clearance"):
        table.add_row(key, str(report[key]))
    table.add_row("waypoints", str(len(report["path"])))
    for key, value in report["metrics"].items():
        table.add_row(key, str(value))
    out.print(table)


def _solve(map_path: Path, start: Point, goal: Point, clearance: float, voxel: bool, shortcut: bool, as_json: bool, output: Path | None, planner: str) -> None:
    if output is not None and output.suffix.lower() not in (".json", ".csv"):
        raise PierGuardError(f"{output}: unknown output type {output.suffix or '(none)'}; use .json or .csv")
    grid = load_map(map_path)
    problem = _problem(grid, start, goal, clearance, voxel)
    began = time.perf_counter()
    try:
        found = solve_grid(problem, shortcut_path=shortcut)
    except NoPathError as exc:
        if as_json:
            print(json.dumps({"status": "no_solution", "planner": planner, "map": str(map_path), "cost": None, "path": []}))
        _fail(str(exc), code=1)
    report = _report(problem, found, planner, time.perf_counter() - began, str(map_path))
    if output is not None:
        write_plan(report, output)
    _print_plan(report, as_json)


@app.command()
def generate(
    kind: Annotated[SceneKind, typer.Argument(help="map1, map2 (the paper's scenes), random (scalability) or demo.")],
    output: Annotated[Path, typer.Option("-o", "--output", help="Destination .npz (or .3dmap).")],
    seed: Annotated[int, typer.Option(help="Random seed; the same seed gives the same map.")] = 0,
    shape: Annotated[Optional[tuple[int, int, int]], typer.Option(help="Voxels along x y z (map1, map2).")] = None,
    resolution: Annotated[Optional[float], typer.Option(help="Voxel edge in metres (0.5 for map1/map2, 1 for random).")] = None,
    size: Annotated[int, typer.Option(help="Cube edge in voxels (random).")] = 64,
    density: Annotated[float, typer.Option(help="Blocked fraction (random).")] = 0.1,
    hollow_base: Annotated[bool, typer.Option(help="Irregular foundation under the deck (map2).")] = True,
    seagrass: Annotated[bool, typer.Option(help="Seagrass stalks (map2).")] = True,
) -> None:
    """Generate a seeded scene and save it."""
    if kind is SceneKind.demo:
        grid = scenes.demo_pier()
    elif kind is SceneKind.random:
        grid = scenes.random_map(seed, size=size, density=density, resolution=resolution or 1.0)
    else:
        options = {"shape": shape or scenes.DEFAULT_SHAPE, "resolution": resolution or scenes.DEFAULT_RESOLUTION}
        if kind is SceneKind.map2:
            options.update(hollow_base=hollow_base, seagrass=seagrass)
        grid = scenes.SCENES[kind.value](seed, **options)
    if output.suffix.lower() == ".3dmap":
        write_3dmap(grid, output)
    elif output.suffix.lower() == ".npz":
        save_grid(grid, output)
    else:
        raise PierGuardError(f"{output}: unknown map type {output.suffix or '(none)'}; use .npz or .3dmap")
    out.print(f"wrote {output}: {kind.value} {grid.shape} at {grid.resolution:g} m, {100 * grid.occupied_fraction:.1f} % blocked")


@app.command()
def info(
    map_path: MapArg,
    clearance: Annotated[Optional[float], typer.Option(help="Also report free space after inflating by this clearance (m).")] = None,
    as_json: JsonOpt = False,
) -> None:
    """Print a map's size, resolution, occupancy and free volume."""
    grid = load_map(map_path)
    lo, hi = grid.bounds
    facts = {
        "map": str(map_path),
        "shape": list(grid.shape),
        "voxels": int(np.prod(grid.shape)),
        "resolution_m": grid.resolution,
        "origin_m": grid.origin.tolist(),
        "extent_m": (hi - lo).tolist(),
        "occupied_fraction": round(grid.occupied_fraction, 6),
        "free_volume_m3": round(grid.free_volume, 6),
        "metadata": grid.metadata,
    }
    if clearance is not None:
        inflated = grid.inflate(clearance)
        facts["clearance_m"] = clearance
        facts["inflated_free_volume_m3"] = round(inflated.free_volume, 6)
    if as_json:
        print(json.dumps(facts))
        return
    table = Table(title=str(map_path), show_header=False)
    for key, value in facts.items():
        table.add_row(key, str(value))
    out.print(table)


@app.command()
def astar(
    map_path: MapArg,
    start: StartOpt,
    goal: GoalOpt,
    voxel: Annotated[bool, typer.Option("--voxel", help="Read --start and --goal as voxel indices.")] = False,
    clearance: ClearanceOpt = DEFAULT_CLEARANCE,
    as_json: JsonOpt = False,
    output: OutputOpt = None,
) -> None:
    """Grid A* (26-connected, no corner cutting): the voxel path, exact to the grid."""
    _solve(map_path, start, goal, clearance, voxel, False, as_json, output, "astar")


@app.command()
def plan(
    map_path: MapArg,
    start: StartOpt,
    goal: GoalOpt,
    planner: Annotated[PlannerName, typer.Option(help="Planner to use.")] = PlannerName.astar,
    voxel: Annotated[bool, typer.Option("--voxel", help="Read --start and --goal as voxel indices.")] = False,
    clearance: ClearanceOpt = DEFAULT_CLEARANCE,
    as_json: JsonOpt = False,
    output: OutputOpt = None,
) -> None:
    """Plan a collision-free path (A* then shortcutting into an any-angle path)."""
    _solve(map_path, start, goal, clearance, voxel, True, as_json, output, planner.value + "+shortcut")


@app.command()
def problems(
    map_path: MapArg,
    count: Annotated[int, typer.Option("-n", "--count", min=1, help="Number of problems.")] = 5,
    seed: Annotated[int, typer.Option(help="Random seed.")] = 0,
    hard: Annotated[bool, typer.Option(help="Blocked straight line, >= 2 % detour.")] = False,
    clearance: ClearanceOpt = DEFAULT_CLEARANCE,
    as_json: JsonOpt = False,
) -> None:
    """Sample start/goal pairs in free space with clearance."""
    found = sample_problems(load_map(map_path), count, seed, clearance=clearance, hard=hard)
    rows = [{"name": p.name, "start": _round(p.start), "goal": _round(p.goal), **p.metadata} for p in found]
    if as_json:
        print(json.dumps(rows))
        return
    table = Table("name", "start", "goal", "straight", "shortcut A*", title=str(map_path))
    for row in rows:
        table.add_row(row["name"], str(row["start"]), str(row["goal"]), f"{row['straight_line']:.2f}", f"{row['shortcut_cost']:.2f}")
    out.print(table)


@app.command()
def demo(
    out_dir: Annotated[Path, typer.Option("--out", help="Folder for the demo's files.")] = Path("pierguard-demo"),
    clearance: ClearanceOpt = DEFAULT_CLEARANCE,
) -> None:
    """The main job: build the demo pier, plan across it, write the path and a summary."""
    grid = scenes.demo_pier()
    map_path = save_grid(grid, out_dir / "demo_pier.npz")
    problem = sample_problems(grid, 1, scenes.DEMO_SEED, clearance=clearance, hard=True, min_separation=0.6)[0]
    began = time.perf_counter()
    found = solve_grid(problem)
    report = _report(problem, found, "astar+shortcut", time.perf_counter() - began, str(map_path))
    write_plan(report, out_dir / "plan.json")
    write_plan(report, out_dir / "path.csv")
    out.print(
        "No sampling planner is installed yet: planned with grid A* plus shortcutting, "
        "the best planner available."
    )
    _print_plan(report, as_json=False)
    out.print(f"wrote {map_path}, {out_dir / 'plan.json'} and {out_dir / 'path.csv'}")


def main() -> None:
    """Entry point: run the app and turn library errors into one-line messages."""
    try:
        app()
    except (PierGuardError, ValueError, OSError) as exc:
        _error(str(exc).splitlines()[0] if str(exc) else type(exc).__name__)
        sys.exit(2)
    except KeyboardInterrupt:
        err.print("interrupted")
        sys.exit(130)
