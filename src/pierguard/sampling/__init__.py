"""Samplers behind one contract (uniform, informed, cylinder, GuILD beacons, heuristic region), their
combinators (mixture, handover, informed intersection), a deferred sampler for regions computed during a run,
and their registry (:data:`SAMPLERS`)."""

from pierguard.sampling.base import Sampler
from pierguard.sampling.combinators import DeferredSampler, HandoverSampler, MixtureSampler
from pierguard.sampling.leaves import CylinderSampler, GuildSampler, InformedSampler, RegionSampler, UniformSampler
from pierguard.sampling.registry import SAMPLERS, SamplerSpec

__all__ = [
    "SAMPLERS",
    "CylinderSampler",
    "DeferredSampler",
    "GuildSampler",
    "HandoverSampler",
    "InformedSampler",
    "MixtureSampler",
    "RegionSampler",
    "Sampler",
    "SamplerSpec",
    "UniformSampler",
]
