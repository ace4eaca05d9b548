"""The named planners of the paper's comparison, each a short recipe over one core.

Every recipe is a tree strategy (:class:`RRTStar` or :class:`BiRRTStar`) with a
sampler and, where the method calls for it, pruning, path reconstruction or a local
refinement. Region-based planners take a heuristic probability volume of the map's
shape (from the network, or any array the caller supplies).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from pierguard.planners.postprocess import dwa_refine
from pierguard.planners.strategies import BiRRTStar, CostModel, RRTStar, TreePlanner
from pierguard.problems.problem import Problem
from pierguard.registry import ChainedRegistry, Registry
from pierguard.sampling import (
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

MU = 0.1
"""Share of uniform samples in the region-based planners (PierGuard Alg. 2, l. 1).

The paper leaves ``mu`` open; 0.1 keeps nine samples in ten inside the heuristic
region and probabilistic completeness through the tenth. Neural RRT* uses the same
mixture so the two differ only in their tree strategy.
"""


@dataclass(frozen=True)
class PlannerSpec:
    """A named recipe: strategy, sampler factory, options, and what to cite."""

    name: str
    description: str
    citation: str
    strategy: type[TreePlanner]
    sampler: Callable[[Problem, np.ndarray | None], Sampler]
    prune: bool = True
    reconstruct: bool = False
    tighten: int = 0
    """Two-point shortcut trials on every solution after the first (:class:`~pierguard.planners.strategies.TreePlanner`)."""
    refine: Callable | None = None
    needs_heuristic: bool = False
    waiting: Callable[[Problem], Sampler] = UniformSampler
    """What a region-based recipe samples while its heuristic is still being computed."""
    heuristic_source: str = "model"
    """Where a region-based recipe's volume comes from unless one is given: ``model`` (the shipped network at the
    map's own resolution, tile by tile: :mod:`pierguard.heuristic.tiles`), ``whole-map`` (the shipped network on the
    whole map pooled to its cube, as in the paper) or ``corridor`` (the problem's dilated A* path, computed at run
    time: the oracle the network imitates)."""


def _region(problem: Problem, heuristic: np.ndarray | None) -> Sampler:
    return MixtureSampler(RegionSampler(problem, heuristic), MU)


LOCAL = 0.3
"""Share of GuILD local-subset samples among PierGuard's non-uniform samples (27 % of all).

``pierguard_global`` is the recipe without them; its ratio to ``pierguard`` in ``benchmarks/RESULTS.md`` is
what they are worth."""


TIGHTEN = 300
"""Two-point shortcut trials on a copy of each of PierGuard's solutions after the first
(:mod:`pierguard.planners.core`); ``pierguard_untightened`` is the recipe without it."""


HANDOVER = 5000
"""Samples PierGuard draws from its region (and the GuILD share beside it) before the region's share goes to
GuILD's local subsets for the rest of the run (:class:`~pierguard.sampling.samplers.HandoverSampler`).

A region that leads the trees into the wrong class of paths then holds them there only
so long; ``pierguard_no_handover`` is the recipe without it, and ``benchmarks/screens/handover.py``
holds the recipes of the screens that chose the count."""


SHARPEN = 3.0
"""Power of the network's probability by which PierGuard's region sampler weighs a voxel
(:class:`~pierguard.sampling.samplers.RegionSampler`; the paper samples in proportion to the probability, power 1).

Its samples then crowd where the network is most confident; ``pierguard_unsharpened`` is
the recipe with power 1, and ``benchmarks/screens/sharpen.py`` holds the recipes of the screens that chose 3."""


def _informed(problem: Problem, inner: Sampler) -> Sampler:
    """``inner`` with the uniform share :data:`MU`, all inside the informed set once a solution exists."""
    return InformedSampler(problem, MixtureSampler(inner, MU))


def _region_and_subsets(problem: Problem, heuristic: np.ndarray | None, power: float = SHARPEN) -> Sampler:
    """The region, its weights to the power ``power``, with GuILD's subsets beside it (:data:`LOCAL` of the samples)."""
    return MixtureSampler(RegionSampler(problem, heuristic, power), LOCAL, GuildSampler(problem))


def _informed_region(problem: Problem, heuristic: np.ndarray | None, power: float = 1.0) -> Sampler:
    return _informed(problem, RegionSampler(problem, heuristic, power))


def _local_region(problem: Problem, heuristic: np.ndarray | None, power: float = SHARPEN) -> Sampler:
    """:func:`_kept_region` whose region hands its share to GuILD's subsets after :data:`HANDOVER` samples."""
    return _informed(problem, HandoverSampler(_region_and_subsets(problem, heuristic, power), GuildSampler(problem),
                                              HANDOVER))


def _kept_region(problem: Problem, heuristic: np.ndarray | None) -> Sampler:
    """The sharpened region with GuILD's subsets beside it, the uniform share, all inside the informed set, for the
    whole run."""
    return _informed(problem, _region_and_subsets(problem, heuristic))


def _local(problem: Problem) -> Sampler:
    """:func:`_local_region` without its region: GuILD's local subsets take the region's share."""
    return _informed(problem, GuildSampler(problem))


PLANNERS: Registry[PlannerSpec] = Registry("planner", (
        PlannerSpec("rrt_star", "RRT*: uniform sampling, one tree, no pruning",
                    "Karaman & Frazzoli, IJRR 2011", RRTStar, lambda p, h: UniformSampler(p), prune=False),
        PlannerSpec("informed_rrt_star", "Informed RRT*: prolate-hyperspheroid sampling and pruning after the first solution",
                    "Gammell, Barfoot & Srinivasa, IEEE T-RO 2018", RRTStar, lambda p, h: InformedSampler(p)),
        PlannerSpec("guild_rrt_star", "GuILD RRT*: local informed subsets around beacons on the solution",
                    "Scalise, Li, Srinivasa & Seth, IROS 2023", RRTStar, lambda p, h: GuildSampler(p)),
        PlannerSpec("rrt_star_connect", "RRT*-Connect / B-RRT*: two trees, connection and branch and bound",
                    "Kuffner & LaValle, ICRA 2000; Jordan & Perez, 2013", BiRRTStar, lambda p, h: UniformSampler(p)),
        PlannerSpec("brrt_star_dwa", "BRRT*-DWA: B-RRT* whose path a dynamic-window local planner flies",
                    "Ayalew et al., 2024", BiRRTStar, lambda p, h: UniformSampler(p), refine=dwa_refine),
        PlannerSpec("cyl_irrt_star", "Cyl-iRRT*: sampling in a tube around the solution that shrinks with its cost",
                    "Yu et al., 2023", RRTStar, lambda p, h: CylinderSampler(p)),
        PlannerSpec("rbi_rrt_star", "RBI-RRT*: two trees, informed sampling and path reconstruction",
                    "Chen et al., 2024", BiRRTStar, lambda p, h: InformedSampler(p), reconstruct=True),
        PlannerSpec("neural_rrt_star", "Neural RRT*: one tree sampling the heuristic region (mu uniform)",
                    "Wang et al., IEEE T-ASE 2020; Wang et al., 2021", RRTStar, _region, prune=False, needs_heuristic=True,
                    heuristic_source="whole-map"),
        PlannerSpec("pierguard", "PierGuard: two trees sampling the heuristic region and GuILD local subsets around "
                    "the solution (mu uniform), all inside the informed set, the region sampled by the cube of its "
                    "probability and its share handed to the subsets after 5,000 samples, branch and bound, path "
                    "reconstruction, every later solution pulled tight",
                    "Wang et al., PierGuard; Gammell et al. 2018; Scalise et al. 2023; Chen et al. 2024; "
                    "Geraerts & Overmars 2007", BiRRTStar,
                    _local_region, reconstruct=True, tighten=TIGHTEN, needs_heuristic=True, waiting=_local),
))
"""The nine planners, in the column order of the paper's Table I.

``pierguard`` is the paper's Alg. 1-4 with four published devices added: once a
solution exists its samples (region and uniform share alike) are kept inside the
informed set (Gammell et al. 2018), a share of them comes from GuILD's local subsets
around the current solution (Scalise et al. 2023), every new solution is shortcut
(RBI-RRT*'s reconstruction), and a copy of every solution after the first is pulled
tight by two-point shortcuts (Geraerts & Overmars 2007) and returned when shorter, the
search itself unchanged. Its region sampler weighs a voxel by the network's probability
to the power :data:`SHARPEN`. While its region is being computed (a heuristic given as
a function), and again once the region has given :data:`HANDOVER` samples, GuILD's
subsets take the region's share. ``benchmarks/RESULTS.md`` measures the :data:`VARIANTS`,
each with devices switched off, on the benchmark problems.
"""

VARIANTS: Registry[PlannerSpec] = Registry("planner", (
        PlannerSpec("pierguard_paper", "PierGuard exactly as the paper's Alg. 1-4: two trees sampling the heuristic "
                    "region (mu uniform over the map), branch and bound", "Wang et al., PierGuard",
                    BiRRTStar, _region, needs_heuristic=True, heuristic_source="whole-map"),
        PlannerSpec("pierguard_informed", "pierguard_paper with samples kept inside the informed set",
                    "Wang et al., PierGuard; Gammell et al. 2018", BiRRTStar, _informed_region, needs_heuristic=True,
                    waiting=InformedSampler, heuristic_source="whole-map"),
        PlannerSpec("pierguard_reconstruct", "pierguard_paper with path reconstruction",
                    "Wang et al., PierGuard; Chen et al. 2024", BiRRTStar, _region, reconstruct=True,
                    needs_heuristic=True, heuristic_source="whole-map"),
        PlannerSpec("pierguard_global", "pierguard without GuILD local subsets (so its region keeps its share): "
                    "the region (by the cube of its probability) and the uniform share inside the informed set, path "
                    "reconstruction, later solutions pulled tight",
                    "Wang et al., PierGuard; Gammell et al. 2018; Chen et al. 2024; Geraerts & Overmars 2007",
                    BiRRTStar, lambda p, h: _informed_region(p, h, SHARPEN), reconstruct=True, tighten=TIGHTEN,
                    needs_heuristic=True, waiting=InformedSampler),
        PlannerSpec("pierguard_untightened", "pierguard without pulling its solutions tight", "Wang et al., PierGuard; "
                    "Gammell et al. 2018; Scalise et al. 2023; Chen et al. 2024", BiRRTStar, _local_region,
                    reconstruct=True, needs_heuristic=True, waiting=_local),
        PlannerSpec("pierguard_no_handover", "pierguard whose region keeps its share for the whole run",
                    "Wang et al., PierGuard; Gammell et al. 2018; Scalise et al. 2023; Chen et al. 2024; "
                    "Geraerts & Overmars 2007", BiRRTStar, _kept_region, reconstruct=True, tighten=TIGHTEN,
                    needs_heuristic=True, waiting=_local),
        PlannerSpec("pierguard_unsharpened", "pierguard whose region sampler weighs a voxel by the probability "
                    "itself (the paper's), not its cube", "Wang et al., PierGuard; Gammell et al. 2018; Scalise et al. "
                    "2023; Chen et al. 2024; Geraerts & Overmars 2007", BiRRTStar, lambda p, h: _local_region(p, h, 1.0),
                    reconstruct=True, tighten=TIGHTEN, needs_heuristic=True, waiting=_local),
        PlannerSpec("pierguard_corridor", "pierguard guided by the A* corridor computed at run time instead of the "
                    "network (in benchmarks; elsewhere any volume given)", "Wang et al., PierGuard", BiRRTStar,
                    _local_region, reconstruct=True, tighten=TIGHTEN, needs_heuristic=True, waiting=_local,
                    heuristic_source="corridor"),
        PlannerSpec("pierguard_unguided", "pierguard without a region: GuILD local subsets take the region's share "
                    "throughout (what pierguard samples while its region is computed and after its handover)", "Gammell et al. 2018; "
                    "Scalise et al. 2023; Chen et al. 2024; Geraerts & Overmars 2007", BiRRTStar,
                    lambda p, h: _local(p), reconstruct=True, tighten=TIGHTEN),
))
"""Named recipes outside Table I: PierGuard with each of its devices switched off, guided by the A* corridor
instead of the network, or with no region at all."""

ALL_PLANNERS: Registry[PlannerSpec] = ChainedRegistry("planner", PLANNERS, VARIANTS)
"""Every named recipe: the nine of Table I, then the variants (a new recipe registered here joins the variants)."""

MODEL_FREE = "pierguard_unguided"
"""The recipe to plan with when no heuristic model is wanted or usable (the default of
:func:`pierguard.planners.api.plan` and ``pierguard plan``).

Until its first solution it draws RRT*-Connect's samples, so it solves exactly where
RRT*-Connect does, with the same first path; after that GuILD's subsets inside the
informed set, path reconstruction and tightening bring it far closer to the optimum within the same
budget (``benchmarks/default_planner.py``, ``benchmarks/RESULTS.md``)."""


def resolve(planner: str | PlannerSpec) -> PlannerSpec:
    """The spec of a registered name, or ``planner`` itself when it already is one."""
    if isinstance(planner, PlannerSpec):
        return planner
    return ALL_PLANNERS.get(planner)


def build(planner: str | PlannerSpec, problem: Problem, heuristic: np.ndarray | Callable[[], np.ndarray] | None = None,
          *, step: float | None = None, k_nearest: bool = False, cost: CostModel = CostModel(),
          switch_after: int | None = None) -> TreePlanner:
    """The planner (a registered name or a custom :class:`PlannerSpec`) set up for ``problem``.

    ``heuristic`` is the probability volume (nx, ny, nz), or a function returning it:
    that function then runs on a worker thread while the trees grow, the recipe
    samples ``spec.waiting`` meanwhile (:class:`~pierguard.sampling.samplers.DeferredSampler`,
    whose ``switch_after`` makes the switch fixed by the seed).

    Raises
    ------
    pierguard.registry.UnknownNameError
        For an unknown name (a ``PierGuardError`` and a ``KeyError``).
    ValueError
        When a region-based planner gets no heuristic, or a bad one.
    """
    spec = resolve(planner)
    name = spec.name
    if spec.needs_heuristic and heuristic is None:
        raise ValueError(f"planner {name} samples a heuristic region and needs one")
    if spec.needs_heuristic and callable(heuristic):
        compute = heuristic
        sampler = DeferredSampler(problem, lambda: spec.sampler(problem, compute()), spec.waiting(problem),
                                  switch_after=switch_after)
    else:
        sampler = spec.sampler(problem, heuristic)
    return spec.strategy(sampler, step=step, prune=spec.prune, reconstruct=spec.reconstruct, tighten=spec.tighten,
                         k_nearest=k_nearest, cost=cost, name=name)
