"""The heuristic-region network of PierGuard (Sec. IV.A, Fig. 2); needs the ``train`` extra.

Two inputs on a cube of ``g`` voxels (:mod:`pierguard.heuristic.encoding`): E1
(start/goal blobs) and E2 (obstacles). Each has its own convolutional encoder to
``g/2``; the features are concatenated and pass an ASPP block (Chen et al., ECCV
2018: a 1x1 branch, 3x3 branches dilated 2 and 4, and image pooling); two strided
convolutions bring them to a ``g/8`` latent. The decoder is a chain of
deconvolutions (transposed 3D convolutions), each followed by batch norm and ReLU,
with self-attention (Zhang et al., ICML 2019, SAGAN) at the stages listed in
``attention_strides`` (default: the ``g/8`` latent entering the decoder and the
``g/4`` stage; attention at ``g/2`` is left out because its cost grows with the square of the
stage's voxels and dominates training on a CPU); it ends at
``g`` with one logit per voxel.

Beyond the paper, which leaves the decoder's inputs open, each decoding stage also
receives the encoder features of its resolution (U-Net skips): they keep thin gaps
between piles sharp at this small size.

The module only builds and runs the network; losses and training live elsewhere.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch
from torch import nn


@dataclass(frozen=True)
class NetworkConfig:
    """Sizes of :class:`HeuristicNet`; ``grid`` must be a multiple of 8."""

    grid: int = 32
    base_channels: int = 8
    attention_strides: tuple[int, ...] = (8, 4)

    def __post_init__(self) -> None:
        if self.grid < 8 or self.grid % 8:
            raise ValueError(f"grid must be a positive multiple of 8, got {self.grid}")
        if self.base_channels < 2:
            raise ValueError(f"base_channels must be at least 2, got {self.base_channels}")
        if any(s not in (1, 2, 4, 8) for s in self.attention_strides):
            raise ValueError("attention_strides may hold 8, 4, 2 and 1 (decoder stages at g/8, g/4, g/2, g)")


def _conv(cin: int, cout: int, *, stride: int = 1, dilation: int = 1) -> nn.Sequential:
    return nn.Sequential(
        nn.Conv3d(cin, cout, 3, stride=stride, padding=dilation, dilation=dilation, bias=False),
        nn.BatchNorm3d(cout),
        nn.ReLU(inplace=True),
    )


def _deconv(cin: int, cout: int) -> nn.Sequential:
    return nn.Sequential(nn.ConvTranspose3d(cin, cout, 2, stride=2, bias=False), nn.BatchNorm3d(cout), nn.ReLU(inplace=True))


class Encoder(nn.Module):
    """Two 3x3x3 convolutions; the second halves the resolution. Returns both outputs."""

    def __init__(self, c: int) -> None:
        super().__init__()
        self.full = _conv(1, c)
        self.down = _conv(c, 2 * c, stride=2)

    def forward(self, x: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        full = self.full(x)
        return full, self.down(full)


class ASPP(nn.Module):
    """Atrous spatial pyramid pooling (Chen et al. 2018) over four branches, projected back."""

    def __init__(self, cin: int, cout: int) -> None:
        super().__init__()
        branch = cout // 2
        self.point = nn.Sequential(nn.Conv3d(cin, branch, 1, bias=False), nn.BatchNorm3d(branch), nn.ReLU(inplace=True))
        self.dilated = nn.ModuleList([_conv(cin, branch, dilation=d) for d in (2, 4)])
        self.pool = nn.Sequential(nn.AdaptiveAvgPool3d(1), nn.Conv3d(cin, branch, 1), nn.ReLU(inplace=True))
        self.project = nn.Sequential(nn.Conv3d(4 * branch, cout, 1, bias=False), nn.BatchNorm3d(cout), nn.ReLU(inplace=True))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        pooled = self.pool(x).expand(-1, -1, *x.shape[2:])
        return self.project(torch.cat([self.point(x), *(b(x) for b in self.dilated), pooled], dim=1))


class SelfAttention3d(nn.Module):
    """SAGAN self-attention over all voxels (Zhang et al. 2019): ``x + gamma * attention(x)``, gamma starts at 0."""

    def __init__(self, c: int) -> None:
        super().__init__()
        inner = max(1, c // 8)
        self.query = nn.Conv3d(c, inner, 1)
        self.key = nn.Conv3d(c, inner, 1)
        self.value = nn.Conv3d(c, c, 1)
        self.gamma = nn.Parameter(torch.zeros(1))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        b, c = x.shape[:2]
        q = self.query(x).flatten(2).transpose(1, 2)
        k = self.key(x).flatten(2)
        v = self.value(x).flatten(2)
        attention = torch.softmax(torch.bmm(q, k), dim=-1)
        return x + self.gamma * torch.bmm(v, attention.transpose(1, 2)).view_as(x)


class HeuristicNet(nn.Module):
    """E1, E2 (each (B, 1, g, g, g)) -> heuristic-region logits (B, 1, g, g, g)."""

    def __init__(self, config: NetworkConfig = NetworkConfig()) -> None:
        super().__init__()
        c = config.base_channels
        self.config = config
        self.encode_e1 = Encoder(c)
        self.encode_e2 = Encoder(c)
        self.aspp = ASPP(4 * c, 4 * c)
        self.down4 = _conv(4 * c, 4 * c, stride=2)
        self.down8 = _conv(4 * c, 8 * c, stride=2)
        self.up4 = _deconv(8 * c, 4 * c)
        self.fuse4 = _conv(8 * c, 4 * c)
        self.up2 = _deconv(4 * c, 2 * c)
        self.fuse2 = _conv(6 * c, 2 * c)
        self.up1 = _deconv(2 * c, c)
        self.fuse1 = _conv(3 * c, c)
        self.attend = nn.ModuleDict({
            str(s): SelfAttention3d(ch) for s, ch in ((8, 8 * c), (4, 4 * c), (2, 2 * c), (1, c)) if s in config.attention_strides
        })
        self.head = nn.Conv3d(c, 1, 1)

    def _attend(self, stride: int, x: torch.Tensor) -> torch.Tensor:
        key = str(stride)
        return self.attend[key](x) if key in self.attend else x

    def forward(self, e1: torch.Tensor, e2: torch.Tensor) -> torch.Tensor:
        full1, half1 = self.encode_e1(e1)
        full2, half2 = self.encode_e2(e2)
        context = self.aspp(torch.cat([half1, half2], dim=1))
        quarter = self.down4(context)
        latent = self._attend(8, self.down8(quarter))
        x = self._attend(4, self.fuse4(torch.cat([self.up4(latent), quarter], dim=1)))
        x = self._attend(2, self.fuse2(torch.cat([self.up2(x), context], dim=1)))
        x = self._attend(1, self.fuse1(torch.cat([self.up1(x), full1, full2], dim=1)))
        return self.head(x)


def build_network(*, grid: int = 32, base_channels: int = 8, attention_strides: tuple[int, ...] = (8, 4)) -> HeuristicNet:
    """Keyword-only builder of :class:`HeuristicNet`."""
    return HeuristicNet(NetworkConfig(grid=grid, base_channels=base_channels, attention_strides=tuple(attention_strides)))
