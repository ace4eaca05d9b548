"""Data-parallel training under ``torchrun``: DistributedDataParallel (Li et al., VLDB 2020), gloo on CPU, NCCL on GPU.

Every process draws the same batch order; process ``r`` of ``W`` takes rows
``r, r + W, ...`` of each batch, and its loss is scaled by ``W n_r / n`` (``n_r`` its
rows, ``n`` the batch's), so the gradient DDP averages is the gradient of the whole
batch's mean loss, as one process computes it. Batch normalisation is taken over the
whole batch too: :class:`GlobalBatchNorm3d` sums each channel's count and sum, then its
squared deviations from the mean, over the processes (with gradients through the sums), since torch's own
``SyncBatchNorm`` runs on GPUs only; on a GPU that is what is used. What is left
between a distributed and a single-process run is floating-point summation order.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import torch
import torch.distributed as dist
from torch import nn

from pierguard.errors import TrainError

TORCHRUN_VARIABLES = ("RANK", "WORLD_SIZE", "LOCAL_RANK", "MASTER_ADDR", "MASTER_PORT")
"""What ``torchrun`` sets for each process it starts."""


class _SumOverProcesses(torch.autograd.Function):
    """The sum of a tensor over the processes; its gradient, the sum of the gradients (each process's loss
    depends on every process's share of the sum)."""

    @staticmethod
    def forward(ctx, tensor: torch.Tensor) -> torch.Tensor:
        total = tensor.clone()
        dist.all_reduce(total)
        return total

    @staticmethod
    def backward(ctx, grad: torch.Tensor) -> torch.Tensor:
        total = grad.clone()
        dist.all_reduce(total)
        return total


class GlobalBatchNorm3d(nn.BatchNorm3d):
    """:class:`torch.nn.BatchNorm3d` whose training statistics are those of the batch over every process."""

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        if not (self.training and dist.is_available() and dist.is_initialized()):
            return super().forward(x)
        dims = (0, 2, 3, 4)
        c = x.shape[1]
        count = torch.full((1,), x.numel() / c, dtype=x.dtype, device=x.device)
        totals = _SumOverProcesses.apply(torch.cat([x.sum(dims), count]))
        n = totals[-1]
        mean = totals[:c] / n
        shape = (1, c, 1, 1, 1)
        centred = x - mean.view(shape)  # two passes: no cancellation when the spread is small beside the mean
        var = _SumOverProcesses.apply((centred * centred).sum(dims)) / n
        with torch.no_grad():
            self.num_batches_tracked += 1
            m = self.momentum if self.momentum is not None else 1.0 / float(self.num_batches_tracked)
            self.running_mean.mul_(1 - m).add_(m * mean.detach())
            self.running_var.mul_(1 - m).add_(m * var.detach() * n / (n - 1))
        y = centred / torch.sqrt(var.view(shape) + self.eps)
        return y * self.weight.view(shape) + self.bias.view(shape) if self.affine else y


def _global_batch_norm(module: nn.Module) -> nn.Module:
    """``module`` with every BatchNorm3d made a :class:`GlobalBatchNorm3d` holding the same parameters and buffers."""
    for name, child in module.named_children():
        if type(child) is nn.BatchNorm3d:
            replacement = GlobalBatchNorm3d(child.num_features, child.eps, child.momentum, child.affine,
                                            child.track_running_stats)
            replacement.load_state_dict(child.state_dict())
            setattr(module, name, replacement)
        else:
            _global_batch_norm(child)
    return module


@dataclass
class Distributed:
    """This process's place in a ``torchrun`` job.

    Attributes
    ----------
    rank, world : int
        This process's rank and the number of processes.
    device : torch.device
        ``cuda:LOCAL_RANK`` with NCCL when GPUs are present, else the CPU with gloo.
    """

    rank: int
    world: int
    device: torch.device

    @classmethod
    def start(cls) -> Distributed:
        """Join the process group ``torchrun`` set up.

        Raises
        ------
        TrainError
            When this process was not started by ``torchrun``.
        """
        missing = [v for v in TORCHRUN_VARIABLES if v not in os.environ]
        if missing:
            raise TrainError("--distributed runs under torchrun: torchrun --nproc-per-node N -m pierguard train "
                             f"--distributed ... ({', '.join(missing)} not set)")
        cuda = torch.cuda.is_available()
        local = int(os.environ["LOCAL_RANK"])
        if not dist.is_initialized():
            dist.init_process_group("nccl" if cuda else "gloo")
        device = torch.device(f"cuda:{local}") if cuda else torch.device("cpu")
        if cuda:
            torch.cuda.set_device(device)
        return cls(dist.get_rank(), dist.get_world_size(), device)

    @property
    def leader(self) -> bool:
        """Whether this process writes the run's files (rank 0)."""
        return self.rank == 0

    def wrap(self, net: nn.Module) -> nn.Module:
        """``net`` on this process's device, its batch norms global, inside DistributedDataParallel."""
        from torch.nn.parallel import DistributedDataParallel

        net = nn.SyncBatchNorm.convert_sync_batchnorm(net) if self.device.type == "cuda" else _global_batch_norm(net)
        net = net.to(self.device)
        return DistributedDataParallel(net, device_ids=[self.device.index] if self.device.type == "cuda" else None)

    def rows(self, batch):
        """This process's share of a batch's rows: every ``world``-th from its rank."""
        return batch[self.rank::self.world]

    def total(self, value: float) -> float:
        """The sum of ``value`` over the processes."""
        tensor = torch.tensor([value], dtype=torch.float64)
        dist.all_reduce(tensor)
        return float(tensor.item())

    def barrier(self) -> None:
        dist.barrier()

    def stop(self) -> None:
        if dist.is_initialized():
            dist.destroy_process_group()
