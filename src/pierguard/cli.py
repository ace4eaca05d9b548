"""The ``pierguard`` command line: parses, calls the library, prints.

Exit status: 0 on success, 1 when no path exists, 2 for bad input (a bad file,
option or start/goal), 3 for an internal error, 130 when interrupted. Errors are one
line on standard error.
"""

from __future__ import annotations

import json
import os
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

from pierguard.cli_learn import ablation, bench, calibrate, dataset_app, train
from pierguard.cli_mission import export, georef, import_source
from pierguard.cli_view import view, write_views
from pierguard._numba_cache import kernels_cached
from pierguard.cli_progress import PlanProgress
from pierguard.errors import NoPathError, PierGuardError
from pierguard.fileio import require_file
from pierguard.heuristic.labels import corridor
from pierguard.heuristic.runtime import HeuristicModel, ModelError, shipped_model
from pierguard.plan_io import write_plan
from pierguard.planners.api import POSTPROCESS, plan as run_planner
from pierguard.planners.registry import ALL_PLANNERS
from pierguard.planners.result import DEFAULT_MAX_ITERATIONS, Budget, PlanResult
from pierguard.problems.generate import sample_problems
from pierguard.problems.problem import DEFAULT_CLEARANCE, Problem
from pierguard.search.grid_planner import GridPath, solve_grid
from pierguard.world import scenes
from pierguard.world.grid import INFLATION_BYTES_PER_VOXEL, OccupancyGrid, check_grid_size
from pierguard.world.io import load_map, save_grid
from pierguard.world.movingai import write_3dmap

app = typer.Typer(
    help="PierGuard: plan fast, safe, collision-free 3D paths under coastal piers.",
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,
    add_completion=False,
)
app.add_typer(dataset_app, name="dataset")
app.command()(train)
app.command()(ablation)
app.command()(calibrate)
app.command()(bench)
app.command()(export)
app.command()(georef)
app.command("import")(import_source)
app.command()(view)
out = Console()
err = Console(stderr=True)

MapArg = Annotated[Path, typer.Argument(help="Map file: PierGuard .npz or Moving AI .3dmap.")]
Point = tuple[float, float, float]
StartOpt = Annotated[Point, typer.Option("--start", help="Start X Y Z (metres, or voxel indices with --voxel).")]
GoalOpt = Annotated[Point, typer.Option("--goal", help="Goal X Y Z (metres, or voxel indices with --voxel).")]
ClearanceOpt = Annotated[
    Optional[float],
    typer.Option("--clearance", help="Robot radius plus safety margin in metres; default: the map's recorded "
                                     "clearance, else 0.5 (BlueROV2 Heavy bounding radius 0.39 + 0.11 margin)."),
]
JsonOpt = Annotated[bool, typer.Option("--json", help="Print one JSON object instead of a table.")]
VoxelOpt = Annotated[bool, typer.Option("--voxel", help="Read --start and --goal as voxel indices.")]
OutputOpt = Annotated[Optional[Path], typer.Option("-o", "--output", help="Write the plan: .json (all) or .csv (path).")]


class SceneKind(str, Enum):
    map1 = "map1"
    map2 = "map2"
    random = "random"
    demo = "demo"


PlannerName = Enum("PlannerName", {name: name for name in ALL_PLANNERS}, type=str)
PostProcess = Enum("PostProcess", {name: name for name in POSTPROCESS}, type=str)
DEFAULT_PLANNER = "rrt_star_connect"
"""The best planner that needs no heuristic model (used until a model is installed)."""


def _error(message: str) -> None:
    err.print(f"[bold red]error:[/] {escape(message)}", highlight=False, soft_wrap=True)


def _fail(message: str, code: int = 2) -> None:
    _error(message)
    raise typer.Exit(code)


def _round(path: np.ndarray) -> list[list[float]]:
    return np.round(np.asarray(path, dtype=np.float64), 6).tolist()


def _clearance(grid: OccupancyGrid, option: float | None) -> tuple[float, str]:
    """The clearance to plan with and where it came from: the option, the map's record, or the default."""
    if option is not None:
        if not np.isfinite(option) or option < 0:
            raise PierGuardError(f"--clearance must be a non-negative number of metres, got {option:g}")
        return float(option), "option"
    if "clearance" in grid.metadata:
        return float(grid.metadata["clearance"]), "map"
    return DEFAULT_CLEARANCE, "default"


def _compiling_notice() -> None:
    if not kernels_cached():
        err.print("compiling kernels (first run, about 30 s; cached afterwards)", highlight=False)


def _problem(grid: OccupancyGrid, start: Point, goal: Point, clearance: float | None, voxel: bool) -> Problem:
    clearance, source = _clearance(grid, clearance)
    points = np.array([start, goal], dtype=np.float64)
    if voxel:
        if not np.all(np.isfinite(points)) or np.any(points != np.round(points)):
            raise PierGuardError("--voxel coordinates must be whole voxel indices")
        if not np.all(grid.index_in_bounds(points.astype(np.int64))):
            raise PierGuardError(f"a --voxel coordinate lies outside the {grid.shape} grid")
        points = grid.index_to_world(points)
    return Problem(grid, points[0], points[1], clearance, metadata={"clearance_source": source}).validate()


def _context(problem: Problem, source: str) -> dict:
    return {
        "map": source,
        "start": _round(problem.start),
        "goal": _round(problem.goal),
        "clearance": problem.clearance,
        "clearance_source": problem.metadata.get("clearance_source", "option"),
        "straight_line": round(problem.straight_line_distance, 6),
        "map_top_z": round(float(problem.grid.bounds[1][2]), 6),
        "surface_z": round(problem.grid.surface_z, 6),
        "map_bounds": [_round(b) for b in problem.grid.bounds],
        "map_fingerprint": problem.grid.fingerprint(),
        **({"geo_origin": problem.grid.metadata["geo_origin"]} if "geo_origin" in problem.grid.metadata else {}),
    }


def _grid_report(problem: Problem, found: GridPath, planner: str, elapsed: float, source: str) -> dict:
    return {
        "status": "solved",
        "planner": planner,
        "cost": round(found.cost, 6),
        "path": _round(found.path),
        **_context(problem, source),
        "metrics": {"grid_cost": round(found.grid_cost, 6), "expansions": found.expansions, "time_s": round(elapsed, 6)},
    }


def _plan_report(problem: Problem, result: PlanResult, source: str, trees: bool = False) -> dict:
    report = result.to_dict(trees=trees)
    report.update(_context(problem, source))
    return report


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
        table.add_row(key, str(value))
    if report.get("message"):
        table.add_row("note", report["message"])
    out.print(table)


def _check_output(output: Path | None) -> None:
    if output is not None and output.suffix.lower() not in (".json", ".csv"):
        raise PierGuardError(f"{output}: unknown output type {output.suffix or '(none)'}; use .json or .csv")


CLEARANCE_SOURCES = {"option": "--clearance", "map": "recorded in the map", "default": "the default"}


def _emit(report: dict, as_json: bool, output: Path | None) -> None:
    if report["status"] != "solved":
        if as_json:
            print(json.dumps(report))
        _fail(report.get("message") or report["status"], code=1)
    if output is not None:
        write_plan(report, output)
    _print_plan(report, as_json)


def _heuristic(spec: str | None, problem: Problem) -> tuple[np.ndarray | None, float]:
    """A heuristic volume and the seconds it took.

    ``spec``: None, ``model`` (the shipped network), ``corridor`` (the problem's dilated
    A* path), an ``.onnx`` model file or an ``.npy`` probability volume.
    """
    began = time.perf_counter()
    if spec is None:
        return None, 0.0
    if spec == "model":
        return shipped_model().heuristic(problem), time.perf_counter() - began
    if spec == "corridor":
        return corridor(problem), time.perf_counter() - began
    path = require_file(spec, "heuristic file")
    if path.suffix.lower() == ".onnx":
        return HeuristicModel(path).heuristic(problem), time.perf_counter() - began
    if path.suffix.lower() != ".npy":
        raise PierGuardError(f"{path}: a heuristic is 'model', 'corridor', an .onnx model or an .npy volume")
    try:
        volume = np.load(path, allow_pickle=False)
    except (ValueError, OSError) as exc:
        raise PierGuardError(f"{path}: not a .npy probability volume ({str(exc).splitlines()[0]})") from None
    if not isinstance(volume, np.ndarray) or volume.dtype.kind not in "biuf":
        raise PierGuardError(f"{path}: not a numeric .npy probability volume")
    if volume.shape != problem.grid.shape:
        shapes = " x ".join(map(str, volume.shape)), " x ".join(map(str, problem.grid.shape))
        raise PierGuardError(f"{path}: heuristic shape {shapes[0]} differs from the map's {shapes[1]}")
    if not np.all(np.isfinite(volume)) or volume.min() < 0 or not volume.max() > 0:
        raise PierGuardError(f"{path}: a heuristic volume needs finite, non-negative weights, some positive")
    return volume, time.perf_counter() - began


def _with_heuristic_time(report: dict, seconds: float) -> dict:
    if seconds:
        report["metrics"]["heuristic_time_s"] = round(seconds, 6)
    return report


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
    if resolution is not None and not (np.isfinite(resolution) and resolution > 0):
        raise PierGuardError(f"--resolution must be a positive number of metres, got {resolution:g}")
    if shape is not None and min(shape) < 1:
        raise PierGuardError(f"--shape must be three positive voxel counts, got {' '.join(map(str, shape))}")
    if size < 1 or not 0 <= density < 1:
        raise PierGuardError(f"--size must be positive and --density in [0, 1), got {size} and {density:g}")
    check_grid_size(shape or (size,) * 3 if kind is SceneKind.random else shape or scenes.DEFAULT_SHAPE,
                    "the scene", INFLATION_BYTES_PER_VOXEL)
    if output.suffix.lower() not in (".npz", ".3dmap"):
        raise PierGuardError(f"{output}: unknown map type {output.suffix or '(none)'}; use .npz or .3dmap")
    if kind is SceneKind.demo:
        grid = scenes.demo_pier()
    elif kind is SceneKind.random:
        grid = scenes.random_map(seed, size=size, density=density, resolution=1.0 if resolution is None else resolution)
    else:
        options = {"shape": shape or scenes.DEFAULT_SHAPE,
               "resolution": scenes.DEFAULT_RESOLUTION if resolution is None else resolution}
        if kind is SceneKind.map2:
            options.update(hollow_base=hollow_base, seagrass=seagrass)
        grid = scenes.SCENES[kind.value](seed, **options)
    if output.suffix.lower() == ".3dmap":
        write_3dmap(grid, output)
    else:
        save_grid(grid, output)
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
        clearance, _ = _clearance(grid, clearance)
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
    voxel: VoxelOpt = False,
    clearance: ClearanceOpt = None,
    as_json: JsonOpt = False,
    output: OutputOpt = None,
) -> None:
    """Grid A* (26-connected, no corner cutting): the voxel path, exact to the grid."""
    _check_output(output)
    problem = _problem(load_map(map_path), start, goal, clearance, voxel)
    _compiling_notice()
    began = time.perf_counter()
    try:
        found = solve_grid(problem, shortcut_path=False)
    except NoPathError as exc:
        _emit({"status": "no_solution", "planner": "astar", "cost": None, "path": [], "message": str(exc)}, as_json, output)
        return
    _emit(_grid_report(problem, found, "astar", time.perf_counter() - began, str(map_path)), as_json, output)


@app.command()
def plan(
    map_path: MapArg,
    start: StartOpt,
    goal: GoalOpt,
    planner: Annotated[PlannerName, typer.Option(help="Planner (see 'pierguard planners').")] = PlannerName(DEFAULT_PLANNER),
    max_iter: Annotated[Optional[int], typer.Option("--max-iter", min=1, help=f"Iteration budget (default {DEFAULT_MAX_ITERATIONS:,}, or none when --time is given).")] = None,
    time_s: Annotated[Optional[float], typer.Option("--time", help="Wall-time budget in seconds; alone, the run lasts this long.")] = None,
    target_cost: Annotated[Optional[float], typer.Option("--target-cost", help="Stop once the cost is at most this (m).")] = None,
    seed: Annotated[int, typer.Option(help="Random seed; the same seed gives the same path.")] = 0,
    heuristic: Annotated[Optional[str], typer.Option(help="Heuristic region for neural_rrt_star and pierguard: 'model' (the shipped network, default), 'corridor' (dilated A* path), an .onnx model or an .npy volume.")] = None,
    postprocess: Annotated[PostProcess, typer.Option(help="Shortcut, or shortcut then B-spline smoothing.")] = PostProcess("shortcut"),
    voxel: VoxelOpt = False,
    clearance: ClearanceOpt = None,
    as_json: JsonOpt = False,
    output: OutputOpt = None,
    trees: Annotated[bool, typer.Option("--trees", help="Keep the final trees' edges in the plan (for 'pierguard view').")] = False,
) -> None:
    """Plan a collision-free path with a sampling planner.

    Budget: --max-iter, --time and --target-cost stop the run, whichever comes first;
    with none of --max-iter and --time the run stops after 20,000 iterations.
    Ctrl-C stops it and writes the best path found so far to -o.
    """
    _check_output(output)
    if time_s is not None and not (np.isfinite(time_s) and time_s > 0):
        raise PierGuardError(f"--time must be a positive number of seconds, got {time_s:g}")
    if target_cost is not None and not (np.isfinite(target_cost) and target_cost > 0):
        raise PierGuardError(f"--target-cost must be a positive number of metres, got {target_cost:g}")
    name = planner.value
    needs = ALL_PLANNERS[name].needs_heuristic
    if heuristic is not None and not needs:
        raise PierGuardError(f"--heuristic applies to the region planners "
                             f"({', '.join(n for n, p in ALL_PLANNERS.items() if p.needs_heuristic)}), not {name}")
    problem = _problem(load_map(map_path), start, goal, clearance, voxel)
    budget = Budget.of(max_iter, time_s, target_cost)
    volume, seconds = _heuristic(heuristic or "model", problem) if needs else (None, 0.0)
    _compiling_notice()
    with PlanProgress(err) as progress:
        result = run_planner(problem, name, budget=budget, rng=seed, heuristic=volume, postprocess=postprocess.value,
                             progress=progress)
    _emit(_with_heuristic_time(_plan_report(problem, result, str(map_path), trees), seconds), as_json, output)
    if result.interrupted:
        err.print(f"interrupted: {'wrote the best path so far to ' + str(output) if output and result.solved else 'nothing written'}")
        raise typer.Exit(130)


@app.command()
def planners() -> None:
    """List the planners with a one-line description and citation each."""
    table = Table("name", "description", "citation")
    for spec in ALL_PLANNERS.values():
        table.add_row(spec.name, spec.description, spec.citation)
    out.print(table)


@app.command()
def problems(
    map_path: MapArg,
    count: Annotated[int, typer.Option("-n", "--count", min=1, help="Number of problems.")] = 5,
    seed: Annotated[int, typer.Option(help="Random seed.")] = 0,
    hard: Annotated[bool, typer.Option(help="Blocked straight line, >= 2 % detour.")] = False,
    clearance: ClearanceOpt = None,
    as_json: JsonOpt = False,
) -> None:
    """Sample start/goal pairs in free space with clearance."""
    grid = load_map(map_path)
    _compiling_notice()
    found = sample_problems(grid, count, seed, clearance=_clearance(grid, clearance)[0], hard=hard)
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
    clearance: Annotated[float, typer.Option(help="Robot radius plus safety margin in metres.")] = DEFAULT_CLEARANCE,
    seed: Annotated[int, typer.Option(help="Random seed of the planner.")] = 0,
) -> None:
    """The main job: build the demo pier, plan across it, write the path, a summary and a 3D view."""
    grid = scenes.demo_pier()
    map_path = save_grid(grid, out_dir / "demo_pier.npz")
    problem = sample_problems(grid, 1, scenes.DEMO_SEED, clearance=_clearance(grid, clearance)[0], hard=True,
                              min_separation=0.6)[0]
    problem = problem.with_endpoints(problem.start, problem.goal, problem.name,
                                     {**problem.metadata, "clearance_source": "option"})
    _compiling_notice()
    try:
        volume, seconds = _heuristic("model", problem)
        name = "pierguard"
        out.print(f"Planned with pierguard (B-RRT* sampling the region of the shipped heuristic model, "
                  f"predicted in {1e3 * seconds:.0f} ms).")
    except ModelError as exc:
        volume, seconds, name = None, 0.0, DEFAULT_PLANNER
        out.print(f"The heuristic model cannot be used ({exc}): planned with {name} (B-RRT*), the best planner that needs none.")
    result = run_planner(problem, name, budget=Budget(), rng=seed, heuristic=volume, postprocess="shortcut")
    report = _with_heuristic_time(_plan_report(problem, result, str(map_path), trees=True), seconds)
    _emit(report, False, out_dir / "plan.json")
    write_plan(report, out_dir / "path.csv")
    write_views(grid, report, out_dir / "view.html", heuristic=volume is not None, png=None, clearance=clearance,
                title="PierGuard demo pier")
    out.print(f"wrote {map_path}, {out_dir / 'plan.json'}, {out_dir / 'path.csv'} and {out_dir / 'view.html'}")


EXTRAS = {"torch": "train", "onnx": "train", "pymap3d": "io", "pymavlink": "io", "rosbags": "io", "trimesh": "io", "pyoctomap": "io",
          "plotly": "viz", "matplotlib": "viz", "ompl": "bench"}
"""Optional dependencies and the extra that installs each."""


CRASH = 3
"""Exit status of an internal error (0 success, 1 no path, 2 bad input, 130 interrupted)."""


def main() -> None:
    """Entry point: run the app and turn library errors into one-line messages."""
    try:
        app()
    except ModuleNotFoundError as exc:
        extra = EXTRAS.get((exc.name or "").split(".")[0])
        if extra is None:
            raise
        _error(f"this command needs {exc.name}: pip install 'pierguard[{extra}]'")
        sys.exit(2)
    except (PierGuardError, ValueError, OSError) as exc:
        _error(str(exc).splitlines()[0] if str(exc) else type(exc).__name__)
        sys.exit(2)
    except KeyboardInterrupt:
        err.print("interrupted")
        sys.exit(130)
    except MemoryError:
        _error("out of memory; lower PIERGUARD_MAX_MEMORY_MB so such work is refused before it starts")
        sys.exit(CRASH)
    except Exception as exc:  # a bug, not bad input: one line, its own exit code
        if os.environ.get("PIERGUARD_DEBUG"):
            raise
        _error(f"internal error ({type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else 'no message'}); "
               "rerun with PIERGUARD_DEBUG=1 for the traceback and please report it")
        sys.exit(CRASH)
