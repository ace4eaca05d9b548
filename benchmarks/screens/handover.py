"""The recipes of the screens that chose PierGuard's handover (``pierguard.planners.registry.HANDOVER``).

    python benchmarks/recipe_trial.py pierguard hand3000 hand10000 guild_rrt_star --recipes benchmarks/screens/handover.py --seeds 10 --first-seed 20 --seconds 3

``handK`` is ``pierguard`` whose region hands its share to GuILD's local subsets after
``K`` samples; ``localS`` is ``pierguard_no_handover`` with ``S`` % of GuILD's subsets
beside the region instead of 30 %; ``partS`` is ``pierguard`` whose handover after 5,000
samples gives GuILD's subsets ``S`` % of the non-uniform samples instead of all of them. A screen
chooses what a suite run then measures (``benchmarks/RESULTS.md``); its own figures are not kept.
"""

from __future__ import annotations

import dataclasses

from pierguard.planners.registry import LOCAL, MU, PLANNERS
from pierguard.sampling import GuildSampler, HandoverSampler, InformedSampler, MixtureSampler, RegionSampler


def _recipe(local: float, after: int | None, later: float = 1.0):
    """PierGuard's sampler with ``local`` of GuILD's subsets beside the region, and ``later`` of them after ``after``
    samples (never when None)."""
    def sampler(problem, heuristic):
        region = MixtureSampler(RegionSampler(problem, heuristic), local, GuildSampler(problem))
        if after is not None:
            then = GuildSampler(problem) if later == 1.0 else MixtureSampler(RegionSampler(problem, heuristic), later,
                                                                              GuildSampler(problem))
            region = HandoverSampler(region, then, after)
        return InformedSampler(problem, MixtureSampler(region, MU))
    return sampler


RECIPES = [
    *(dataclasses.replace(PLANNERS["pierguard"], name=f"hand{k}", sampler=_recipe(LOCAL, k)) for k in (3000, 10000)),
    *(dataclasses.replace(PLANNERS["pierguard"], name=f"local{round(100 * s)}", sampler=_recipe(s, None))
      for s in (0.15, 0.5, 0.7)),
    *(dataclasses.replace(PLANNERS["pierguard"], name=f"part{round(100 * s)}", sampler=_recipe(LOCAL, 5000, s))
      for s in (0.7, 0.9)),
]
