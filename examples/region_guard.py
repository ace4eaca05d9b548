"""A recipe of one's own: PierGuard whose region gives up its share once it is shown wrong.

This file shows how to extend PierGuard with a sampler and a recipe without touching
the package, and how to measure the recipe against the shipped ones:

    python benchmarks/recipe_trial.py pierguard region_guard pierguard_unguided --recipes examples/region_guard.py

A recipe file defines ``RECIPES``, a list of
:class:`~pierguard.planners.registry.PlannerSpec`; the trial plans them exactly as
``pierguard bench`` plans the registered ones.

The idea tested here. On the demo scan's first problem (held out from training) the
shipped region leads ``pierguard_no_handover`` into a class of paths 2.4 % above the optimum: its
best path lies wholly inside the region, while the optimal path runs 35 % outside it,
and ``pierguard_unguided`` finds that one. :class:`RegionGuard` draws from the region
recipe while the best solution lies inside the region, or while no solution outside it
beats every solution inside it; once one does, it draws from ``fallback`` (GuILD's
subsets around the solution, Scalise et al. 2023) until a solution inside the region
is the best again. ``benchmarks/RESULTS.md`` ("Other measurements") gives what it
measured: the guard did not pay, so the shipped recipe does not use it; it hands the
region's share over after a fixed count of samples instead
(:class:`~pierguard.sampling.HandoverSampler`). The guard here wraps the recipe without
that handover.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
from numba import njit

from pierguard.planners.registry import LOCAL, MU, PLANNERS
from pierguard.sampling import GuildSampler, InformedSampler, MixtureSampler, RegionSampler, Sampler

INSIDE = 0.75
"""Share of a path's length inside the region from which the path counts as inside it."""


@njit(nogil=True)  # not cached: a recipe file is run, not imported, and numba's cache needs an importable module
def share_inside(mask, path, n):
    """Share of the polyline ``path[:n]`` (voxel coordinates) whose points, four per voxel of length, lie in ``mask``.

    Parameters
    ----------
    mask : ndarray of bool, shape (nx, ny, nz)
    path : ndarray of float64, shape (>= n, 3)
    n : int

    Returns
    -------
    float
        In [0, 1]; 1 for a path of fewer than two vertices.
    """
    inside = 0
    total = 0
    for a in range(n - 1):
        d0, d1, d2 = path[a + 1, 0] - path[a, 0], path[a + 1, 1] - path[a, 1], path[a + 1, 2] - path[a, 2]
        steps = int(math.ceil(4.0 * math.sqrt(d0 * d0 + d1 * d1 + d2 * d2))) + 1
        for b in range(steps):
            f = b / steps
            i = min(max(int(path[a, 0] + f * d0), 0), mask.shape[0] - 1)
            j = min(max(int(path[a, 1] + f * d1), 0), mask.shape[1] - 1)
            k = min(max(int(path[a, 2] + f * d2), 0), mask.shape[2] - 1)
            total += 1
            inside += mask[i, j, k]
    return inside / total if total else 1.0


class RegionGuard(Sampler):
    """``guarded`` until a solution outside ``mask`` beats every solution inside it, then ``fallback``.

    Parameters
    ----------
    guarded, fallback : Sampler
        Bound to the same problem.
    mask : ndarray of bool, shape (nx, ny, nz)
        The heuristic region.
    inside : float
        Share of its length (:func:`share_inside`) from which a solution is inside the region.
    """

    name = "region_guard"

    def __init__(self, guarded: Sampler, fallback: Sampler, mask: np.ndarray, inside: float = INSIDE) -> None:
        super().__init__(guarded.problem)
        self.guarded, self.fallback = guarded, fallback
        self.mask, self.inside = np.ascontiguousarray(mask, dtype=np.bool_), float(inside)
        self.best_inside = math.inf
        self.trusted = True
        self._seen = math.inf

    @property
    def parts(self) -> tuple[Sampler, ...]:
        return (self.guarded, self.fallback)

    def _judge(self, best_cost: float, best_path: np.ndarray) -> Sampler:
        """The sampler to draw from for the solution of ``best_cost`` through ``best_path`` (m, 3)."""
        if math.isfinite(best_cost) and best_cost != self._seen:
            self._seen = best_cost
            if share_inside(self.mask, np.ascontiguousarray(best_path, dtype=np.float64), len(best_path)) >= self.inside:
                self.best_inside = min(self.best_inside, best_cost)
                self.trusted = True
            elif best_cost < self.best_inside < math.inf:
                self.trusted = False
        return self.guarded if self.trusted else self.fallback

    def fill(self, out, state, best_cost, best_path):
        self._judge(best_cost, best_path).fill(out, state, best_cost, best_path)

    def fill_informed(self, out, state, best_cost, best_path):
        self._judge(best_cost, best_path).fill_informed(out, state, best_cost, best_path)


def _guarded_region(problem, heuristic) -> Sampler:
    """``pierguard``'s sampler with its region and GuILD mixture behind a :class:`RegionGuard`."""
    region = MixtureSampler(RegionSampler(problem, heuristic), LOCAL, GuildSampler(problem))
    guarded = RegionGuard(region, GuildSampler(problem), np.asarray(heuristic) > 0)
    return InformedSampler(problem, MixtureSampler(guarded, MU))


RECIPES = [
    dataclasses.replace(PLANNERS["pierguard"], name="region_guard", sampler=_guarded_region,
                        description="pierguard whose region gives way to GuILD's subsets once a solution "
                                    "outside it beats every solution inside it"),
]
