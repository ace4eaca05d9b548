"""Samplers behind one contract (uniform, informed, cylinder, GuILD beacons, heuristic region), their
combinators (mixture, handover, informed intersection) and a deferred sampler for regions computed during a run."""

from pierguard.sampling.samplers import (
    CylinderSampler,
    DeferredSampler,
    GuildSampler,
    HandoverSampler,
    InformedSampler,
    MixtureSampler,
    RegionSampler,
    Sampler,
    UniformSampler,
)

__all__ = [
    "CylinderSampler",
    "DeferredSampler",
    "GuildSampler",
    "HandoverSampler",
    "InformedSampler",
    "MixtureSampler",
    "RegionSampler",
    "Sampler",
    "UniformSampler",
]
