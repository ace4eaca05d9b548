"""Recipes of the screens that chose PierGuard's region power (``pierguard.planners.registry.SHARPEN``).

    python benchmarks/recipe_trial.py pierguard_unsharpened sharp2 pierguard sharp4 flat --recipes benchmarks/screens/sharpen.py --seeds 10 --first-seed 40 --seconds 3

``sharpK`` is ``pierguard`` whose region sampler weighs a voxel by the network's
probability to the power ``K`` (``pierguard`` itself is power 3,
``pierguard_unsharpened`` power 1, the paper's weights); ``flat`` weighs every voxel of
the region alike (power 0). Applying the power to the volume in float32 instead gives
the same weights up to rounding. A screen chooses what a suite run then measures
(``benchmarks/RESULTS.md``); its own figures are not kept.
"""

from __future__ import annotations

import dataclasses

from pierguard.planners.registry import PLANNERS, _local_region


def _recipe(power: float):
    """``pierguard``'s sampler with its region's weights to the power ``power``."""
    return lambda problem, heuristic: _local_region(problem, heuristic, power)


RECIPES = [dataclasses.replace(PLANNERS["pierguard"], name=name, sampler=_recipe(power))
           for name, power in (("sharp2", 2.0), ("sharp4", 4.0), ("flat", 0.0))]
