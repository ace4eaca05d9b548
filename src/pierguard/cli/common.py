"""What the command modules share: consoles, option types, errors, clearance, problems and progress."""

from __future__ import annotations

import time
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Optional

import numpy as np
import typer
from rich.console import Console
from rich.markup import escape
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

from pierguard._numba_cache import kernels_cached
from pierguard.errors import PierGuardError
from pierguard.fileio import check_output, make_folder

if TYPE_CHECKING:
    from pierguard.problems.problem import Problem
    from pierguard.world.grid import OccupancyGrid

out = Console(soft_wrap=True)
err = Console(stderr=True, soft_wrap=True)
_cache = {"cold": False}
"""Whether the current command started before its kernels were compiled (set by :func:`note_cache_state`)."""


def note_cache_state() -> None:
    """Remember whether the kernels are compiled yet; called as a command starts, before anything compiles."""
    _cache["cold"] = not kernels_cached()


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


def error(message: str) -> None:
    """Print a one-line error on standard error."""
    err.print(f"[bold red]error:[/] {escape(message)}", highlight=False, soft_wrap=True)


def fail(message: str, code: int = 2) -> None:
    """Print ``message`` as a one-line error and exit with ``code``."""
    error(message)
    raise typer.Exit(code)


def clearance_of(grid: OccupancyGrid, option: float | None) -> tuple[float, str]:
    """The clearance to plan with and where it came from: the option, the map's record, or the default."""
    from pierguard.problems.problem import DEFAULT_CLEARANCE

    if option is not None:
        if not np.isfinite(option) or option < 0:
            raise PierGuardError(f"--clearance must be a non-negative number of metres, got {option:g}")
        return float(option), "option"
    if "clearance" in grid.metadata:
        recorded = grid.metadata["clearance"]
        try:
            value = float(recorded)
        except (TypeError, ValueError):
            value = float("nan")
        if not np.isfinite(value) or value < 0:
            raise PierGuardError(f"the map records a clearance of {recorded!r}, not a non-negative number of metres; "
                                 "give --clearance")
        return value, "map"
    return DEFAULT_CLEARANCE, "default"


COMPILING_NOTICE = "compiling kernels (first run only; it can take a minute or two; cached afterwards)"
"""What a command says on standard error when it starts before this source version's kernels are compiled."""


def compiling_notice() -> None:
    """Say so on standard error when this source version's kernels were not compiled when the command started."""
    if _cache["cold"]:
        err.print(COMPILING_NOTICE, highlight=False)


def problem_from(grid: OccupancyGrid, start: Point, goal: Point, clearance: float | None, voxel: bool) -> Problem:
    """The validated problem the options name (``--voxel`` reads voxel indices); the clearance's source is in its metadata."""
    from pierguard.problems.problem import Problem

    clearance, source = clearance_of(grid, clearance)
    points = [world_point(grid, start, voxel), world_point(grid, goal, voxel)]
    problem = Problem(grid, points[0], points[1], clearance, metadata={"clearance_source": source}).validate()
    note_inflation_cache(problem.checker)
    return problem


def world_point(grid: OccupancyGrid, point: Point, voxel: bool, option: str = "--voxel") -> np.ndarray:
    """``point`` in metres: as given, or read as a voxel index with ``--voxel`` (``option`` names it in errors)."""
    point = np.array(point, dtype=np.float64)
    if not voxel:
        return point
    if not np.all(np.isfinite(point)) or np.any(point != np.round(point)):
        raise PierGuardError(f"{option} coordinates must be whole voxel indices")
    if not np.all(grid.index_in_bounds(point.astype(np.int64)[None])):
        raise PierGuardError(f"a {option} coordinate lies outside the {grid.shape} grid")
    return grid.index_to_world(point[None])[0]


def note_inflation_cache(safe) -> None:
    """Say on standard error when a cached inflation was there but not trusted (and so was rebuilt)."""
    found = safe.cache_lookup
    if found.problem:
        err.print(f"inflation cache {found.path} not used: {found.problem}; inflated again", highlight=False)


RayOpt = Annotated[Optional[str], typer.Option(
    "--ray", metavar="ADDRESS",
    help="Run the pieces on Ray: 'local' (start one here with --jobs CPUs), 'auto' (this machine's cluster), "
         "HOST:PORT or ray://HOST:PORT. The files are written here, the same bytes as without Ray.")]


def ray_option(address: str | None) -> str | None:
    """``--ray``: checked (Ray installed, the address answers) before any work starts."""
    from pierguard.workers import check_ray

    return check_ray(address)


def jobs_option(jobs: int) -> int | None:
    """``--jobs``: a positive count, or 0 for all local cores (None)."""
    if jobs < 0:
        raise PierGuardError(f"--jobs must be 0 (all cores) or a positive number of processes, got {jobs}")
    return jobs or None


class LineProgress:
    """Plain progress lines for a console that is not a terminal (a log file, a pipe, a batch job).

    A stage's line is printed when the stage finishes and at most once per
    ``interval`` seconds before that: ``epoch 1/3: 600/1500 (40 %), 5:12 elapsed``.
    It answers the calls the long jobs make of :class:`rich.progress.Progress`.
    """

    def __init__(self, console: Console, interval: float = 60.0, clock=time.monotonic) -> None:
        self.console, self.interval, self.clock = console, interval, clock
        self.tasks: list[dict] = []

    def __enter__(self) -> LineProgress:
        return self

    def __exit__(self, *exc) -> None:
        return None

    def add_task(self, description: str, total: int) -> int:
        now = self.clock()
        self.tasks.append({"description": description, "total": total, "done": 0, "began": now, "said": now})
        return len(self.tasks) - 1

    def advance(self, task: int, n: int) -> None:
        self.update(task, completed=self.tasks[task]["done"] + n)

    def update(self, task: int, completed: int) -> None:
        t = self.tasks[task]
        finished = completed >= t["total"] > t["done"]
        t["done"] = completed
        now = self.clock()
        if finished or now - t["said"] >= self.interval:
            t["said"] = now
            share = f" ({100 * completed / t['total']:.0f} %)" if t["total"] else ""
            seconds = int(now - t["began"])
            self.console.print(f"{t['description']}: {completed:,}/{t['total']:,}{share}, "
                               f"{seconds // 60}:{seconds % 60:02d} elapsed", highlight=False, markup=False)


def progress_bar(console: Console | None = None) -> Progress | LineProgress:
    """The progress display of every long job on standard error: a bar on a terminal, else plain lines."""
    console = console or err
    if not console.is_terminal:
        return LineProgress(console)
    return Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
                    TimeRemainingColumn(), console=console, transient=False)


def bar_callback(bar: Progress | LineProgress):
    """A ``progress(stage, done, total)`` callback drawing one bar per stage."""
    tasks: dict[str, int] = {}

    def update(stage: str, done: int, total: int) -> None:
        if stage not in tasks:
            tasks[stage] = bar.add_task(stage, total=total)
        bar.update(tasks[stage], completed=done)

    return update


def output_file(path: Path | None, *inputs) -> Path | None:
    """A command's output file, refused (one line, exit 2) when its folder does not exist or it is one of the
    files ``inputs`` the command reads (:func:`pierguard.fileio.check_output`); None passes through."""
    if path is None:
        return None
    return check_output(path, inputs, error=PierGuardError)


def output_folder(path: Path) -> Path:
    """A command's output folder, created (and said so on standard error) when missing."""
    if make_folder(path, error=PierGuardError):
        err.print(f"created the folder {path}", highlight=False)
    return path
