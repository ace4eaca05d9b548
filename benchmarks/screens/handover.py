"""The recipes of the screens that chose PierGuard's handover (``pierguard.planners.registry.HANDOVER``).

    python benchmarks/recipe_trial.py pierguard hand3000 hand10000 guild_rrt_star --recipes benchmarks/screens/handover.py --seeds 10 --first-seed 20 --seconds 3

``handK`` is ``pierguard`` whose region hands its share to GuILD's local subsets after
``K`` samples; ``localS`` is ``pierguard_no_handover`` with ``S`` % of GuILD's subsets
beside the region instead of 30 %. ``benchmarks/RESULTS.md`` ("Other measurements")
gives the commands run and what they measured.
"""

from __future__ import annotations

import dataclasses

from pierguard.planners.registry import LOCAL, MU, PLANNERS
from pierguard.sampling import GuildSampler, HandoverSampler, InformedSampler, MixtureSampler, RegionSampler


def _recipe(local: float, after: int | None):
    """PierGuard's sampler with ``local`` of GuILD's subsets beside the region, handed over after ``after`` samples
    (never when None)."""
    def sampler(problem, heuristic):
        region = MixtureSampler(RegionSampler(problem, heuristic), local, GuildSampler(problem))
        if after is not None:
            region = HandoverSampler(region, GuildSampler(problem), after)
        return InformedSampler(problem, MixtureSampler(region, MU))
    return sampler


RECIPES = [
    *(dataclasses.replace(PLANNERS["pierguard"], name=f"hand{k}", sampler=_recipe(LOCAL, k)) for k in (3000, 10000)),
    *(dataclasses.replace(PLANNERS["pierguard"], name=f"local{round(100 * s)}", sampler=_recipe(s, None))
      for s in (0.15, 0.5, 0.7)),
]
