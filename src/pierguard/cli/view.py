"""The ``view`` command: an offline 3D HTML view, and optionally a PNG, of a map and a plan."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import numpy as np
import typer

from pierguard.cli.common import out, output_file
from pierguard.errors import PierGuardError
from pierguard.mission.plan_io import read_plan
from pierguard.problems.problem import DEFAULT_CLEARANCE
from pierguard.sim.logs import read_run
from pierguard.viz.views import write_views
from pierguard.world.io import load_map


def view(
    map_path: Annotated[Path, typer.Argument(help="Map file (.npz or .3dmap).")],
    output: Annotated[Path, typer.Option("-o", "--output", help="HTML file to write (self-contained, offline).")],
    plan: Annotated[Optional[Path], typer.Option("--plan", help="Plan JSON to draw (path, and trees from 'plan --trees').")] = None,
    heuristic: Annotated[bool, typer.Option("--heuristic", help="Draw the shipped model's region for the plan's start and goal.")] = False,
    png: Annotated[Optional[Path], typer.Option("--png", help="Also write plan and side views as a PNG.")] = None,
    clearance: Annotated[float, typer.Option(help="Clearance for the region when the plan does not say.")] = DEFAULT_CLEARANCE,
    run: Annotated[Optional[Path], typer.Option("--run", help="Simulation run folder ('pierguard simulate -o RUN_DIR'): "
                                                              "the executed trajectory by cross-track error, and safety events.")] = None,
) -> None:
    """Write an interactive 3D view of a map, its heuristic region, the trees, the path and a simulated run."""
    if not (np.isfinite(clearance) and clearance >= 0):
        raise PierGuardError(f"--clearance must be a non-negative number of metres, got {clearance:g}")
    output_file(output, map_path, plan)
    output_file(png, map_path, plan)
    grid = load_map(map_path)
    flown = read_run(run) if run is not None else None
    write_views(grid, read_plan(plan) if plan is not None else None, output, heuristic=heuristic, png=png,
                clearance=clearance, title=f"PierGuard: {map_path.name}", run=flown)
    out.print(f"wrote {output}" + (f" and {png}" if png else ""))


COMMANDS = {"view": view}
