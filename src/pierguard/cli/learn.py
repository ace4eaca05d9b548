"""Commands of the learned heuristic: ``dataset build|verify``, ``train`` and ``calibrate``."""

from __future__ import annotations

import os
import time
from pathlib import Path
from typing import Annotated

import typer

from pierguard.cli.common import RayOpt, bar_callback, jobs_option, out, output_folder, progress_bar, ray_option
from pierguard.heuristic import dataset as ds
from pierguard.heuristic.labels import LABEL_PATHS

dataset_app = typer.Typer(help="Build and check labelled datasets.", no_args_is_help=True, rich_markup_mode=None)


@dataset_app.command("build")
def dataset_build(
    out_dir: Annotated[Path, typer.Option("--out", help="Dataset folder; a finished part found there is kept.")],
    samples: Annotated[int, typer.Option(help="Number of labelled problems.")] = 30000,
    size: Annotated[int, typer.Option(help="Map edge in voxels (cubic maps at 0.5 m).")] = 64,
    seed: Annotated[int, typer.Option(min=0, help="Random seed.")] = 0,
    dilation: Annotated[int, typer.Option(help="Label dilation in voxels.")] = ds.DEFAULT_DILATION,
    jobs: Annotated[int, typer.Option(help="Worker processes (0: all local cores).")] = 0,
    families: Annotated[str, typer.Option(help=f"Comma-separated map families, from {', '.join(ds.FAMILY_BUILDERS)}; "
                                               f"or tile families of large maps, from {', '.join(ds.TILE_SOURCES)} "
                                               "(with --size 64).")]
    = ",".join(ds.FAMILIES),
    label_path: Annotated[str, typer.Option(help=f"Path a label dilates, from {', '.join(LABEL_PATHS)}.")] = "astar",
    ray: RayOpt = None,
) -> None:
    """Generate maps, problems, label paths and dilated masks as compressed shards (resumable)."""
    spec = ds.DatasetSpec(samples=samples, size=size, seed=seed, dilation=dilation, label_path=label_path,
                          families=tuple(f.strip() for f in families.split(",") if f.strip()))
    workers, address = jobs_option(jobs), ray_option(ray)
    output_folder(out_dir)
    started = time.perf_counter()
    with progress_bar() as bar:
        task = bar.add_task("samples", total=spec.samples)
        manifest = ds.build(spec, out_dir, jobs=workers, progress=lambda n: bar.advance(task, n), ray=address)
    out.print(f"{out_dir}: {manifest['samples']} samples ({manifest['train']} train, {manifest['test']} test on "
              f"{manifest['maps'] // ds.TEST_EVERY} unseen maps) in {len(manifest['shards'])} shards, "
              f"{time.perf_counter() - started:.1f} s")


@dataset_app.command("verify")
def dataset_verify(folder: Annotated[Path, typer.Argument(help="Dataset folder.")]) -> None:
    """Check every shard's checksum and arrays against the manifest."""
    manifest = ds.verify(folder)
    out.print(f"{folder}: OK, {manifest['samples']} samples in {len(manifest['shards'])} shards")


def train(
    data: Annotated[Path, typer.Option("--data", help="Dataset folder from 'pierguard dataset build'.")],
    out_dir: Annotated[Path, typer.Option("--out", help="Run folder: checkpoint, metrics.jsonl, model.onnx.")],
    config: Annotated[Path | None, typer.Option("--config", help="TOML config ([model], [loss], [train]).")] = None,
    resume: Annotated[bool, typer.Option(help="Continue the run in --out from its last finished epoch.")] = False,
    distributed: Annotated[bool, typer.Option("--distributed", help="Data-parallel over the processes torchrun starts "
                                              "(torchrun --nproc-per-node N -m pierguard train --distributed ...); "
                                              "gloo on CPUs, NCCL on GPUs; rank 0 writes the run.")] = False,
) -> None:
    """Train the heuristic network, evaluating and exporting ONNX after every epoch."""
    from pierguard.heuristic.train import TrainConfig
    from pierguard.heuristic.train import train as run_training

    settings = TrainConfig.load(config) if config is not None else TrainConfig()
    if distributed and os.environ.get("RANK", "0") != "0":  # the other ranks train quietly beside rank 0
        run_training(data, settings, out_dir, resume=resume, distributed=True)
        return
    with progress_bar() as bar:
        history = run_training(data, settings, out_dir, resume=resume, progress=bar_callback(bar),
                               distributed=distributed)
    if history:
        last = history[-1]
        out.print(f"{out_dir}: epoch {last['epoch']}, test loss {last['test_loss']:.4f}, IoU {last['iou']:.3f}, "
                  f"recall {last['recall']:.3f}, connectivity {100 * last['connectivity']:.1f} %")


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
        report = run_calibration(data, run_dir, validation=validation, test=test, target=target, progress=bar_callback(bar))
    measured = report["test"]
    out.print(f"{run_dir}: threshold {report['threshold']}; test connectivity {100 * measured['connectivity']:.1f} % "
              f"on {measured['samples']} problems, IoU {measured['iou']:.3f}, recall {measured['recall']:.3f}, "
              f"region {measured['region_voxels']:.0f} voxels")


COMMANDS = {"train": train, "calibrate": calibrate}
GROUPS = {"dataset": dataset_app}
