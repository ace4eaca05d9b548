"""Benchmark commands: ``bench`` and ``ablation``."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from pierguard.cli.common import RayOpt, bar_callback, jobs_option, out, output_folder, progress_bar, ray_option


def bench(
    suite_path: Annotated[Path, typer.Argument(help="Suite TOML (see pierguard.bench.suite).")],
    out_dir: Annotated[Path, typer.Option("--out", help="Results folder; runs already in it are kept.")],
    jobs: Annotated[int, typer.Option(help="Worker processes (0: all local cores, or with --ray every CPU of the cluster). Use 1 for timings: each run then has the machine to itself.")] = 0,
    ray: RayOpt = None,
) -> None:
    """Run problems x planners x seeds of a suite (resumable); write its tables, boxplots and convergence curves."""
    from pierguard.bench.runner import run_suite
    from pierguard.bench.suite import Suite
    from pierguard.bench.tables import write_tables

    suite = Suite.load(suite_path)
    workers, address = jobs_option(jobs), ray_option(ray)
    output_folder(out_dir)
    with progress_bar() as bar:
        runs = run_suite(suite, out_dir, jobs=workers, progress=bar_callback(bar), ray=address)
    tables = write_tables(runs, out_dir, suite.report, suite.targets)
    from pierguard.bench.figures import write_figures

    figures = write_figures(out_dir)
    out.print(f"wrote {runs}, {', '.join(str(t) for t in tables)} and {len(figures)} figures")


def ablation(
    data: Annotated[Path, typer.Option("--data", help="Dataset folder from 'pierguard dataset build'.")],
    out_dir: Annotated[Path, typer.Option("--out", help="Folder for the four runs and the table.")],
    config: Annotated[Path | None, typer.Option("--config", help="TOML config shared by the four variants.")] = None,
    problems: Annotated[int, typer.Option(min=1, help="Map-1 test problems planned on.")] = 10,
    seeds: Annotated[int, typer.Option(min=1, help="Planner seeds per problem.")] = 5,
    max_iter: Annotated[int, typer.Option("--max-iter", min=1, help="Iteration budget per planning run.")] = 20000,
    jobs: Annotated[int, typer.Option(help="Variants trained side by side (1: one after the other; 0: all local cores).")] = 1,
    ray: RayOpt = None,
) -> None:
    """Train the BCE, path-weighted, Hausdorff and total-loss variants, plan with each and with no region, and print
    the paper's ablation table."""
    from pierguard.bench.ablation import ablation_table, run_ablation
    from pierguard.heuristic.train import TrainConfig

    settings = TrainConfig.load(config) if config is not None else TrainConfig()
    workers, address = jobs_option(jobs), ray_option(ray)
    output_folder(out_dir)
    with progress_bar() as bar:
        rows = run_ablation(data, settings, out_dir, problems=problems, seeds=seeds, max_iterations=max_iter,
                            progress=bar_callback(bar), jobs=workers, ray=address)
    out.print(ablation_table(rows))


COMMANDS = {"bench": bench, "ablation": ablation}
