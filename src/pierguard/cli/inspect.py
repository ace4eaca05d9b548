"""The ``inspect`` command: an inspection mission for a map (coverage tour, figure-eight or lawnmower)."""

from __future__ import annotations

import json
from dataclasses import dataclass
from enum import Enum
from pathlib import Path
from typing import Annotated, Optional

import numpy as np
import typer

from pierguard.cli.common import (
    ClearanceOpt,
    bar_callback,
    clearance_of,
    compiling_notice,
    jobs_option,
    out,
    progress_bar,
)
from pierguard.errors import NoPathError, PierGuardError
from pierguard.fileio import atomic_write_text, require_file
from pierguard.heuristic.resolve import heuristic_volume
from pierguard.heuristic.runtime import ModelError
from pierguard.inspection.camera import Camera
from pierguard.inspection.patterns import PATTERNS, pile_list
from pierguard.inspection.survey import default_launch, plan_inspection
from pierguard.inspection.targets import box_targets, default_targets, mask_targets, pile_targets
from pierguard.inspection.viewpoints import DEFAULT_STANDOFFS
from pierguard.mission.plan_io import plan_record
from pierguard.planners.api import plan as run_planner
from pierguard.planners.registry import MODEL_FREE
from pierguard.planners.result import Budget
from pierguard.problems.problem import Problem
from pierguard.world.io import load_map

SEGMENT_BUDGET = Budget(max_iterations=4000, max_time_s=1.0)
"""Per planned segment: consecutive viewpoints are close; the straight ones need no planner at all."""

Pattern = Enum("Pattern", {name.replace("-", "_"): name for name in ("coverage", *PATTERNS)}, type=str)


@dataclass(frozen=True)
class PlannedJoin:
    """Joins two tour stops with a registered planner (picklable, for worker processes); grid A* where it fails."""

    planner: str = "pierguard"
    heuristic: str | None = "model"

    def __call__(self, problem: Problem) -> np.ndarray:
        volume = heuristic_volume(self.heuristic, problem)[0] if self.heuristic else None
        result = run_planner(problem, self.planner, budget=SEGMENT_BUDGET, rng=0, heuristic=volume, postprocess="shortcut")
        if result.solved:
            return result.path
        try:
            return problem.grid_path().path
        except NoPathError:
            raise PierGuardError(f"no path between tour stops {problem.start.round(2)} and {problem.goal.round(2)}") from None


def _joiner() -> PlannedJoin:
    try:
        from pierguard.heuristic.runtime import shipped_model

        shipped_model()
        return PlannedJoin()
    except ModelError as exc:
        out.print(f"The heuristic model cannot be used ({exc}): segments are planned with {MODEL_FREE}.")
        return PlannedJoin(MODEL_FREE, None)


def inspect(
    map_path: Annotated[Path, typer.Argument(help="Map file (.npz or .3dmap).")],
    output: Annotated[Optional[Path], typer.Option("-o", "--output", help="Mission JSON to write (required unless --list-piles).")] = None,
    pattern: Annotated[Pattern, typer.Option("--pattern", help="coverage: viewpoints, set cover and a tour (default); "
                                                               "figure-eight around two piles; lawnmower along a pile row.")] = Pattern.coverage,
    coverage: Annotated[float, typer.Option(help="Share of the coverable target surface to see.")] = 0.99,
    standoff: Annotated[Optional[list[float]], typer.Option("--standoff", help=f"Viewpoint distance from the surface, m (repeatable; default {' '.join(map(str, DEFAULT_STANDOFFS))}; patterns: the first).")] = None,
    camera_file: Annotated[Optional[Path], typer.Option("--camera", help="Camera TOML (horizontal_fov, vertical_fov, min_range, max_range, max_incidence).")] = None,
    launch: Annotated[Optional[tuple[float, float, float]], typer.Option("--launch", help="Launch and recovery point X Y Z (default: open water nearest the map origin).")] = None,
    piles: Annotated[Optional[tuple[int, int]], typer.Option("--piles", help="Two pile numbers (see --list-piles) for figure-eight and lawnmower.")] = None,
    depths: Annotated[Optional[list[float]], typer.Option("--depth", help="Map z of a pattern pass (repeatable; default: mid water, lawnmower three levels).")] = None,
    targets: Annotated[Optional[Path], typer.Option("--targets", help="Boolean .npy mask of the blocked voxels to inspect.")] = None,
    pile: Annotated[Optional[list[str]], typer.Option("--pile", help="Inspect the pile at 'X,Y,RADIUS' metres (repeatable).")] = None,
    box: Annotated[Optional[tuple[float, float, float, float, float, float]], typer.Option("--box", help="Inspect structures inside X0 Y0 Z0 X1 Y1 Z1.")] = None,
    list_piles: Annotated[bool, typer.Option("--list-piles", help="Print the piles found in the map, numbered, and stop.")] = False,
    clearance: ClearanceOpt = None,
    seed: Annotated[int, typer.Option(help="Seed of the viewpoint sampling.")] = 0,
    jobs: Annotated[int, typer.Option(help="Processes planning tour segments (0: all cores).")] = 0,
) -> None:
    """Plan an inspection mission: every pile face and the deck underside in view of the camera, in a short safe tour."""
    grid = load_map(map_path)
    if list_piles:
        for number, (x, y, radius) in enumerate(pile_list(grid)):
            out.print(f"{number}: x {x:.2f} m, y {y:.2f} m, radius {radius:.2f} m")
        return
    if output is None:
        raise PierGuardError("give -o MISSION.json for the mission")
    if output.suffix.lower() != ".json":
        raise PierGuardError(f"{output}: the mission is a .json file")
    clearance_m, source = clearance_of(grid, clearance)
    camera = Camera.from_toml(camera_file) if camera_file is not None else Camera()
    chosen = [o for o, given in (("--targets", targets), ("--pile", pile), ("--box", box)) if given]
    if len(chosen) > 1:
        raise PierGuardError(f"give one of --targets, --pile and --box, not {' and '.join(chosen)}")
    if targets is not None:
        surface = mask_targets(grid, _mask(targets))
    elif pile:
        surface = pile_targets(grid, np.array([_pile(text) for text in pile]))
    elif box is not None:
        surface = box_targets(grid, np.array(box))
    else:
        surface = default_targets(grid)
    start = np.array(launch, dtype=np.float64) if launch is not None else default_launch(grid, clearance_m)
    Problem(grid, start, start, clearance_m).validate()
    compiling_notice()
    join = _joiner()
    with progress_bar() as bar:
        if pattern.value == "coverage":
            result = plan_inspection(grid, surface, camera=camera, clearance=clearance_m, launch=start, join=join,
                                     coverage=coverage, standoffs=tuple(standoff or DEFAULT_STANDOFFS), rng=seed,
                                     jobs=jobs_option(jobs), progress=bar_callback(bar))
        else:
            if piles is None:
                raise PierGuardError(f"--pattern {pattern.value} needs --piles P Q (numbers from --list-piles)")
            result = PATTERNS[pattern.value](grid, surface, piles, camera=camera, clearance=clearance_m, launch=start,
                                             join=join, standoff=(standoff or [DEFAULT_STANDOFFS[0]])[0],
                                             depths=depths, jobs=jobs_option(jobs))
    document = {**result.to_document(), "pattern": pattern.value,
                **plan_record(grid, start, start, clearance_m, source, str(map_path))}
    atomic_write_text(output, json.dumps(document, indent=1) + "\n")
    report = result.report
    out.print(f"{pattern.value}: {report['viewpoints']} viewpoints, {len(result.waypoints)} waypoints, {report['length_m']:.1f} m; "
              f"{100 * report['coverage_of_coverable']:.1f} % of the coverable surface seen "
              f"({report['seen']} of {report['coverable']} elements; {report['targets'] - report['coverable']} no viewpoint sees: "
              f"{report['unseen_occluded']} occluded, {report['unseen_out_of_reach']} out of reach)")
    if "tour_over_bound" in report:
        out.print(f"tour {report['tour_cost_m']:.1f} m: {report['tour_over_bound']:.3f}x the Held-Karp bound "
                  f"({report['lower_bound_m']:.1f} m), {report['tour_over_nearest_neighbour']:.3f}x nearest-neighbour; "
                  f"planned in {report['planning_s']:.1f} s")
    out.print(f"wrote {output}")


def _mask(path: Path) -> np.ndarray:
    path = require_file(path, "target mask")
    try:
        return np.load(path, allow_pickle=False)
    except (ValueError, OSError):
        raise PierGuardError(f"{path}: not a NumPy .npy array (pickled arrays are refused)") from None


def _pile(text: str) -> tuple[float, float, float]:
    try:
        x, y, radius = (float(v) for v in text.split(","))
    except ValueError:
        raise PierGuardError(f"--pile {text!r}: write X,Y,RADIUS in metres") from None
    return x, y, radius


COMMANDS = {"inspect": inspect}
