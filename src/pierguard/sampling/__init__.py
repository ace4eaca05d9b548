"""Samplers behind one contract (uniform, informed, cylinder, GuILD beacons, heuristic region) and their mixture."""

from pierguard.sampling.samplers import CylinderSampler, GuildSampler, InformedSampler, MixtureSampler, RegionSampler
from pierguard.sampling.samplers import Sampler, UniformSampler

__all__ = [
    "CylinderSampler",
    "GuildSampler",
    "InformedSampler",
    "MixtureSampler",
    "RegionSampler",
    "Sampler",
    "UniformSampler",
]
