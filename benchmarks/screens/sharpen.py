"""Recipes of the screen that asked whether PierGuard should sample its region more sharply.

    python benchmarks/recipe_trial.py pierguard sharp2 sharp4 flat --recipes benchmarks/screens/sharpen.py --seeds 10 --first-seed 40 --seconds 3

``sharpK`` is ``pierguard`` whose region sampler weighs a voxel by the network's
probability to the power ``K`` instead of the probability itself, so the samples
crowd where the network is most confident; ``flat`` weighs every voxel of the region
alike (the power 0). ``benchmarks/RESULTS.md`` ("Other measurements") gives what the
screen measured.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from pierguard.planners.registry import HANDOVER, LOCAL, PLANNERS, _informed
from pierguard.sampling import GuildSampler, HandoverSampler, MixtureSampler, RegionSampler


def _recipe(power: float):
    """PierGuard's sampler with its region's weights raised to ``power`` (0: the region's voxels alike)."""
    def sampler(problem, heuristic):
        weights = np.where(heuristic > 0, np.power(heuristic, power, dtype=np.float32), np.float32(0))
        region = MixtureSampler(RegionSampler(problem, weights), LOCAL, GuildSampler(problem))
        return _informed(problem, HandoverSampler(region, GuildSampler(problem), HANDOVER))
    return sampler


RECIPES = [dataclasses.replace(PLANNERS["pierguard"], name=name, sampler=_recipe(power))
           for name, power in (("sharp2", 2.0), ("sharp3", 3.0), ("sharp4", 4.0), ("flat", 0.0))]
