"""Path reconstruction (RBI-RRT*'s shortcut of every new solution) rewires the trees along the shortened path;
tightening (two-point shortcuts) shortens a copy that is returned and leaves the search alone."""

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
        run = _Run(planner, problem, Budget(max_iterations=12000), seed_state(2))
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
        assert np.allclose(np.array(chain), run.work.path[: st["n_path"]], atol=1e-12)
        voxels = problem.grid.world_to_voxel(result.path)
        shown = run.work.shown[: st["n_shown"]]
        assert np.allclose(shown[1:-1], voxels[1:-1], atol=1e-9)  # the ends are the exact end points
        assert result.cost == pytest.approx(st["shown"], rel=1e-9) and st["shown"] <= st["best"]
        assert (st["shown"] < st["best"]) == bool(tighten)
        assert problem.checker.path_free(result.path)


def test_rrt_star_with_reconstruction_keeps_improving(hard_problems):
    """Branch and bound by the shortened cost used to kill the tree's own, longer path to the goal, after which
    one tree never improved again; now every seed improves after its first shortened solution."""
    problem = hard_problems[3]
    for seed in range(4):
        result = RRTStar(InformedSampler(problem), prune=True, reconstruct=True).solve(
            problem, Budget(max_iterations=12000), rng=seed)
        assert len(result.trace) >= 2 and result.trace[-1, 3] < result.trace[0, 3] * 0.97


@pytest.mark.parametrize("strategy", [RRTStar, BiRRTStar])
def test_tightening_changes_what_is_returned_never_the_search(strategy, hard_problems):
    """With and without tightening the trees are the same node for node and the first solution is the same; every
    later solution returned is at most the search's own: here strictly shorter exactly where the search found more
    than one solution (the first is returned as found)."""
    for problem in hard_problems:
        runs = {}
        for tighten in (0, 300):
            planner = strategy(InformedSampler(problem), prune=True, reconstruct=True, tighten=tighten)
            runs[tighten] = _Run(planner, problem, Budget(max_iterations=3000), seed_state(5))
            runs[tighten].result = runs[tighten].execute(5)
            assert problem.checker.path_free(runs[tighten].result.path)
        plain, tight = runs[0], runs[300]
        for field in ("pos", "parent", "cost", "alive", "count"):
            assert np.array_equal(getattr(plain.trees, field), getattr(tight.trees, field))
        assert plain.state[0]["best"] == tight.state[0]["best"] and plain.state[0]["checks"] <= tight.state[0]["checks"]
        assert tight.result.trace[0].tolist() == plain.result.trace[0].tolist()[:2] + [tight.result.trace[0, 2],
                                                                                        plain.result.trace[0, 3]]
        assert tight.result.metrics.initial_cost == plain.result.metrics.initial_cost
        assert np.all(np.diff(tight.result.trace[:, 3]) < 0)
        if len(plain.result.trace) == 1:
            assert tight.result.cost == plain.result.cost
        else:
            assert tight.result.cost < plain.result.cost - 1e-3
