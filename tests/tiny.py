"""Sizes of the networks the heuristic tests train."""

TINY_MODEL = {"grid": 8, "base_channels": 2, "attention_strides": [8]}


def tiny_config(epochs: int, max_train: int) -> dict:
    """A training configuration of the tiny network: one thread, batches of 4, 4 test samples."""
    return {"model": TINY_MODEL,
            "train": {"epochs": epochs, "batch_size": 4, "max_train": max_train, "max_test": 4, "threads": 1}}
