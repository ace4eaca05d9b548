"""Commands of the learned heuristic: ``dataset build|verify``, ``train``, ``ablation``."""

from __future__ import annotations

import time
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

from pierguard.errors import PierGuardError
from pierguard.heuristic import dataset as ds

out = Console(soft_wrap=True)
dataset_app = typer.Typer(help="Build and check labelled datasets.", no_args_is_help=True, rich_markup_mode=None)


def _jobs(jobs: int) -> int | None:
    """``--jobs``: a positive count, or 0 for all local cores (None)."""
    if jobs < 0:
        raise PierGuardError(f"--jobs must be 0 (all cores) or a positive number of processes, got {jobs}")
    return jobs or None

def progress_bar() -> Progress:
    """The progress bar of every long job."""
    return Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
                    TimeRemainingColumn(), console=Console(stderr=True), transient=False)


@dataset_app.command("build")
def dataset_build(
    out_dir: Annotated[Path, typer.Option("--out", help="Dataset folder; a finished part found there is kept.")],
    samples: Annotated[int, typer.Option(help="Number of labelled problems.")] = 30000,
    size: Annotated[int, typer.Option(help="Map edge in voxels (cubic maps at 0.5 m).")] = 64,
    seed: Annotated[int, typer.Option(help="Random seed.")] = 0,
    dilation: Annotated[int, typer.Option(help="Label dilation in voxels.")] = ds.DEFAULT_DILATION,
    jobs: Annotated[int, typer.Option(help="Worker processes (0: all local cores).")] = 0,
) -> None:
    """Generate maps, problems, A* paths and dilated masks as compressed shards (resumable)."""
    spec = ds.DatasetSpec(samples=samples, size=size, seed=seed, dilation=dilation)
    workers = _jobs(jobs)
    started = time.perf_counter()
    with progress_bar() as bar:
        task = bar.add_task("samples", total=spec.samples)
        manifest = ds.build(spec, out_dir, jobs=workers, progress=lambda n: bar.advance(task, n))
    out.print(f"{out_dir}: {manifest['samples']} samples ({manifest['train']} train, {manifest['test']} test on "
              f"{manifest['maps'] // ds.TEST_EVERY} unseen maps) in {len(manifest['shards'])} shards, "
              f"{time.perf_counter() - started:.1f} s")


@dataset_app.command("verify")
def dataset_verify(folder: Annotated[Path, typer.Argument(help="Dataset folder.")]) -> None:
    """Check every shard's checksum and arrays against the manifest."""
    manifest = ds.verify(folder)
    out.print(f"{folder}: OK, {manifest['samples']} samples in {len(manifest['shards'])} shards")


def _bar_callback(bar: Progress):
    tasks: dict[str, int] = {}

    def update(stage: str, done: int, total: int) -> None:
        if stage not in tasks:
            tasks[stage] = bar.add_task(stage, total=total)
        bar.update(tasks[stage], completed=done)

    return update


def train(
    data: Annotated[Path, typer.Option("--data", help="Dataset folder from 'pierguard dataset build'.")],
    out_dir: Annotated[Path, typer.Option("--out", help="Run folder: checkpoint, metrics.jsonl, model.onnx.")],
    config: Annotated[Path | None, typer.Option("--config", help="TOML config ([model], [loss], [train]).")] = None,
    resume: Annotated[bool, typer.Option(help="Continue the run in --out from its last finished epoch.")] = False,
) -> None:
    """Train the heuristic network, evaluating and exporting ONNX after every epoch."""
    from pierguard.heuristic.train import TrainConfig, train as run_training

    settings = TrainConfig.load(config) if config is not None else TrainConfig()
    with progress_bar() as bar:
        history = run_training(data, settings, out_dir, resume=resume, progress=_bar_callback(bar))
    if history:
        last = history[-1]
        out.print(f"{out_dir}: epoch {last['epoch']}, test loss {last['test_loss']:.4f}, IoU {last['iou']:.3f}, "
                  f"recall {last['recall']:.3f}, connectivity {100 * last['connectivity']:.1f} %")


def ablation(
    data: Annotated[Path, typer.Option("--data", help="Dataset folder from 'pierguard dataset build'.")],
    out_dir: Annotated[Path, typer.Option("--out", help="Folder for the four runs and the table.")],
    config: Annotated[Path | None, typer.Option("--config", help="TOML config shared by the four variants.")] = None,
    problems: Annotated[int, typer.Option(min=1, help="Map-1 test problems planned on.")] = 10,
    seeds: Annotated[int, typer.Option(min=1, help="Planner seeds per problem.")] = 5,
    max_iter: Annotated[int, typer.Option("--max-iter", min=1, help="Iteration budget per planning run.")] = 20000,
) -> None:
    """Train the BCE, path-weighted, Hausdorff and total-loss variants and print the paper's ablation table."""
    from pierguard.heuristic.ablation import ablation_table, run_ablation
    from pierguard.heuristic.train import TrainConfig

    settings = TrainConfig.load(config) if config is not None else TrainConfig()
    with progress_bar() as bar:
        rows = run_ablation(data, settings, out_dir, problems=problems, seeds=seeds, max_iterations=max_iter,
                            progress=_bar_callback(bar))
    out.print(ablation_table(rows))


def calibrate(
    data: Annotated[Path, typer.Option("--data", help="Dataset folder the run was trained on.")],
    run_dir: Annotated[Path, typer.Option("--run", help="Run folder from 'pierguard train'.")],
    validation: Annotated[int, typer.Option(min=1, help="Validation problems (training-split samples the run skipped).")] = 500,
    test: Annotated[int, typer.Option(min=1, help="Test problems measured at the chosen threshold.")] = 1000,
    target: Annotated[float, typer.Option(help="Validation connectivity the threshold must reach.")] = 0.99,
) -> None:
    """Choose the region threshold on validation problems, write it into the model, measure the test split."""
    from pierguard.heuristic.calibrate import calibrate as run_calibration

    with progress_bar() as bar:
        report = run_calibration(data, run_dir, validation=validation, test=test, target=target, progress=_bar_callback(bar))
    measured = report["test"]
    out.print(f"{run_dir}: threshold {report['threshold']}; test connectivity {100 * measured['connectivity']:.1f} % "
              f"on {measured['samples']} problems, IoU {measured['iou']:.3f}, recall {measured['recall']:.3f}, "
              f"region {measured['region_voxels']:.0f} voxels")


def bench(
    suite_path: Annotated[Path, typer.Argument(help="Suite TOML (see pierguard.bench.suite).")],
    out_dir: Annotated[Path, typer.Option("--out", help="Results folder; runs already in it are kept.")],
    jobs: Annotated[int, typer.Option(help="Worker processes (0: all local cores). Use 1 for timings: each run then has the machine to itself.")] = 0,
) -> None:
    """Run problems x planners x seeds of a suite (resumable); write its tables, boxplots and convergence curves."""
    from pierguard.bench.runner import run_suite
    from pierguard.bench.suite import Suite
    from pierguard.bench.tables import write_tables

    suite = Suite.load(suite_path)
    workers = _jobs(jobs)
    with progress_bar() as bar:
        runs = run_suite(suite, out_dir, jobs=workers, progress=_bar_callback(bar))
    tables = write_tables(runs, out_dir, suite.report)
    from pierguard.bench.figures import write_figures

    figures = write_figures(out_dir)
    out.print(f"wrote {runs}, {', '.join(str(t) for t in tables)} and {len(figures)} figures")
