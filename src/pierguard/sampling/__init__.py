"""Samplers behind one contract (uniform, informed, cylinder, GuILD beacons, heuristic region), their
combinators (mixture, informed intersection) and a deferred sampler for regions computed during a run."""

from pierguard.sampling.samplers import (
    CylinderSampler,
    DeferredSampler,
    GuildSampler,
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
    "InformedSampler",
    "MixtureSampler",
    "RegionSampler",
    "Sampler",
    "UniformSampler",
]
