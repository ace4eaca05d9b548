"""The views of a map and a plan: the offline HTML scene and, optionally, the plan and side PNG."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from pierguard.errors import PierGuardError
from pierguard.mission.plan_io import check_plan_fits
from pierguard.problems.problem import DEFAULT_CLEARANCE, Problem
from pierguard.world.grid import OccupancyGrid


def region_of(grid: OccupancyGrid, plan: dict, clearance: float) -> np.ndarray:
    """The shipped model's heuristic region (nx, ny, nz) for the plan's start and goal."""
    from pierguard.heuristic.runtime import shipped_model

    problem = Problem(grid, plan["start"], plan["goal"], plan.get("clearance", clearance)).validate()
    return np.asarray(shipped_model().heuristic(problem)) > 0


def write_views(grid: OccupancyGrid, plan: dict | None, output: Path, *, heuristic: bool, png: Path | None,
                clearance: float = DEFAULT_CLEARANCE, title: str = "PierGuard", run: dict | None = None) -> None:
    """Write the HTML view (and the PNG) of ``grid``, ``plan`` and a simulation ``run`` (see ``read_run``)."""
    from pierguard.viz.html import scene_figure, write_html

    if output.suffix.lower() not in (".html", ".htm"):
        raise PierGuardError(f"{output}: the view is an .html file")
    if plan is not None:
        check_plan_fits(grid, plan)
    inspection = plan if plan is not None and plan.get("kind") == "inspection" else None
    path = np.array(plan.get("path", plan.get("waypoints")), dtype=np.float64).reshape(-1, 3) if plan else None
    trees = [np.array(e, dtype=np.float64).reshape(-1, 2, 3) for e in plan.get("trees", [])] if plan else []
    region = None
    if heuristic:
        if plan is None:
            raise PierGuardError("--heuristic needs --plan: the region depends on the start and goal")
        region = region_of(grid, plan, clearance)
    if run is not None and not grid.contains(run["position"]).all():
        raise PierGuardError("the run leaves this map: it was flown on another one")
    endpoints = {"start": np.array(plan["start"]), "goal": np.array(plan["goal"])} if plan else {}
    write_html(scene_figure(grid, path=path, region=region, trees=trees, run=run, inspection=inspection, title=title,
                            **endpoints), output)
    if png is not None:
        from pierguard.viz.figures import plan_and_side

        plan_and_side(grid, path, region, png)
