"""What ``pierguard info`` says about a map: its size, occupancy and a short reading of its metadata."""

from __future__ import annotations

import numpy as np

from pierguard.world.grid import OccupancyGrid

SHORT = 60
"""Characters of a metadata value shown whole; a longer list or object is shown by its size."""


def map_facts(grid: OccupancyGrid, source: str) -> dict:
    """The facts ``info`` prints of ``grid`` read from ``source``, the metadata whole (for JSON)."""
    lo, hi = grid.bounds
    return {
        "map": source,
        "shape": list(grid.shape),
        "voxels": int(np.prod(grid.shape)),
        "resolution_m": grid.resolution,
        "origin_m": grid.origin.tolist(),
        "extent_m": (hi - lo).tolist(),
        "occupied_fraction": round(grid.occupied_fraction, 6),
        "free_volume_m3": round(grid.free_volume, 6),
        "metadata": grid.metadata,
    }


def brief(value, limit: int = SHORT) -> str:
    """``value`` as one short line: itself when short, else a list by its length and an object by its keys' sizes.

    Examples
    --------
    >>> brief({"piles": [1, 2, 3], "deck": {"z": 1.0}})
    "{'piles': [1, 2, 3], 'deck': {'z': 1.0}}"
    >>> brief({"piles": list(range(40)), "seed": 4})
    'piles: 40 items; seed: 4'
    >>> brief({"deck": {f"x{i}": float(i) for i in range(9)}, "piles": list(range(40))})
    'deck: (x0: 0.0; x1: 1.0; x2: 2.0; x3: 3.0; x4: 4.0; x5: 5.0; x6: 6.0; x7: 7.0; x8: 8.0); piles: 40 items'
    """
    text = str(value)
    if len(text) <= limit:
        return text
    if isinstance(value, dict):
        parts = []
        for key, item in value.items():
            line = brief(item, limit)
            parts.append(f"{key}: ({line})" if isinstance(item, dict) and len(str(item)) > limit else f"{key}: {line}")
        return "; ".join(parts)
    if isinstance(value, (list, tuple)):
        return f"{len(value)} items"
    return text[: limit - 3] + "..."
