"""The learned heuristic region, torch-free side: the shipped model's runtime, regions and labels.

Training (``train``, ``network``, ``losses``, ``export``) needs the ``train`` extra and
is imported from its modules.
"""

from pierguard.heuristic.labels import corridor, path_mask
from pierguard.heuristic.region import connected, region_mask, region_volume
from pierguard.heuristic.resolve import heuristic_volume
from pierguard.heuristic.runtime import HeuristicModel, ModelError, shipped_model

__all__ = [
    "HeuristicModel",
    "ModelError",
    "connected",
    "corridor",
    "heuristic_volume",
    "path_mask",
    "region_mask",
    "region_volume",
    "shipped_model",
]
