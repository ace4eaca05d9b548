"""Training the heuristic network on a dataset folder (``train`` extra).

A run folder holds ``config.json``, ``checkpoint.pt`` (after every epoch: weights,
optimiser, epoch, metrics; read back with ``torch.load(weights_only=True)``),
``metrics.jsonl`` (one line per epoch) and ``model.onnx`` (the latest epoch's export).
A run killed at any moment resumes from its last finished epoch with ``resume=True``
and, on the same machine and thread count, ends where an uninterrupted run ends:
batch order is drawn from ``SeedSequence([seed, epoch])`` and nothing else is random.
A resumed run may raise ``epochs`` (to extend a finished run); nothing else may change.

Held-out metrics, on up to ``max_test`` test samples (maps never seen in training),
at map resolution after resampling the prediction back (see
:mod:`pierguard.heuristic.region`): the loss, IoU of the region with the label mask,
recall of the A* path's voxels, and connectivity (the share of problems whose region
joins start and goal by a 26-connected voxel path; PierGuard Sec. V.C ablation).
"""

from __future__ import annotations

import dataclasses
import io
import json
import os
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import torch
from scipy import ndimage

from pierguard.errors import TrainError
from pierguard.fileio import atomic_write, atomic_write_text, read_document
from pierguard.heuristic import dataset as ds
from pierguard.heuristic.encoding import BLOB_SIGMA, endpoint_blobs, to_network_coords
from pierguard.heuristic.export import export_onnx
from pierguard.heuristic.losses import LossConfig, loss
from pierguard.heuristic.network import NetworkConfig, build_network
from pierguard.heuristic.region import DEFAULT_THRESHOLD, region_mask, region_scores
from pierguard.progress import stage_counter
from pierguard.world.arrays import network_index, pool_max, resample_nearest


@dataclass(frozen=True)
class OptimConfig:
    """Optimisation settings; ``max_train`` 0 uses the whole training split."""

    epochs: int = 4
    batch_size: int = 8
    learning_rate: float = 1e-3
    seed: int = 0
    max_train: int = 0
    max_test: int = 256
    threads: int = 2


@dataclass(frozen=True)
class TrainConfig:
    """A whole training configuration, read from TOML sections ``[model]``, ``[loss]``, ``[train]``."""

    model: NetworkConfig = field(default_factory=NetworkConfig)
    loss: LossConfig = field(default_factory=LossConfig)
    train: OptimConfig = field(default_factory=OptimConfig)

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, data: dict) -> TrainConfig:
        unknown = set(data) - {"model", "loss", "train"}
        if unknown:
            raise TrainError(f"unknown config section(s): {', '.join(sorted(unknown))}")
        try:
            model = dict(data.get("model", {}))
            if "attention_strides" in model:
                model["attention_strides"] = tuple(model["attention_strides"])
            return cls(NetworkConfig(**model), LossConfig(**data.get("loss", {})), OptimConfig(**data.get("train", {})))
        except (TypeError, ValueError) as exc:
            raise TrainError(f"bad training config: {exc}") from None

    @classmethod
    def load(cls, path: str | os.PathLike) -> TrainConfig:
        return cls.from_dict(read_document(path, "toml", TrainError, f"config file not found: {path}",
                                           f"{path}: not a TOML file"))


@dataclass
class Prepared:
    """Samples on the network grid: inputs, labels and path distances as compact arrays."""

    obstacles: np.ndarray
    label: np.ndarray
    distance: np.ndarray
    start: np.ndarray
    goal: np.ndarray
    full: list[ds.Sample]

    def __len__(self) -> int:
        return len(self.label)

    def batch(self, rows: np.ndarray) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor]:
        """Tensors e1, e2, label, distance (B, 1, g, g, g) of ``rows``."""
        grid = self.label.shape[-1]
        e1 = np.stack([endpoint_blobs(self.start[r], self.goal[r], grid) for r in rows])[:, None]
        as_tensor = lambda a: torch.from_numpy(np.ascontiguousarray(a[rows][:, None], dtype=np.float32))
        return torch.from_numpy(e1), as_tensor(self.obstacles), as_tensor(self.label), as_tensor(self.distance)


def _network_voxels(path: np.ndarray, map_shape: tuple[int, ...], grid: int) -> np.ndarray:
    return np.stack([network_index(path[:, a], map_shape[a], grid) for a in range(3)], axis=1)


def prepare(folder: str | os.PathLike, split: str, grid: int, limit: int | None = None, keep_full: bool = False,
            progress: Callable[[int], None] | None = None) -> Prepared:
    """Pool the samples of ``split`` onto the network grid (see :mod:`pierguard.heuristic.encoding`)."""
    cube = (grid,) * 3
    obstacles, labels, distances, starts, goals, full = [], [], [], [], [], []
    last_map, pooled = None, None
    for sample in ds.iter_samples(folder, split, limit):
        if sample.map_index != last_map:
            last_map, pooled = sample.map_index, pool_max(sample.blocked, cube)
        shape = sample.blocked.shape
        on_path = np.ones(cube, dtype=bool)
        on_path[tuple(_network_voxels(sample.path, shape, grid).T)] = False
        obstacles.append(pooled)
        labels.append(pool_max(sample.mask, cube))
        distances.append(ndimage.distance_transform_edt(on_path).astype(np.float16))
        starts.append(to_network_coords(sample.start, shape, grid))
        goals.append(to_network_coords(sample.goal, shape, grid))
        if keep_full:
            full.append(sample)
        if progress is not None:
            progress(1)
    if not labels:
        raise TrainError(f"{folder}: the {split} split is empty")
    return Prepared(np.stack(obstacles), np.stack(labels), np.stack(distances), np.array(starts, np.float32),
                    np.array(goals, np.float32), full)


def evaluate(net: torch.nn.Module, data: Prepared, config: TrainConfig, threshold: float = DEFAULT_THRESHOLD,
             batch_size: int = 16) -> dict:
    """Held-out loss, IoU, path recall and connectivity (see the module notes), in one pass."""
    net.eval()
    total, scores = 0.0, []
    with torch.no_grad():
        for first in range(0, len(data), batch_size):
            rows = np.arange(first, min(first + batch_size, len(data)))
            e1, e2, y, d = data.batch(rows)
            z = net(e1, e2)
            total += float(loss(z, y, d, config.loss)) * len(y)
            for p, row in zip(torch.sigmoid(z)[:, 0].numpy(), rows):
                sample = data.full[row]
                mask = region_mask(resample_nearest(p, sample.blocked.shape), sample.blocked, sample.start, sample.goal,
                                   threshold)
                scores.append(region_scores(mask, sample.mask, sample.path, sample.start, sample.goal))
    mean = {key: float(np.mean([s[key] for s in scores])) for key in ("iou", "recall", "connectivity")}
    return {"test_loss": total / len(data), **mean, "test_samples": len(data)}


def _save_checkpoint(path: Path, net, optimiser, epoch: int, history: list[dict]) -> None:
    buffer = io.BytesIO()
    torch.save({"model": net.state_dict(), "optimiser": optimiser.state_dict(), "epoch": epoch,
                "history": json.dumps(history)}, buffer)
    atomic_write(path, lambda handle: handle.write(buffer.getvalue()))


def train(data: str | os.PathLike, config: TrainConfig, out: str | os.PathLike, *, resume: bool = False,
          progress: Callable[[str, int, int], None] | None = None, distributed: bool = False) -> list[dict]:
    """Train, evaluate and export after every epoch; return the per-epoch metrics.

    Parameters
    ----------
    data : path-like
        Dataset folder (:mod:`pierguard.heuristic.dataset`).
    config : TrainConfig
    out : path-like
        Run folder.
    resume : bool
        Continue the run found in ``out``; without it an existing run is an error.
    progress : callable, optional
        ``progress(stage, done, total)`` for the preparation and batch loops.
    distributed : bool
        Train data-parallel with the other processes ``torchrun`` started
        (:mod:`pierguard.heuristic.distributed`); rank 0 evaluates and writes the run's files.
    """
    from pierguard.heuristic.distributed import Distributed

    group = Distributed.start() if distributed else None
    try:
        return _train(data, config, Path(out), resume, progress, group)
    finally:
        if group is not None:
            group.stop()


def _check_resume(out: Path, config: TrainConfig, resume: bool) -> Path:
    """The run's checkpoint path, refusing a run in ``out`` without ``resume`` or one trained with another config."""
    checkpoint = out / "checkpoint.pt"
    if checkpoint.exists() and not resume:
        raise TrainError(f"{out} holds a run; pass --resume to continue it or choose another --out")
    if resume and (out / "config.json").exists():
        held = json.loads((out / "config.json").read_text(encoding="utf-8"))
        wanted = json.loads(json.dumps(config.to_dict()))
        held["train"]["epochs"] = wanted["train"]["epochs"]
        if held != wanted:
            raise TrainError(f"{out} was trained with another config; resume it with that config (only epochs may grow)")
    return checkpoint


def _check_group(group, samples: int, batch_size: int) -> None:
    """Refuse a distributed run whose batches cannot be split over its processes."""
    if samples % batch_size and samples % batch_size < group.world:
        raise TrainError(f"--distributed: the last batch holds {samples % batch_size} samples, fewer "
                         f"than the {group.world} processes; change batch_size or max_train")
    if batch_size < group.world:
        raise TrainError(f"--distributed: batch_size {batch_size} is smaller than the {group.world} processes")


def _epoch(net, optimiser, train_set, config: TrainConfig, epoch: int, progress, group) -> float:
    """One epoch over ``train_set`` in a seeded order; returns the summed loss (over all processes)."""
    opt = config.train
    batches = -(-len(train_set) // opt.batch_size)
    order = np.random.default_rng(np.random.SeedSequence([opt.seed, epoch])).permutation(len(train_set))
    net.train()
    total = 0.0
    for b in range(batches):
        rows = order[b * opt.batch_size:(b + 1) * opt.batch_size]
        mine = rows if group is None else group.rows(rows)
        e1, e2, y, d = train_set.batch(mine)
        if group is not None:
            e1, e2, y, d = (t.to(group.device) for t in (e1, e2, y, d))
        value = loss(net(e1, e2), y, d, config.loss)
        share = 1.0 if group is None else group.world * len(mine) / len(rows)  # DDP averages: the batch's mean
        optimiser.zero_grad()
        (value * share).backward()
        optimiser.step()
        total += value.item() * len(mine)
        if progress is not None:
            progress(f"epoch {epoch + 1}/{opt.epochs}", b + 1, batches)
    return total if group is None else group.total(total)


def _write_epoch(out: Path, plain, optimiser, history: list[dict], manifest: dict, config: TrainConfig) -> None:
    """Export the network after an epoch, and write the checkpoint and the metrics so far."""
    epoch = history[-1]["epoch"]
    export_onnx(plain, out / "model.onnx", {"threshold": DEFAULT_THRESHOLD,
                                            "dilation": manifest["spec"]["dilation"],
                                            "loss": config.loss.kind, "epochs": epoch,
                                            "blob_sigma": BLOB_SIGMA, "network": config.to_dict()["model"],
                                            "families": ",".join(manifest["spec"].get("families", ds.FAMILIES))})
    _save_checkpoint(out / "checkpoint.pt", plain, optimiser, epoch, history)
    atomic_write_text(out / "metrics.jsonl", "".join(json.dumps(m, sort_keys=True) + "\n" for m in history))


def _train(data, config: TrainConfig, out: Path, resume: bool, progress, group) -> list[dict]:
    checkpoint = _check_resume(out, config, resume)
    manifest = ds.read_manifest(data)
    opt = config.train
    torch.manual_seed(opt.seed)
    torch.set_num_threads(opt.threads)
    torch.use_deterministic_algorithms(True)
    grid = config.model.grid
    train_n = min(manifest["train"], opt.max_train or manifest["train"])
    test_n = min(manifest["test"], opt.max_test)
    train_set = prepare(data, "train", grid, train_n, progress=stage_counter(progress, "prepare train", train_n))
    test_set = prepare(data, "test", grid, test_n, keep_full=True, progress=stage_counter(progress, "prepare test", test_n))
    make = lambda: build_network(grid=grid, base_channels=config.model.base_channels,  # noqa: E731
                                 attention_strides=config.model.attention_strides)
    net = make()
    history: list[dict] = []
    first_epoch = 0
    state = torch.load(checkpoint, weights_only=True) if resume and checkpoint.exists() else None
    if state is not None:
        net.load_state_dict(state["model"])
        first_epoch = int(state["epoch"])
        history = json.loads(state["history"])
    leader = group is None or group.leader
    if group is not None:
        _check_group(group, len(train_set), opt.batch_size)
        net = group.wrap(net)
    module = net.module if group is not None else net
    optimiser = torch.optim.Adam(net.parameters(), lr=opt.learning_rate)
    if state is not None:
        optimiser.load_state_dict(state["optimiser"])
    if leader:
        out.mkdir(parents=True, exist_ok=True)
        atomic_write_text(out / "config.json", json.dumps(config.to_dict(), indent=1, sort_keys=True))
    for epoch in range(first_epoch, opt.epochs):
        started = time.perf_counter()
        total = _epoch(net, optimiser, train_set, config, epoch, progress, group)
        seconds = time.perf_counter() - started
        if leader:
            plain = make()
            plain.load_state_dict({k: v.cpu() for k, v in module.state_dict().items()})
            metrics = {"epoch": epoch + 1, "train_loss": total / len(train_set), "train_samples": len(train_set),
                       "train_seconds": round(seconds, 1), **evaluate(plain, test_set, config)}
            if group is not None:
                metrics["processes"] = group.world
            history.append(metrics)
            _write_epoch(out, plain, optimiser, history, manifest, config)
        if group is not None:
            group.barrier()
    return history
