"""Sizes of the networks the heuristic tests train, and an export of one without lowering."""

import onnx
import torch

from pierguard.heuristic.export import torch_graph

TINY_MODEL = {"grid": 8, "base_channels": 2, "attention_strides": [8]}


def tiny_config(epochs: int, max_train: int) -> dict:
    """A training configuration of the tiny network: one thread, batches of 4, 4 test samples."""
    return {"model": TINY_MODEL,
            "train": {"epochs": epochs, "batch_size": 4, "max_train": max_train, "max_test": 4, "threads": 1}}


def unlowered_export(net) -> onnx.ModelProto:
    """``net`` as the exporter wrote models before lowering: torch's ONNX graph with PierGuard's metadata."""
    grid = net.config.grid
    return torch_graph(net.eval(), (torch.rand(1, 1, grid, grid, grid), torch.rand(1, 1, grid, grid, grid)), {})
