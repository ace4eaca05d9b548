"""Choosing passes and viewpoints that together see a requested share of the surface at little cost: greedy
weighted partial set cover.

Greedy picks, while the covered share is below the request, the candidate with the most
surface elements not yet seen per unit of its cost (ties to the lower index). For
covering all elements it costs at most ``H(d) <= ln d + 1`` times the optimum, ``d`` the
most elements one candidate sees (Chvatal 1979); the same bound holds for covering a
share of them (Slavik 1997).
"""

from __future__ import annotations

import numpy as np

from pierguard.errors import PierGuardError


def harmonic_bound(largest: int) -> float:
    """``H(d) = 1 + 1/2 + ... + 1/d``, greedy's approximation ratio."""
    return float(np.sum(1.0 / np.arange(1, max(int(largest), 1) + 1)))


def greedy_cover(sets: list[np.ndarray], universe: int, share: float) -> list[int]:
    """Indices of the sets (arrays of element indices below ``universe``) chosen to cover ``share`` of the covered
    union, each set costing the same (:func:`weighted_cover`).

    Raises
    ------
    PierGuardError
        For a share outside (0, 1] or when the sets cover nothing.
    """
    return weighted_cover(sets, np.ones(len(sets)), universe, share)


def weighted_cover(sets: list[np.ndarray], costs: np.ndarray, universe: int, share: float) -> list[int]:
    """Indices of sets chosen to cover ``share`` of the covered union at a low total ``costs`` (n,) > 0.

    Greedy by gain per cost: each step takes the set with the most not-yet-covered elements per unit of cost (ties
    to the lower index); stale gains are upper bounds, so they are recounted lazily. For covering all elements it
    costs at most ``H(d)`` times the optimum (Chvatal 1979), ``d`` the largest set.

    Raises
    ------
    PierGuardError
        For a share outside (0, 1], a cost that is not positive, or sets that cover nothing.
    """
    if not (np.isfinite(share) and 0 < share <= 1):
        raise PierGuardError(f"--coverage must lie in (0, 1], got {share:g}")
    costs = np.asarray(costs, dtype=np.float64)
    if len(costs) != len(sets) or not np.all(costs > 0):
        raise PierGuardError("every candidate needs a positive cost")
    coverable = np.zeros(universe, dtype=bool)
    for s in sets:
        coverable[s] = True
    total = int(np.count_nonzero(coverable))
    if total == 0:
        raise PierGuardError("no pass or viewpoint sees any target surface")
    need = int(np.ceil(share * total - 1e-9))
    covered = np.zeros(universe, dtype=bool)
    gains = np.array([len(s) for s in sets], dtype=np.float64)
    chosen: list[int] = []
    count = 0
    while count < need:
        ratio = gains / costs
        best, best_ratio, best_gain = -1, 0.0, 0
        for i in np.argsort(-ratio, kind="stable"):
            if ratio[i] <= best_ratio:
                break
            gains[i] = float(np.count_nonzero(~covered[sets[i]]))
            ratio[i] = gains[i] / costs[i]
            if ratio[i] > best_ratio or (ratio[i] == best_ratio and i < best):
                best, best_ratio, best_gain = int(i), float(ratio[i]), int(gains[i])
        if best < 0:
            break
        chosen.append(best)
        covered[sets[best]] = True
        count += best_gain
        gains[best] = 0.0
    return chosen
