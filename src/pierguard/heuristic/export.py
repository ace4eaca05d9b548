"""Export a trained :class:`~pierguard.heuristic.network.HeuristicNet` to ONNX (``train`` extra).

The graph takes ``e1`` and ``e2`` (N, 1, g, g, g) float32 and returns ``probability``
(N, 1, g, g, g), the sigmoid of the logits, with its 3-D convolutions lowered to 2-D
ones over depth slices (:mod:`pierguard.heuristic.lowering`: the same function, faster
under onnxruntime). Its metadata (:data:`MODEL_FORMAT`,
version, grid, blob width, threshold, dilation, loss, epochs) lets the runtime refuse
a model made for something else. The export is checked against torch on one input.
"""

from __future__ import annotations

import io
import json
import os
import warnings
from pathlib import Path

import numpy as np
import onnx
import torch

from pierguard.fileio import atomic_write
from pierguard.heuristic.lowering import lower
from pierguard.heuristic.network import HeuristicNet
from pierguard.heuristic.runtime import MODEL_FORMAT, MODEL_VERSION, HeuristicModel

OPSET = 17


class _Probability(torch.nn.Module):
    def __init__(self, net: HeuristicNet) -> None:
        super().__init__()
        self.net = net

    def forward(self, e1: torch.Tensor, e2: torch.Tensor) -> torch.Tensor:
        return torch.sigmoid(self.net(e1, e2))


def torch_graph(net: HeuristicNet, sample: tuple[torch.Tensor, torch.Tensor], metadata: dict) -> onnx.ModelProto:
    """``net`` (in eval mode) traced on ``sample`` as torch writes it, before lowering, with PierGuard's
    metadata and ``metadata``."""
    buffer = io.BytesIO()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        torch.onnx.export(_Probability(net).eval(), sample, buffer, input_names=["e1", "e2"], output_names=["probability"],
                          dynamic_axes={"e1": {0: "batch"}, "e2": {0: "batch"}, "probability": {0: "batch"}},
                          opset_version=OPSET, dynamo=False)
    model = onnx.load_from_string(buffer.getvalue())
    meta = {"format": MODEL_FORMAT, "version": str(MODEL_VERSION), "grid": str(net.config.grid),
            **{k: v if isinstance(v, str) else json.dumps(v) for k, v in metadata.items()}}
    onnx.helper.set_model_props(model, meta)
    return model


def export_onnx(net: HeuristicNet, path: str | os.PathLike, metadata: dict) -> Path:
    """Write ``net`` (in eval mode) as ONNX to ``path`` atomically, with ``metadata``; return the path.

    Raises
    ------
    RuntimeError
        When onnxruntime's output differs from torch's by more than 1e-4.
    """
    grid = net.config.grid
    was_training = net.training
    net.eval()
    generator = torch.Generator().manual_seed(0)
    sample = (torch.rand(1, 1, grid, grid, grid, generator=generator), torch.rand(1, 1, grid, grid, grid, generator=generator))
    data = lower(torch_graph(net, sample, metadata)).SerializeToString()
    with torch.no_grad():
        expected = torch.sigmoid(net(*sample)).numpy()
    got = HeuristicModel.from_bytes(data, "exported model").run(sample[0].numpy(), sample[1].numpy())
    net.train(was_training)
    if not np.allclose(got, expected, atol=1e-4):
        raise RuntimeError(f"ONNX export differs from torch by {np.abs(got - expected).max():.2e}")
    return atomic_write(path, lambda handle: handle.write(data))
