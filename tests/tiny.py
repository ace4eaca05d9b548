"""Sizes of the networks the heuristic tests train, and an export of one without lowering."""

import io
import warnings

import onnx
import torch

from pierguard.heuristic.export import OPSET, _Probability
from pierguard.heuristic.runtime import MODEL_FORMAT, MODEL_VERSION

TINY_MODEL = {"grid": 8, "base_channels": 2, "attention_strides": [8]}


def tiny_config(epochs: int, max_train: int) -> dict:
    """A training configuration of the tiny network: one thread, batches of 4, 4 test samples."""
    return {"model": TINY_MODEL,
            "train": {"epochs": epochs, "batch_size": 4, "max_train": max_train, "max_test": 4, "threads": 1}}


def unlowered_export(net) -> onnx.ModelProto:
    """``net`` as the exporter wrote models before lowering: torch's ONNX graph with PierGuard's metadata."""
    grid = net.config.grid
    sample = (torch.rand(1, 1, grid, grid, grid), torch.rand(1, 1, grid, grid, grid))
    buffer = io.BytesIO()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        torch.onnx.export(_Probability(net).eval(), sample, buffer, input_names=["e1", "e2"], output_names=["probability"],
                          dynamic_axes={"e1": {0: "batch"}, "e2": {0: "batch"}, "probability": {0: "batch"}},
                          opset_version=OPSET, dynamo=False)
    model = onnx.load_from_string(buffer.getvalue())
    onnx.helper.set_model_props(model, {"format": MODEL_FORMAT, "version": str(MODEL_VERSION), "grid": str(grid)})
    return model
