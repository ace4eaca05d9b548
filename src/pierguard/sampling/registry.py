"""The sampler registry: one entry per sampler class, with an example instance and its kernels' warm-up.

``make(problem)`` builds the sampler with its defaults (a combinator over uniform
samplers, a region over the whole map), so tests and listings can run every entry;
``warm()`` calls the compiled kernels its fills use once on tiny arrays, so
:meth:`Sampler.warm_up <pierguard.sampling.base.Sampler.warm_up>` compiles (or loads)
them before a run's clock starts.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from pierguard.problems.problem import Problem
from pierguard.registry import Registry
from pierguard.sampling import kernels
from pierguard.sampling.base import Sampler
from pierguard.sampling.combinators import DeferredSampler, HandoverSampler, MixtureSampler
from pierguard.sampling.leaves import CylinderSampler, GuildSampler, InformedSampler, RegionSampler, UniformSampler
from pierguard.sampling.rng import seed_state


@dataclass(frozen=True)
class SamplerSpec:
    """A sampler class by name: what it draws, what to cite, an example instance and its kernels' warm-up."""

    name: str
    description: str
    citation: str
    sampler: type[Sampler]
    make: Callable[[Problem], Sampler]
    """``make(problem)``: the sampler with its defaults."""
    warm: Callable[[], None]
    """Calls the kernels the sampler's fills use once on tiny arrays."""


def _tiny() -> tuple:
    """A generator state, a unit box, one-sample buffer, two foci and a three-vertex path."""
    lo, hi = np.zeros(3), np.ones(3)
    f1, f2 = np.zeros(3), np.full(3, 0.5)
    return seed_state(0), lo, hi, np.zeros((1, 3)), f1, f2, np.stack([f1, f2, hi])


def _warm_uniform() -> None:
    state, lo, hi, out, f1, f2, _ = _tiny()
    kernels.fill_uniform(out, state, lo, hi)
    kernels.fill_spheroid(out, state, f1, f2, 1.0, lo, hi)


def _warm_informed() -> None:
    state, lo, hi, out, f1, f2, _ = _tiny()
    kernels.keep_informed(out, f1, f2, 1.0, out, 0)
    kernels.fill_spheroid(out, state, f1, f2, 1.0, lo, hi)


def _warm_cylinder() -> None:
    state, lo, hi, out, _, _, path = _tiny()
    kernels.fill_tube(out, state, path, 3, 1.0, lo, hi)


def _warm_guild() -> None:
    state, lo, hi, out, f1, _, path = _tiny()
    kernels.fill_beacons(out, state, f1, hi, 3.0, path, 3, lo, hi)


def _warm_region() -> None:
    state, _, _, out, f1, f2, _ = _tiny()
    kernels.fill_region(out, state, np.ones(1), kernels.guide_table(np.ones(1)), np.zeros((1, 3), np.int64))
    kernels.cull_near_spheroid(np.zeros((1, 3), np.int64), np.ones(1), f1, f2, 1.0)
    kernels.keep_informed(out, f1, f2, 1.0, out, 0)


def _warm_mixture() -> None:
    state, _, _, out, _, _, _ = _tiny()
    pick = np.zeros(1, np.bool_)
    kernels.choose(state, 0.5, pick)
    kernels.scatter(out, pick, out, out)


def _nothing() -> None:
    """A sampler that draws only through its parts has no kernel of its own."""


def _deferred(problem: Problem) -> Sampler:
    return DeferredSampler(problem, lambda: RegionSampler(problem, np.ones(problem.grid.shape)),
                           UniformSampler(problem), start_after=0, switch_after=0)


SAMPLERS: Registry[SamplerSpec] = Registry("sampler", (
    SamplerSpec("uniform", "uniform over the map's box; its informed intersection drawn directly",
                "Karaman & Frazzoli, IJRR 2011", UniformSampler, UniformSampler, _warm_uniform),
    SamplerSpec("informed", "inside the informed set (prolate spheroid) of the current solution",
                "Gammell, Barfoot & Srinivasa, IEEE T-RO 2018", InformedSampler, InformedSampler, _warm_informed),
    SamplerSpec("cylinder", "a tube around the current solution that shrinks with its cost",
                "Yu et al., 2023", CylinderSampler, CylinderSampler, _warm_cylinder),
    SamplerSpec("guild", "local informed subsets around a beacon on the current solution",
                "Scalise, Li, Srinivasa & Seth, IROS 2023", GuildSampler, GuildSampler, _warm_guild),
    SamplerSpec("region", "a voxel in proportion to a probability volume (to a power), then uniform inside it",
                "Wang et al., PierGuard (Alg. 2)", RegionSampler,
                lambda p: RegionSampler(p, np.ones(p.grid.shape)), _warm_region),
    SamplerSpec("mixture", "another sampler (uniform by default) with probability mu, else the inner one",
                "Wang et al., PierGuard (Alg. 2)", MixtureSampler,
                lambda p: MixtureSampler(GuildSampler(p), 0.3), _warm_mixture),
    SamplerSpec("handover", "one sampler for a number of samples, then another", "Wang et al., PierGuard",
                HandoverSampler, lambda p: HandoverSampler(UniformSampler(p), GuildSampler(p), 2), _nothing),
    SamplerSpec("deferred", "a waiting sampler until one built on a worker thread is ready", "Wang et al., PierGuard",
                DeferredSampler, _deferred, _nothing),
))
"""Every sampler class of :mod:`pierguard.sampling`, leaves first, then the combinators."""
