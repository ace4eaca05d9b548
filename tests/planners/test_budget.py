"""Budgets mean what they say, trees grow as needed and stop at the memory cap."""

import numpy as np
import pytest

from pierguard.planners import strategies
from pierguard.planners.api import plan
from pierguard.planners.result import DEFAULT_MAX_ITERATIONS, Budget
from pierguard.problems.problem import Problem
from pierguard.world.grid import OccupancyGrid


def wall_problem():
    occ = np.zeros((12, 10, 10), bool)
    occ[6, :, :6] = True  # the way over it runs between its top's clearance and the surface's
    return Problem(OccupancyGrid(occ, 1.0), (2.5, 4.5, 2.5), (10.5, 4.5, 2.5), 0.4)


def test_the_default_budget_is_shared_and_a_time_limit_lifts_the_iteration_cap():
    assert Budget().max_iterations == DEFAULT_MAX_ITERATIONS == Budget.of().max_iterations
    assert Budget.of(max_time_s=2.0) == Budget(None, 2.0, None)
    assert Budget.of(target_cost=30.0) == Budget(DEFAULT_MAX_ITERATIONS, None, 30.0)
    assert Budget.of(10, 2.0) == Budget(10, 2.0, None)
    with pytest.raises(ValueError, match="target cost must be a positive number of metres, got -5"):
        Budget(target_cost=-5.0)


def test_trees_start_small_and_grow_for_huge_iteration_limits(monkeypatch):
    capacities = []
    real = strategies.Trees.empty

    def spy(capacity, shape, cell):
        capacities.append(capacity)
        return real(capacity, shape, cell)

    monkeypatch.setattr(strategies.Trees, "empty", staticmethod(spy))
    result = plan(wall_problem(), "rrt_star", budget=Budget(max_iterations=10**9, max_time_s=0.3), rng=0)
    assert capacities == [strategies.INITIAL_CAPACITY] and result.solved


def test_tree_growth_past_the_memory_cap_stops_the_run_with_the_best_path(monkeypatch):
    # doubling 32,768 slots needs 3 x 32,768 x 323 bytes = 31.8 MB
    monkeypatch.setenv("PIERGUARD_MAX_MEMORY_MB", "30")
    result = plan(wall_problem(), "rrt_star", budget=Budget(max_iterations=10**7), rng=0)
    assert result.solved and strategies.INITIAL_CAPACITY - 8 <= result.metrics.nodes <= strategies.INITIAL_CAPACITY
    assert "growing the trees past 32,768 nodes would need about 32 MB, over the 30 MB memory cap" in result.message


def test_bytes_per_node_is_what_the_trees_and_work_buffers_take():
    from pierguard.planners import core
    from pierguard.planners.tree import Trees

    cap = 1 << 12
    trees, work = Trees.empty(cap, (8, 8, 8), 2.0), core.Work.empty(cap)
    slots = [trees.pos, trees.parent, trees.first_child, trees.next_sibling, trees.next_in_cell, trees.cost, trees.alive]
    per_slot = (sum(a.nbytes for a in slots) + sum(a.nbytes for a in work)) / cap
    assert strategies.BYTES_PER_NODE == int(per_slot)


def test_the_run_columns_are_the_metrics_in_order():
    from dataclasses import fields

    from pierguard.planners.result import RUN_COLUMNS, Metrics

    assert RUN_COLUMNS == tuple(f.name for f in fields(Metrics) if f.name not in ("rewires", "sampler"))
