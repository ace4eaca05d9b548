"""Losses of the heuristic network (PierGuard Sec. IV.A, Eqs. 3-5); needs the ``train`` extra.

Every loss takes logits ``z`` and targets of shape (B, 1, g, g, g) and averages over
voxels and the batch.

``bce``
    Plain binary cross-entropy against the dilated path mask.
``path``
    BCE weighted by ``w_i = 1 + lambda / d_i`` (Eq. 3, lambda = 10), ``d_i`` the
    Euclidean distance in network voxels from voxel ``i`` to the nearest voxel of the
    A* path. On the path (``d_i = 0``) the distance is taken as 1, so the weight
    peaks at ``1 + lambda`` instead of diverging.
``haus``
    The distance-transform Hausdorff loss of Karimi & Salcudean (IEEE TMI 2020, Eq. 8)
    with exponent 1: ``mean((p - y)^2 (d_gt + d_pred))``, ``p`` the predicted
    probability, ``y`` the mask, ``d_gt`` the distance to the A* path and ``d_pred`` the
    distance to the predicted region ``p > 1/2`` (computed without gradient). The first
    term penalises predicted voxels far from the path (Eq. 4's max over the prediction),
    the second path voxels far from the prediction (its max over the path). Exponent 1
    keeps it on the scale of the BCE terms with alpha2 = 0.1.
``total``
    ``alpha1 * path + alpha2 * haus`` (Eq. 5; alpha1 = 1.0, alpha2 = 0.1).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import torch
import torch.nn.functional as F
from scipy import ndimage

from pierguard.errors import InputError
from pierguard.registry import Registry


@dataclass(frozen=True)
class LossConfig:
    """Which loss and its constants (the paper's values by default)."""

    kind: str = "total"
    lam: float = 10.0
    alpha1: float = 1.0
    alpha2: float = 0.1

    def __post_init__(self) -> None:
        if self.kind not in LOSSES:
            raise InputError(f"loss kind must be one of {', '.join(LOSSES)}, got {self.kind!r}")


def path_weights(distance: torch.Tensor, lam: float) -> torch.Tensor:
    """``1 + lam / max(d, 1)`` for distances ``d`` to the path (see the module notes)."""
    return 1.0 + lam / distance.clamp(min=1.0)


def bce_loss(z: torch.Tensor, y: torch.Tensor) -> torch.Tensor:
    """Mean binary cross-entropy of logits ``z`` against mask ``y``."""
    return F.binary_cross_entropy_with_logits(z, y)


def path_loss(z: torch.Tensor, y: torch.Tensor, distance: torch.Tensor, lam: float = 10.0) -> torch.Tensor:
    """Path-weighted BCE (Eq. 3)."""
    return F.binary_cross_entropy_with_logits(z, y, weight=path_weights(distance, lam))


def region_distance(p: torch.Tensor) -> torch.Tensor:
    """Distance in voxels to the region ``p > 1/2`` per sample; ``g`` where a sample predicts nothing."""
    inside = (p.detach() > 0.5).cpu().numpy()
    out = np.empty(inside.shape, dtype=np.float32)
    for b in range(inside.shape[0]):
        if inside[b].any():
            out[b] = ndimage.distance_transform_edt(~inside[b])
        else:
            out[b] = float(inside.shape[-1])
    return torch.from_numpy(out)


def hausdorff_loss(z: torch.Tensor, y: torch.Tensor, distance: torch.Tensor) -> torch.Tensor:
    """Distance-transform Hausdorff loss (Karimi & Salcudean 2020), exponent 1."""
    p = torch.sigmoid(z)
    return ((p - y) ** 2 * (distance + region_distance(p))).mean()


def total_loss(z: torch.Tensor, y: torch.Tensor, distance: torch.Tensor, config: LossConfig) -> torch.Tensor:
    """``alpha1 L_path + alpha2 L_haus`` (Eq. 5)."""
    return config.alpha1 * path_loss(z, y, distance, config.lam) + config.alpha2 * hausdorff_loss(z, y, distance)


@dataclass(frozen=True)
class LossSpec:
    """A named loss: ``compute(z, y, distance, config) -> scalar tensor`` and what to cite."""

    name: str
    description: str
    citation: str
    compute: Callable[[torch.Tensor, torch.Tensor, torch.Tensor, LossConfig], torch.Tensor]


LOSSES: Registry[LossSpec] = Registry("loss", (
    LossSpec("bce", "binary cross-entropy against the dilated path mask", "",
             lambda z, y, distance, config: bce_loss(z, y)),
    LossSpec("path", "BCE weighted by 1 + lambda / d to the A* path (Eq. 3)", "Wang et al., PierGuard",
             lambda z, y, distance, config: path_loss(z, y, distance, config.lam)),
    LossSpec("haus", "distance-transform Hausdorff loss, exponent 1 (Eq. 4)", "Karimi & Salcudean, IEEE TMI 2020",
             lambda z, y, distance, config: hausdorff_loss(z, y, distance)),
    LossSpec("total", "alpha1 * path + alpha2 * haus (Eq. 5)", "Wang et al., PierGuard", total_loss),
))
"""The loss registry: name -> :class:`LossSpec`, in the ablation's order; the ablation trains every entry."""

LOSS_KINDS = tuple(LOSSES)
"""The names of :data:`LOSSES`."""


def loss(z: torch.Tensor, y: torch.Tensor, distance: torch.Tensor, config: LossConfig = LossConfig()) -> torch.Tensor:
    """The loss ``config.kind`` of logits ``z``, mask ``y`` and path distances ``distance``."""
    return LOSSES[config.kind].compute(z, y, distance, config)
