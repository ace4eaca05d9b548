"""Every sampler and combinator under one name (:mod:`pierguard.sampling.base` holds the contract,
:mod:`~pierguard.sampling.leaves` the leaf samplers, :mod:`~pierguard.sampling.combinators` the combinators)."""

from pierguard.sampling.base import Sampler
from pierguard.sampling.combinators import DeferredSampler, HandoverSampler, MixtureSampler
from pierguard.sampling.leaves import CylinderSampler, GuildSampler, InformedSampler, RegionSampler, UniformSampler

__all__ = ["CylinderSampler", "DeferredSampler", "GuildSampler", "HandoverSampler", "InformedSampler",
           "MixtureSampler", "RegionSampler", "Sampler", "UniformSampler"]
