"""Path reconstruction (RBI-RRT*'s shortcut of every new solution) rewires the trees along the shortened path;
tightening (two-point shortcuts) adds the tightened path to the trees."""

import numpy as np
import pytest

from pierguard.planners.result import Budget
from pierguard.planners.strategies import BiRRTStar, RRTStar, _Run
from pierguard.sampling.rng import seed_state
from pierguard.sampling.samplers import InformedSampler


def tree_costs_from_scratch(trees, t, resolution):
    """Every live node's cost-to-come recomputed by walking its parents (path length, metres)."""
    n = int(trees.count[t])
    costs = np.full(n, np.nan)
    for node in range(n):
        if not trees.alive[t, node]:
            continue
        total, a = 0.0, node
        while trees.parent[t, a] >= 0:
            b = trees.parent[t, a]
            total += resolution * np.linalg.norm(trees.pos[t, a] - trees.pos[t, b])
            a = b
        costs[node] = total
    return costs


@pytest.mark.parametrize("tighten", [0, 300])
@pytest.mark.parametrize("strategy", [RRTStar, BiRRTStar])
def test_the_trees_hold_the_shortened_solution(strategy, tighten, hard_problems):
    for problem in hard_problems[::3]:
        planner = strategy(InformedSampler(problem), prune=True, reconstruct=True, tighten=tighten)
        run = _Run(planner, problem, Budget(max_iterations=4000), seed_state(2))
        result = run.execute(2)
        assert result.solved and len(result.trace) >= 2
        trees, st, res = run.trees, run.state[0], problem.grid.resolution
        for t in range(1 + strategy.bidirectional):
            live = trees.alive[t, : trees.count[t]]
            assert np.allclose(trees.cost[t, : trees.count[t]][live], tree_costs_from_scratch(trees, t, res)[live],
                               rtol=0, atol=1e-9)
        if strategy.bidirectional:
            a, b = st["pair"]
            assert trees.alive[0, a] and trees.alive[1, b]
            own = trees.cost[0, a] + trees.cost[1, b] + res * np.linalg.norm(trees.pos[0, a] - trees.pos[1, b])
            chain = [trees.pos[0, a]]
            while trees.parent[0, a] >= 0:
                a = trees.parent[0, a]
                chain.insert(0, trees.pos[0, a])
            chain.append(trees.pos[1, b])
            while trees.parent[1, b] >= 0:
                b = trees.parent[1, b]
                chain.append(trees.pos[1, b])
        else:
            g = st["goal_node"]
            assert trees.alive[0, g]
            own = trees.cost[0, g]
            chain = [trees.pos[0, g]]
            while trees.parent[0, g] >= 0:
                g = trees.parent[0, g]
                chain.insert(0, trees.pos[0, g])
        assert own == pytest.approx(st["best"], rel=1e-12)
        voxels = problem.grid.world_to_voxel(result.path)
        assert np.allclose(np.array(chain)[1:-1], voxels[1:-1], atol=1e-9)  # the ends are the exact end points
        assert result.cost == pytest.approx(st["best"], rel=1e-9)
        assert problem.checker.path_free(result.path)


def test_rrt_star_with_reconstruction_keeps_improving(hard_problems):
    """Branch and bound by the shortened cost used to kill the tree's own, longer path to the goal, after which
    one tree never improved again; now every seed improves after its first shortened solution."""
    problem = hard_problems[3]
    for seed in range(4):
        result = RRTStar(InformedSampler(problem), prune=True, reconstruct=True).solve(
            problem, Budget(max_iterations=12000), rng=seed)
        assert len(result.trace) >= 3 and result.trace[-1, 3] < result.trace[0, 3] * 0.95


@pytest.mark.parametrize("strategy", [RRTStar, BiRRTStar])
def test_tightening_leaves_the_first_solution_and_shortens_the_later_ones(strategy, hard_problems):
    """The first solution is the strategy's own (same iteration, nodes and cost); after 3,000 iterations the final
    costs summed over the nine problems are lower with tightening."""
    finals = {0: [], 300: []}
    for problem in hard_problems:
        results = {}
        for tighten in (0, 300):
            planner = strategy(InformedSampler(problem), prune=True, reconstruct=True, tighten=tighten)
            results[tighten] = planner.solve(problem, Budget(max_iterations=3000), rng=5)
            assert problem.checker.path_free(results[tighten].path)
            finals[tighten].append(results[tighten].cost)
        plain, tight = results[0].trace, results[300].trace
        assert tight[0].tolist()[:2] == plain[0].tolist()[:2] and tight[0, 3] == plain[0, 3]
        assert results[300].metrics.initial_cost == results[0].metrics.initial_cost
    assert sum(finals[300]) < sum(finals[0])
