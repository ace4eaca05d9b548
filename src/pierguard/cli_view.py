"""The ``view`` command: an offline 3D HTML view, and optionally a PNG, of a map and a plan."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import numpy as np
import typer
from rich.console import Console

from pierguard.cli_mission import read_plan
from pierguard.errors import PierGuardError
from pierguard.problems.problem import DEFAULT_CLEARANCE, Problem
from pierguard.world.grid import OccupancyGrid

out = Console(soft_wrap=True)


def check_plan_fits(grid: OccupancyGrid, plan: dict, source: str = "the plan") -> None:
    """Refuse a plan that was made on another map, or whose start, goal or path are missing or not finite."""
    for key in ("start", "goal"):
        try:
            point = np.array(plan[key], dtype=np.float64).reshape(3)
        except (KeyError, TypeError, ValueError):
            raise PierGuardError(f"{source} has no {key} (three numbers); write it with 'pierguard plan -o PLAN.json'") from None
        if not np.all(np.isfinite(point)):
            raise PierGuardError(f"{source}: the {key} is not finite")
    try:
        path = np.array(plan.get("path", []), dtype=np.float64).reshape(-1, 3)
    except (TypeError, ValueError):
        raise PierGuardError(f"{source}: the path is not a list of [x, y, z] points") from None
    if not np.all(np.isfinite(path)):
        raise PierGuardError(f"{source}: the path has non-finite points")
    recorded = plan.get("map_fingerprint")
    if recorded is not None and recorded != grid.fingerprint():
        raise PierGuardError(f"{source} was made on another map (fingerprint {recorded}, this map's {grid.fingerprint()})")
    points = np.vstack([path, np.reshape(plan["start"], (1, 3)), np.reshape(plan["goal"], (1, 3))])
    if not grid.contains(points).all():
        raise PierGuardError(f"{source} reaches outside this map: it was made on another one")


def region_of(grid: OccupancyGrid, plan: dict, clearance: float) -> np.ndarray:
    """The shipped model's heuristic region (nx, ny, nz) for the plan's start and goal."""
    from pierguard.heuristic.runtime import shipped_model

    problem = Problem(grid, plan["start"], plan["goal"], plan.get("clearance", clearance)).validate()
    return shipped_model().heuristic(problem) > 0


def write_views(grid: OccupancyGrid, plan: dict | None, output: Path, *, heuristic: bool, png: Path | None,
                clearance: float = DEFAULT_CLEARANCE, title: str = "PierGuard") -> None:
    """Write the HTML view (and the PNG) of ``grid`` and ``plan``."""
    from pierguard.viz.html import scene_figure, write_html

    if output.suffix.lower() not in (".html", ".htm"):
        raise PierGuardError(f"{output}: the view is an .html file")
    if plan is not None:
        check_plan_fits(grid, plan)
    path = np.array(plan["path"], dtype=np.float64).reshape(-1, 3) if plan else None
    trees = [np.array(e, dtype=np.float64).reshape(-1, 2, 3) for e in plan.get("trees", [])] if plan else []
    region = None
    if heuristic:
        if plan is None:
            raise PierGuardError("--heuristic needs --plan: the region depends on the start and goal")
        region = region_of(grid, plan, clearance)
    endpoints = {"start": np.array(plan["start"]), "goal": np.array(plan["goal"])} if plan else {}
    write_html(scene_figure(grid, path=path, region=region, trees=trees, title=title, **endpoints), output)
    if png is not None:
        from pierguard.viz.figures import plan_and_side

        plan_and_side(grid, path, region, png)


def view(
    map_path: Annotated[Path, typer.Argument(help="Map file (.npz or .3dmap).")],
    output: Annotated[Path, typer.Option("-o", "--output", help="HTML file to write (self-contained, offline).")],
    plan: Annotated[Optional[Path], typer.Option("--plan", help="Plan JSON to draw (path, and trees from 'plan --trees').")] = None,
    heuristic: Annotated[bool, typer.Option("--heuristic", help="Draw the shipped model's region for the plan's start and goal.")] = False,
    png: Annotated[Optional[Path], typer.Option("--png", help="Also write plan and side views as a PNG.")] = None,
    clearance: Annotated[float, typer.Option(help="Clearance for the region when the plan does not say.")] = DEFAULT_CLEARANCE,
) -> None:
    """Write an interactive 3D view of a map, its heuristic region, the trees and the path."""
    from pierguard.world.io import load_map

    grid = load_map(map_path)
    write_views(grid, read_plan(plan) if plan is not None else None, output, heuristic=heuristic, png=png,
                clearance=clearance, title=f"PierGuard: {map_path.name}")
    out.print(f"wrote {output}" + (f" and {png}" if png else ""))
