"""Greedy set cover against exhaustive search on small instances."""

import itertools

import numpy as np
import pytest

from pierguard.errors import PierGuardError
from pierguard.inspection.cover import greedy_cover, harmonic_bound, weighted_cover


def smallest_cover(sets, universe, share):
    covered_union = np.unique(np.concatenate(sets))
    need = int(np.ceil(share * len(covered_union) - 1e-9))
    for size in range(1, len(sets) + 1):
        for combo in itertools.combinations(range(len(sets)), size):
            if len(np.unique(np.concatenate([sets[i] for i in combo]))) >= need:
                return size
    raise AssertionError


@pytest.mark.parametrize("share", [1.0, 0.9])
def test_greedy_reaches_the_share_within_its_bound_of_the_optimum(share):
    rng = np.random.default_rng(0)
    worse = 0
    for _ in range(60):
        universe = int(rng.integers(8, 20))
        sets = [np.unique(rng.integers(0, universe, int(rng.integers(1, 7)))) for _ in range(int(rng.integers(4, 10)))]
        chosen = greedy_cover(sets, universe, share)
        union = np.unique(np.concatenate(sets))
        covered = np.unique(np.concatenate([sets[i] for i in chosen]))
        assert len(covered) >= np.ceil(share * len(union) - 1e-9)
        assert len(set(chosen)) == len(chosen)
        best = smallest_cover(sets, universe, share)
        assert best <= len(chosen) <= harmonic_bound(max(len(s) for s in sets)) * best
        worse += len(chosen) > best
    assert worse > 0  # the instances are hard enough to tell greedy from optimal


def test_greedy_order_on_a_hand_solved_instance():
    sets = [np.array([0, 1, 2, 3, 4, 5]), np.array([0, 1, 2, 6, 7, 8]), np.array([3, 4, 5, 9, 10]),
            np.array([6, 7, 8, 11, 12])]
    # Sets 0 and 1 tie at 6 (the lower index wins); then set 3 adds 5 new, set 2 the last 2.
    assert greedy_cover(sets, 13, 1.0) == [0, 3, 2]
    assert smallest_cover(sets, 13, 1.0) == 3
    # 9 of 13 suffice at 0.69: sets 0 and 3 reach 11.
    assert greedy_cover(sets, 13, 0.69) == [0, 3]


def test_bad_shares_and_empty_sets_are_refused():
    with pytest.raises(PierGuardError, match=r"\(0, 1\]"):
        greedy_cover([np.array([0])], 1, 1.5)
    with pytest.raises(PierGuardError, match="sees any"):
        greedy_cover([np.array([], dtype=int)], 3, 0.5)


def cheapest_cover(sets, costs, share):
    """The least total cost of sets covering ``share`` of their union, by exhaustive search."""
    union = np.unique(np.concatenate(sets))
    need = int(np.ceil(share * len(union) - 1e-9))
    best = np.inf
    for size in range(1, len(sets) + 1):
        for combo in itertools.combinations(range(len(sets)), size):
            if len(np.unique(np.concatenate([sets[i] for i in combo]))) >= need:
                best = min(best, float(sum(costs[i] for i in combo)))
    return best


def test_weighted_cover_picks_by_gain_per_cost_on_a_hand_case():
    sets = [np.array([0, 1, 2, 3]), np.array([0, 1]), np.array([2, 3]), np.array([4])]
    # The big set costs 10 (0.4 an element); the two halves 1 each (2 an element) go first, then the single one.
    assert weighted_cover(sets, np.array([10.0, 1.0, 1.0, 1.0]), 5, 1.0) == [1, 2, 3]
    assert weighted_cover(sets, np.array([1.0, 1.0, 1.0, 1.0]), 5, 1.0) == [0, 3]
    with pytest.raises(PierGuardError, match="positive cost"):
        weighted_cover(sets, np.array([1.0, 0.0, 1.0, 1.0]), 5, 1.0)


@pytest.mark.parametrize("share", [1.0, 0.8])
def test_weighted_cover_reaches_the_share_within_its_bound_of_the_cheapest(share):
    rng = np.random.default_rng(1)
    for _ in range(40):
        universe = int(rng.integers(6, 14))
        sets = [np.unique(rng.integers(0, universe, int(rng.integers(1, 6)))) for _ in range(int(rng.integers(3, 8)))]
        costs = rng.uniform(0.5, 3.0, len(sets))
        chosen = weighted_cover(sets, costs, universe, share)
        union = np.unique(np.concatenate(sets))
        assert len(np.unique(np.concatenate([sets[i] for i in chosen]))) >= np.ceil(share * len(union) - 1e-9)
        best = cheapest_cover(sets, costs, share)
        largest = max(len(s) for s in sets)
        assert best - 1e-9 <= costs[chosen].sum() <= harmonic_bound(largest) * best + 1e-9
