"""One harness for every registered planner (OMPL's style of planner tests)."""

import numpy as np
import pytest

from pierguard.collision.safemap import SafeMap
from pierguard.planners.api import plan
from pierguard.planners.registry import ALL_PLANNERS, MODEL_FREE
from pierguard.planners.result import Budget, Status
from pierguard.problems.generate import sample_problems
from pierguard.problems.problem import Problem
from pierguard.world import scenes
from pierguard.world.grid import OccupancyGrid


def independently_free(problem, path):
    """Re-check with a fresh checker and with dense sampling on a fresh inflation."""
    fresh = SafeMap(problem.grid, problem.clearance)
    if not fresh.path_free(path):
        return False
    blocked = problem.grid.inflate(problem.clearance).occupancy
    t = np.linspace(0.0, 1.0, 400)[:, None]
    for a, b in zip(path[:-1], path[1:]):
        idx = problem.grid.world_to_index(a + t * (b - a))
        idx = np.minimum(idx, np.array(problem.grid.shape) - 1)
        if blocked[tuple(idx.T)].any():
            return False
    return True


@pytest.mark.parametrize("name", list(ALL_PLANNERS))
def test_planner_solves_hard_problems_with_free_paths(name, hard_problems, region):
    solved = 0
    for problem in hard_problems:
        heuristic = region(name, problem)
        result = plan(problem, name, budget=Budget(max_iterations=4000), rng=3, heuristic=heuristic)
        assert result.planner == name
        if not result.solved:
            assert result.path.shape == (0, 3) and result.cost == np.inf
            continue
        solved += 1
        assert np.array_equal(result.path[0], problem.start) and np.array_equal(result.path[-1], problem.goal)
        assert independently_free(problem, result.path)
        assert result.cost >= problem.straight_line_distance - 1e-9
        m = result.metrics
        assert 1 <= m.initial_iteration <= m.iterations <= 4000
        assert 1 <= m.initial_nodes <= m.nodes
        assert m.initial_cost == result.trace[0, 3] and m.initial_time_s <= m.time_s
        assert np.all(np.diff(result.trace[:, 3]) < 0)
        if ALL_PLANNERS[name].refine is None:
            assert result.cost == pytest.approx(result.trace[-1, 3], rel=1e-9)
    assert solved >= 8


@pytest.mark.parametrize("name", list(ALL_PLANNERS))
def test_same_seed_same_result(name, hard_problems, region):
    problem = hard_problems[4]
    heuristic = region(name, problem)
    a = plan(problem, name, budget=Budget(max_iterations=1500), rng=11, heuristic=heuristic)
    b = plan(problem, name, budget=Budget(max_iterations=1500), rng=11, heuristic=heuristic)
    assert np.array_equal(a.path, b.path) and a.cost == b.cost
    assert a.metrics.nodes == b.metrics.nodes and a.metrics.collision_checks == b.metrics.collision_checks
    assert np.array_equal(a.trace[:, [0, 1, 3]], b.trace[:, [0, 1, 3]])


def random_problems():
    """More than 1,000 (problem, planner) pairs across the map families, easy and hard."""
    grids = [
        (scenes.map1(5, shape=(24, 24, 12)), 0.5),
        (scenes.map2(5, shape=(24, 24, 12)), 0.5),
        (scenes.random_map(5, size=16, density=0.1), 0.0),
        (scenes.random_map(6, size=16, density=0.3), 0.0),
    ]
    problems = [p for g, c in grids for p in sample_problems(g, 28, rng=2, min_separation=0.3, clearance=c)]
    return [(p, name) for p in problems for name in ALL_PLANNERS]


def test_property_no_colliding_path_and_monotone_traces(region):
    cases = random_problems()
    assert len(cases) >= 1000
    solved = 0
    for index, (problem, name) in enumerate(cases):
        heuristic = region(name, problem)
        result = plan(problem, name, budget=Budget(max_iterations=600), rng=index, heuristic=heuristic)
        if result.solved:
            solved += 1
            assert problem.checker.path_free(result.path)
            assert result.cost >= problem.straight_line_distance - 1e-9
            assert np.all(np.diff(result.trace[:, 3]) < 0)
        else:
            assert result.status is Status.NO_SOLUTION
    assert solved >= 0.8 * len(cases)


def window_optimum(problem):
    """Shortest continuous path through the wall's window: a convex problem in (y1, z1, y2, z2)."""
    from scipy.optimize import minimize

    s, g = problem.start, problem.goal

    def length(v):
        a, b = np.array([15.0, v[0], v[1]]), np.array([16.0, v[2], v[3]])
        return np.linalg.norm(a - s) + np.linalg.norm(b - a) + np.linalg.norm(g - b)

    best = minimize(length, x0=np.full(4, 10.0), bounds=[(8.0, 12.0)] * 4, method="L-BFGS-B", options={"ftol": 1e-14})
    return float(best.fun)


@pytest.mark.parametrize("name, budgets, within", [("rrt_star", (1000, 10_000, 100_000), 0.03), ("pierguard", (500, 4000, 30_000), 0.02)])
def test_costs_approach_the_known_optimum(name, budgets, within, window, region):
    optimum = window_optimum(window)
    assert optimum > window.straight_line_distance * 1.1
    heuristic = region(name, window)
    medians = []
    for budget in budgets:
        costs = [plan(window, name, budget=Budget(max_iterations=budget), rng=s, heuristic=heuristic).cost for s in range(3)]
        assert min(costs) >= optimum - 1e-9
        medians.append(float(np.median(costs)))
    assert medians[0] >= medians[1] >= medians[2]
    assert medians[2] <= (1 + within) * optimum


@pytest.mark.parametrize("name", list(ALL_PLANNERS))
def test_bad_input_gives_a_status_not_an_exception(name, window, region):
    heuristic = region(name, window)
    budget = Budget(max_iterations=200)
    inside = plan(window.with_endpoints((15.5, 1.5, 1.5), window.goal), name, budget=budget, rng=0, heuristic=heuristic)
    assert inside.status is Status.INVALID_START and "inside an obstacle" in inside.message
    outside = plan(window.with_endpoints(window.start, (40.0, 1.0, 1.0)), name, budget=budget, rng=0, heuristic=heuristic)
    assert outside.status is Status.INVALID_GOAL and "outside the map" in outside.message
    nan = plan(window.with_endpoints((np.nan, 1.0, 1.0), window.goal), name, budget=budget, rng=0, heuristic=heuristic)
    assert nan.status is Status.INVALID_START


@pytest.mark.parametrize("name", list(ALL_PLANNERS))
def test_unreachable_goal_ends_at_the_budget(name):
    occ = np.zeros((20, 10, 10), bool)
    occ[10, :, :] = True
    problem = Problem(OccupancyGrid(occ), (2.5, 5.5, 5.5), (17.5, 5.5, 5.5), clearance=0.0)
    heuristic = np.ones(occ.shape) if ALL_PLANNERS[name].needs_heuristic else None
    result = plan(problem, name, budget=Budget(max_iterations=3000, max_time_s=20.0), rng=0, heuristic=heuristic)
    assert result.status is Status.NO_SOLUTION and result.metrics.iterations == 3000
    assert result.metrics.initial_iteration is None and "no solution" in result.message


def _fake_clock(monkeypatch, tick: float) -> list[int]:
    """Make the planners' clock advance ``tick`` seconds per reading, so time budgets are deterministic;
    returns a one-item list counting the readings."""
    from pierguard.planners import strategies

    readings = [0]

    def perf_counter():
        readings[0] += 1
        return tick * readings[0]

    monkeypatch.setattr(strategies.time, "perf_counter", perf_counter)
    return readings


def test_time_budget_stops_the_run(window, monkeypatch):
    from pierguard.planners import strategies

    readings = _fake_clock(monkeypatch, 0.001)
    fills: list[int] = []
    refill = strategies._Run._refill
    monkeypatch.setattr(strategies._Run, "_refill", lambda run, n: fills.append(n) or refill(run, n))
    runs, counted = [], []
    for _ in range(2):
        fills.clear()
        readings[0] = 0
        runs.append(plan(window, "rrt_star", budget=Budget(max_iterations=None, max_time_s=0.3), rng=0))
        counted.append((list(fills), readings[0]))
    first, (first_fills, _) = runs[0].metrics, counted[0]
    # the run stops at the first budget check after 0.3 s: it overruns by at most the few clock readings
    # between two checks (however many readings the loop makes, each advancing this clock by 1 ms)
    assert 0.3 < first.time_s <= 0.3 + 0.003
    assert runs[0].trace[-1, 2] <= first.time_s
    # a fill is 16 samples after an improvement and doubles up to 256; every sample but those
    # left when a solution improves is an iteration
    assert first_fills[0] == 16 and max(first_fills) == 256 and set(first_fills) <= {16, 32, 64, 128, 256}
    assert sum(first_fills) - 255 * len(runs[0].trace) <= first.iterations <= sum(first_fills)
    assert counted[1] == counted[0]
    assert first.iterations == runs[1].metrics.iterations and first.nodes == runs[1].metrics.nodes


def test_target_cost_marks_the_optimal_phase(window):
    optimum = window_optimum(window)
    result = plan(window, "rbi_rrt_star", budget=Budget(max_iterations=200_000, target_cost=1.01 * optimum), rng=0)
    m = result.metrics
    assert result.cost <= 1.01 * optimum and m.optimal_iteration == m.iterations
    assert m.optimal_nodes == m.nodes and m.initial_iteration <= m.optimal_iteration


@pytest.mark.parametrize("name", ["rrt_star", "rrt_star_connect", "rbi_rrt_star"])
def test_turning_cost_is_used_consistently(name, hard_problems):
    from pierguard.planners.strategies import CostModel

    model = CostModel(beta1=1.0, beta2=2.0)
    problem = hard_problems[1]
    result = plan(problem, name, budget=Budget(max_iterations=4000), rng=0, cost=model)
    assert result.solved
    assert result.cost == pytest.approx(model.path_cost(result.path), rel=1e-12)
    assert result.trace[-1, 3] == pytest.approx(result.cost, rel=1e-9)
    assert result.cost > CostModel().path_cost(result.path)


def test_kernels_are_compiled_before_the_clock_starts(window, monkeypatch):
    """Before the first clock reading the loop runs once without iterating and the sampler draws for both phases
    (no solution, a solution) on a copy of the generator, so neither compilation is timed nor the stream changed."""
    from pierguard.planners import strategies
    from pierguard.sampling.samplers import InformedSampler

    events = []
    loop, clock, fill = strategies._Run._loop, strategies.time.perf_counter, InformedSampler.fill
    monkeypatch.setattr(strategies._Run, "_loop", lambda run, n: events.append(("loop", n)) or loop(run, n))
    monkeypatch.setattr(strategies.time, "perf_counter", lambda: events.append(("clock",)) or clock())
    monkeypatch.setattr(InformedSampler, "fill", lambda self, out, state, c, path: events.append(("fill", np.isfinite(c)))
                        or fill(self, out, state, c, path))
    heuristic = np.ones(window.grid.shape)
    result = plan(window, "pierguard", budget=Budget(max_iterations=600), rng=0, heuristic=heuristic)
    assert events[:4] == [("fill", False), ("fill", True), ("loop", 0), ("clock",)]
    monkeypatch.setattr(strategies._Run, "_warm_up", lambda run: None)
    again = plan(window, "pierguard", budget=Budget(max_iterations=600), rng=0, heuristic=heuristic)
    assert np.array_equal(result.path, again.path)


def test_results_carry_both_trees_in_metres():
    problem = sample_problems(scenes.map1(2, shape=(24, 24, 12)), 1, rng=0)[0]
    one = plan(problem, "rrt_star", budget=Budget(max_iterations=300), rng=0)
    two = plan(problem, "rrt_star_connect", budget=Budget(max_iterations=300), rng=0)
    assert len(one.trees) == 1 and len(two.trees) == 2
    lo, hi = problem.grid.bounds
    for edges in one.trees + two.trees:
        assert edges.ndim == 3 and edges.shape[1:] == (2, 3) and len(edges) > 10
        assert (edges >= lo).all() and (edges <= hi).all()
    assert np.allclose(one.trees[0][0, 0], problem.start)
    assert "trees" not in one.to_dict() and len(one.to_dict(trees=True)["trees"][0]) == len(one.trees[0])


def test_a_sampler_written_outside_the_package_drives_both_strategies(hard_problems):
    """The core only consumes samples: a sampler class defined here plans with either strategy, exactly re-checked."""
    from pierguard.planners.strategies import BiRRTStar, RRTStar
    from pierguard.sampling import kernels
    from pierguard.sampling.samplers import InformedSampler, Sampler

    class Halves(Sampler):
        """Uniform, alternating between the halves of the map nearer the start and the goal."""

        def fill(self, out, state, best_cost, best_path):
            kernels.fill_uniform(out, state, self.lo, self.hi)
            mid = (self.start[0] + self.goal[0]) / 2
            out[0::2, 0] = np.minimum(out[0::2, 0], mid) if self.start[0] < mid else np.maximum(out[0::2, 0], mid)

    problem = hard_problems[0]
    for strategy in (RRTStar, BiRRTStar):
        planner = strategy(InformedSampler(problem, Halves(problem)), prune=True, name="halves")
        result = planner.solve(problem, Budget(max_iterations=6000), rng=1)
        assert result.solved and result.planner == "halves" and problem.checker.path_free(result.path)
        again = planner.solve(problem, Budget(max_iterations=6000), rng=1)
        assert np.array_equal(result.path, again.path)


def test_the_model_free_default_solves_first_as_rrt_star_connect_then_ends_shorter(hard_problems):
    assert not ALL_PLANNERS[MODEL_FREE].needs_heuristic
    for problem in hard_problems:
        for seed in range(3):
            ours = plan(problem, budget=Budget(max_iterations=4000), rng=seed)
            theirs = plan(problem, "rrt_star_connect", budget=Budget(max_iterations=4000), rng=seed)
            assert ours.planner == MODEL_FREE and ours.solved and theirs.solved
            assert ours.metrics.initial_iteration == theirs.metrics.initial_iteration
            assert ours.metrics.initial_nodes == theirs.metrics.initial_nodes
            assert ours.trace[0, 3] <= theirs.trace[0, 3] + 1e-9  # the same first path, shortcut
            assert ours.cost < theirs.cost
