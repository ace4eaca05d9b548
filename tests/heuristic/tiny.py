"""Sizes of the networks the heuristic tests train."""

TINY_MODEL = {"grid": 8, "base_channels": 2, "attention_strides": [8]}
