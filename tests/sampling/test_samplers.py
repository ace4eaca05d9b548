import numpy as np
import pytest

from pierguard.problems.problem import Problem
from pierguard.sampling import kernels
from pierguard.sampling.rng import seed_state
from pierguard.sampling.samplers import (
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
from pierguard.world.grid import OccupancyGrid


@pytest.fixture
def problem():
    occ = np.zeros((40, 20, 20), bool)
    return Problem(OccupancyGrid(occ, 0.5, (100.0, 0.0, -5.0)), (102.25, 5.25, 0.25), (117.75, 5.25, 0.25), clearance=0.0)


def draws(sampler, n, best=np.inf, path=None, seed=0):
    rng = np.random.default_rng(seed)
    return np.array([sampler.sample(rng.integers(2**32), best, path) for _ in range(n)])


def test_uniform_fills_the_box(problem):
    pts = draws(UniformSampler(problem), 4000)
    lo, hi = problem.grid.bounds
    assert np.all(pts >= lo) and np.all(pts < hi)
    assert np.allclose(pts.mean(axis=0), (lo + hi) / 2, atol=0.25)


def test_same_seed_same_sample(problem):
    sampler = InformedSampler(problem)
    assert np.array_equal(sampler.sample(5, 18.0), sampler.sample(5, 18.0))
    assert not np.array_equal(sampler.sample(5, 18.0), sampler.sample(6, 18.0))


def test_informed_samples_lie_in_the_spheroid_and_fill_it(problem):
    c = 17.0
    pts = draws(InformedSampler(problem), 4000, best=c)
    s, g = problem.start, problem.goal
    total = np.linalg.norm(pts - s, axis=1) + np.linalg.norm(pts - g, axis=1)
    assert np.all(total <= c + 1e-9)
    inner = np.mean(total <= 16.0)
    d = 15.5
    ratio = (16.0 * (16.0**2 - d**2)) / (c * (c**2 - d**2))
    assert inner == pytest.approx(ratio, abs=0.03)


def test_informed_is_uniform_before_a_solution(problem):
    pts = draws(InformedSampler(problem), 2000)
    assert pts[:, 0].min() < 101 and pts[:, 0].max() > 119


def test_cylinder_samples_stay_in_the_tube(problem):
    path = np.array([problem.start, [110.0, 8.0, 0.25], problem.goal])
    best = float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum())
    sampler = CylinderSampler(problem, tube_scale=0.5)
    pts = draws(sampler, 3000, best=best, path=path)
    c_vox, d_vox = best / 0.5, 15.5 / 0.5
    radius = 0.5 * 0.5 * np.sqrt(c_vox**2 - d_vox**2)
    def dist_to_segment(p, a, b):
        t = np.clip(((p - a) @ (b - a)) / np.dot(b - a, b - a), 0, 1)
        return np.linalg.norm(p - (a + t[:, None] * (b - a)), axis=1)
    d = np.minimum(dist_to_segment(pts, path[0], path[1]), dist_to_segment(pts, path[1], path[2]))
    assert np.all(d <= radius + 1e-9) and d.max() > 0.8 * radius


def test_guild_samples_lie_in_the_beacon_subsets(problem):
    path = np.array([problem.start, [106.0, 7.0, 0.25], [110.0, 3.0, 1.0], [114.0, 7.0, 0.0], problem.goal])
    legs = np.linalg.norm(np.diff(path, axis=0), axis=1)
    cum = np.concatenate([[0.0], np.cumsum(legs)])
    pts = draws(GuildSampler(problem), 3000, best=cum[-1], path=path)
    inside = np.zeros(len(pts), bool)
    for b in range(1, len(path) - 1):
        inside |= np.linalg.norm(pts - path[0], axis=1) + np.linalg.norm(pts - path[b], axis=1) <= cum[b] + 1e-9
        inside |= np.linalg.norm(pts - path[b], axis=1) + np.linalg.norm(pts - path[-1], axis=1) <= cum[-1] - cum[b] + 1e-9
    assert inside.all()
    informed = np.linalg.norm(pts - path[0], axis=1) + np.linalg.norm(pts - path[-1], axis=1) <= cum[-1] + 1e-9
    assert informed.all()


def test_guild_falls_back_to_the_informed_set_on_straight_legs(problem):
    path = np.array([problem.start, [110.0, 8.0, 0.25], problem.goal])
    best = float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum())
    pts = draws(GuildSampler(problem), 1000, best=best, path=path)
    assert np.all(np.linalg.norm(pts - path[0], axis=1) + np.linalg.norm(pts - path[-1], axis=1) <= best + 1e-9)


def test_region_sampling_follows_the_weights(problem):
    volume = np.zeros(problem.grid.shape)
    volume[5, 5, 5] = 1.0
    volume[30, 10, 2] = 3.0
    pts = draws(RegionSampler(problem, volume), 4000)
    idx = problem.grid.world_to_index(pts)
    first = np.all(idx == [5, 5, 5], axis=1)
    second = np.all(idx == [30, 10, 2], axis=1)
    assert np.all(first | second)
    assert second.mean() == pytest.approx(0.75, abs=0.03)


@pytest.mark.parametrize("power, share", [(0.0, 0.5), (1.0, 0.75), (3.0, 27 / 28)])
def test_region_power_sharpens_the_weights(problem, power, share):
    volume = np.zeros(problem.grid.shape)
    volume[5, 5, 5] = 1.0
    volume[30, 10, 2] = 3.0
    sampler = RegionSampler(problem, volume, power)
    assert sampler.cdf.tolist() == [1.0, 1.0 + 3.0 ** power]
    for best in (np.inf, 40.0):  # the informed intersection draws from the same weights
        pts = draws(InformedSampler(problem, sampler), 4000, best=best)
        second = np.all(problem.grid.world_to_index(pts) == [30, 10, 2], axis=1)
        assert second.mean() == pytest.approx(share, abs=0.02)


def test_mixture_mixes_in_uniform_samples(problem):
    volume = np.zeros(problem.grid.shape)
    volume[5, 5, 5] = 1.0
    pts = draws(MixtureSampler(RegionSampler(problem, volume), mu=0.2), 5000)
    outside = ~np.all(problem.grid.world_to_index(pts) == [5, 5, 5], axis=1)
    assert outside.mean() == pytest.approx(0.2 * (1 - 1 / 8000), abs=0.02)


def _in_spheroid(problem, pts, c):
    return np.linalg.norm(pts - problem.start, axis=1) + np.linalg.norm(pts - problem.goal, axis=1) <= c + 1e-9


def test_informed_region_keeps_region_samples_inside_the_informed_set(problem):
    volume = np.zeros(problem.grid.shape)
    volume[:, 10, 10] = 1.0
    sampler = InformedSampler(problem, RegionSampler(problem, volume))
    before = draws(sampler, 3000)
    assert np.all(problem.grid.world_to_index(before)[:, 1:] == [10, 10])
    assert not np.all(_in_spheroid(problem, before, 17.0))
    after = draws(sampler, 3000, best=17.0)
    idx = problem.grid.world_to_index(after)
    assert np.all(_in_spheroid(problem, after, 17.0)) and np.all(idx[:, 1:] == [10, 10])
    assert idx[:, 0].min() == 3 and idx[:, 0].max() == 36


def test_informed_region_mixture_draws_its_uniform_share_from_the_informed_set(problem):
    volume = np.zeros(problem.grid.shape)
    volume[:, 10, 10] = 1.0
    pts = draws(InformedSampler(problem, MixtureSampler(RegionSampler(problem, volume), mu=0.3)), 5000, best=17.0)
    assert np.all(_in_spheroid(problem, pts, 17.0))
    outside = ~np.all(problem.grid.world_to_index(pts)[:, 1:] == [10, 10], axis=1)
    assert outside.mean() == pytest.approx(0.3, abs=0.02)


def test_informed_region_falls_back_to_the_informed_set_when_they_do_not_meet(problem):
    volume = np.zeros(problem.grid.shape)
    volume[0, 0, 19] = 1.0
    pts = draws(InformedSampler(problem, RegionSampler(problem, volume)), 500, best=16.0)
    assert np.all(_in_spheroid(problem, pts, 16.0))
    assert not np.any(np.all(problem.grid.world_to_index(pts) == [0, 0, 19], axis=1))


@pytest.mark.parametrize(
    "make, message",
    [
        (lambda p: RegionSampler(p, np.ones((2, 2, 2))), "shape"),
        (lambda p: RegionSampler(p, -np.ones(p.grid.shape)), "non-negative"),
        (lambda p: RegionSampler(p, np.full(p.grid.shape, np.nan, np.float32)), "finite"),
        (lambda p: RegionSampler(p, np.full(p.grid.shape, np.inf)), "finite"),
        (lambda p: RegionSampler(p, np.full(p.grid.shape, "a")), "numbers"),
        (lambda p: RegionSampler(p, np.zeros(p.grid.shape)), "no weight"),
        (lambda p: RegionSampler(p, np.ones(p.grid.shape), -1.0), "power must be finite and non-negative"),
        (lambda p: RegionSampler(p, np.ones(p.grid.shape), np.nan), "power must be finite and non-negative"),
        (lambda p: RegionSampler(p, np.full(p.grid.shape, 1e300), 2.0), "not finite or all zero"),
        (lambda p: MixtureSampler(UniformSampler(p), 1.5), "mu"),
        (lambda p: CylinderSampler(p, tube_scale=0.0), "tube_scale"),
        (lambda p: HandoverSampler(UniformSampler(p), UniformSampler(p), -1), "after"),
    ],
)
def test_bad_sampler_arguments(problem, make, message):
    with pytest.raises(ValueError, match=message):
        make(problem)


class PlaneSampler(Sampler):
    """A sampler written outside the package: uniform on the horizontal plane through the end points."""

    def fill(self, out, state, best_cost, best_path):
        kernels.fill_uniform(out, state, self.lo, self.hi)
        out[:, 2] = self.start[2]


def test_a_new_sampler_is_one_class_and_composes(problem):
    informed = InformedSampler(problem, PlaneSampler(problem))
    before = draws(informed, 500)
    assert np.allclose(before[:, 2], problem.start[2]) and not np.all(_in_spheroid(problem, before, 17.0))
    after = draws(informed, 2000, best=17.0)
    assert np.allclose(after[:, 2], problem.start[2]) and np.all(_in_spheroid(problem, after, 17.0))
    # the plane's ellipse: x spans the major axis, y the minor one (semi-axes 8.5 and sqrt(8.5^2 - 7.75^2))
    assert after[:, 0].min() < 110.0 - 8.0 and after[:, 0].max() > 110.0 + 8.0
    assert np.abs(after[:, 1] - 5.25).max() == pytest.approx(np.sqrt(8.5**2 - 7.75**2), abs=0.1)


def test_a_mixture_of_mixtures_keeps_its_shares(problem):
    volume = np.zeros(problem.grid.shape)
    volume[5, 5, 5] = 1.0
    region = RegionSampler(problem, volume)
    nested = MixtureSampler(MixtureSampler(region, 0.5, PlaneSampler(problem)), 0.2)
    pts = draws(nested, 6000)
    on_cell = np.all(problem.grid.world_to_index(pts) == [5, 5, 5], axis=1)
    on_plane = np.isclose(pts[:, 2], problem.start[2])
    assert on_cell.mean() == pytest.approx(0.8 * 0.5, abs=0.02)
    assert on_plane.mean() == pytest.approx(0.8 * 0.5, abs=0.02)


def test_one_fill_is_deterministic_and_fills_every_row(problem):
    volume = np.zeros(problem.grid.shape)
    volume[:, 10, 10] = 1.0
    sampler = InformedSampler(problem, MixtureSampler(RegionSampler(problem, volume), 0.3))
    c, path = 17.0 / 0.5, np.zeros((0, 3))
    outs = []
    for _ in range(2):
        out = np.full((300, 3), np.nan)
        sampler.fill(out, seed_state(4), c, path)
        outs.append(out)
    assert np.array_equal(outs[0], outs[1]) and np.isfinite(outs[0]).all()
    start, goal = sampler.start, sampler.goal
    assert np.all(np.linalg.norm(outs[0] - start, axis=1) + np.linalg.norm(outs[0] - goal, axis=1) <= c + 1e-9)


def test_region_culling_never_drops_a_voxel_that_meets_the_spheroid():
    rng = np.random.default_rng(7)
    cells = rng.integers(0, 30, size=(400, 3))
    offsets = rng.uniform(0, 1, size=(2000, 3))
    for _ in range(5):
        f1, f2 = rng.uniform(5, 25, size=3), rng.uniform(5, 25, size=3)
        c = np.linalg.norm(f2 - f1) * rng.uniform(1.01, 1.3)
        keep = kernels.cells_near_spheroid(cells, f1, f2, c)
        for v, cell in enumerate(cells):
            pts = cell + offsets
            meets = np.any(np.linalg.norm(pts - f1, axis=1) + np.linalg.norm(pts - f2, axis=1) <= c)
            assert keep[v] or not meets
        centres = cells + 0.5
        far = np.linalg.norm(centres - f1, axis=1) + np.linalg.norm(centres - f2, axis=1) > c + np.sqrt(3.0)
        assert np.array_equal(keep, ~far)


def test_deferred_sampler_waits_then_switches_where_told(problem):
    calls = []

    def make():
        calls.append(1)
        return PlaneSampler(problem)

    deferred = DeferredSampler(problem, make, UniformSampler(problem), start_after=64, switch_after=96)
    state, path = seed_state(0), np.zeros((0, 3))
    rows = []
    for _ in range(8):
        out = np.empty((32, 3))
        deferred.fill(out, state, np.inf, path)
        rows.append(out)
        if len(rows) == 2:
            assert calls == []  # 64 samples drawn, no solution yet: the build has not started
    on_plane = [np.allclose(r[:, 2], deferred.start[2]) for r in rows]
    assert on_plane == [False, False, False, True, True, True, True, True] and calls == [1]
    report = deferred.finish()
    assert report["deferred_samples"] == 96 and report["deferred_build_s"] >= 0


def test_deferred_sampler_starts_at_the_first_solution_and_reports_failures(problem):
    def broken():
        raise RuntimeError("model file vanished")

    deferred = DeferredSampler(problem, broken, UniformSampler(problem), start_after=10**9, switch_after=0)
    out, state = np.empty((4, 3)), seed_state(0)
    deferred.fill(out, state, np.inf, np.zeros((0, 3)))
    assert deferred.finish() == {}
    with pytest.raises(RuntimeError, match="vanished"):
        deferred.fill(out, state, 40.0, np.zeros((0, 3)))


def test_a_region_computed_during_the_run_replays_with_switch_after():
    from pierguard.planners.api import plan
    from pierguard.planners.result import Budget
    from pierguard.problems.generate import sample_problems
    from pierguard.world import scenes

    problem = sample_problems(scenes.map2(0, shape=(32, 32, 16)), 1, rng=1, hard=True, clearance=0.5)[0]
    volume = np.ones(problem.grid.shape)
    # When the worker thread's region is ready depends on the machine's load: a run too short for it to be ready
    # never switches, so the budget grows until one does (the replay below is then exact whatever the load).
    for iterations in (3000, 30000, 300000):
        free = plan(problem, "pierguard", budget=Budget(max_iterations=iterations), rng=2, heuristic=lambda: volume)
        if "deferred_samples" in free.metrics.sampler:
            break
    switched = free.metrics.sampler["deferred_samples"]
    again = [plan(problem, "pierguard", budget=Budget(max_iterations=iterations), rng=2, heuristic=lambda: volume,
                  switch_after=switched) for _ in range(2)]
    assert np.array_equal(again[0].path, again[1].path) and np.array_equal(again[0].path, free.path)
    assert again[0].metrics.sampler["deferred_samples"] == switched and problem.checker.path_free(free.path)
    assert "region sampled from sample" in free.message


def test_pierguard_waits_for_its_region_on_guild_subsets_inside_the_informed_set(problem):
    from pierguard.planners.registry import MU, build

    planner = build("pierguard", problem, heuristic=lambda: np.ones(problem.grid.shape), switch_after=10**9)
    path = np.stack([planner.sampler.start, [20.0, 14.0, 0.5], planner.sampler.goal])
    c = float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum()) * 1.01
    expected = InformedSampler(problem, MixtureSampler(GuildSampler(problem), MU))
    for best, route in ((np.inf, path[:0]), (c, path)):
        got, want = np.empty((256, 3)), np.empty((256, 3))
        planner.sampler.fill(got, seed_state(5), best, route)
        expected.fill(want, seed_state(5), best, route)
        assert np.array_equal(got, want)
    report = planner.sampler.finish()  # the build started at the solution; the switch never came
    assert "deferred_samples" not in report and report["deferred_build_s"] >= 0


def test_pierguard_unguided_is_pierguard_whose_region_never_arrives():
    from pierguard.planners.api import plan
    from pierguard.planners.result import Budget
    from pierguard.problems.generate import sample_problems
    from pierguard.world import scenes

    problem = sample_problems(scenes.map2(0, shape=(32, 32, 16)), 1, rng=1, hard=True, clearance=0.5)[0]
    budget = Budget(max_iterations=3000)
    waiting = plan(problem, "pierguard", budget=budget, rng=4, heuristic=lambda: np.ones(problem.grid.shape),
                   switch_after=10**9)
    unguided = plan(problem, "pierguard_unguided", budget=budget, rng=4)
    assert waiting.solved and np.array_equal(waiting.path, unguided.path) and waiting.cost == unguided.cost
    assert (waiting.metrics.iterations, waiting.metrics.nodes, waiting.metrics.collision_checks) == (
        unguided.metrics.iterations, unguided.metrics.nodes, unguided.metrics.collision_checks)
    assert "deferred_samples" not in waiting.metrics.sampler


def test_a_mixture_of_uniform_parts_follows_the_uniform_stream_until_solved(problem):
    mixture = InformedSampler(problem, MixtureSampler(GuildSampler(problem), 0.1, CylinderSampler(problem)))
    assert mixture.uniform_until_solved and not MixtureSampler(RegionSampler(problem, np.ones(problem.grid.shape)),
                                                               0.1).uniform_until_solved
    path = np.stack([mixture.start, [20.0, 14.0, 0.5], mixture.goal])
    for best, route, same in ((np.inf, path[:0], True), (45.0, path, False)):
        got, want = np.empty((64, 3)), np.empty((64, 3))
        mixture.fill(got, seed_state(3), best, route)
        UniformSampler(problem).fill(want, seed_state(3), best, route)
        assert np.array_equal(got, want) == same


def test_pierguard_finds_its_first_solution_exactly_as_rrt_star_connect_while_its_region_is_computed():
    from pierguard.planners.api import plan
    from pierguard.planners.result import Budget
    from pierguard.problems.generate import sample_problems
    from pierguard.world import scenes

    problem = sample_problems(scenes.map2(0, shape=(32, 32, 16)), 1, rng=1, hard=True, clearance=0.5)[0]
    for seed in range(3):
        ours = plan(problem, "pierguard", budget=Budget(max_iterations=2000), rng=seed,
                    heuristic=lambda: np.ones(problem.grid.shape), switch_after=10**9)
        theirs = plan(problem, "rrt_star_connect", budget=Budget(max_iterations=2000), rng=seed)
        assert ours.metrics.initial_iteration == theirs.metrics.initial_iteration is not None
        assert ours.metrics.initial_nodes == theirs.metrics.initial_nodes


class _Recording(UniformSampler):
    """The uniform sampler, recording every buffer it fills."""

    def __init__(self, problem, ignores_solution):
        super().__init__(problem)
        self.ignores_solution = ignores_solution
        self.buffers = []

    def begin(self):
        self.buffers = []  # the warm-up's fills drew from a copy of the generator

    def fill(self, out, state, best_cost, best_path):
        super().fill(out, state, best_cost, best_path)
        self.buffers.append(out.copy())


def test_a_sampler_that_ignores_the_solution_keeps_its_buffer_across_improvements():
    from pierguard.planners.result import Budget
    from pierguard.planners.strategies import BiRRTStar
    from pierguard.problems.generate import sample_problems
    from pierguard.world import scenes

    problem = sample_problems(scenes.map2(0, shape=(32, 32, 16)), 1, rng=1, hard=True, clearance=0.5)[0]
    assert UniformSampler(problem).ignores_solution and MixtureSampler(UniformSampler(problem), 0.5).ignores_solution
    assert not InformedSampler(problem).ignores_solution and not MixtureSampler(GuildSampler(problem), 0.1).ignores_solution
    runs = {}
    for ignores in (True, False):
        sampler = _Recording(problem, ignores)
        result = BiRRTStar(sampler, prune=True).solve(problem, Budget(max_iterations=3000), rng=4)
        assert len(result.trace) >= 2  # improvements after the first solution
        filled = np.concatenate(sampler.buffers)
        runs[ignores] = (result, filled)
        stream = np.empty_like(filled)
        kernels.fill_uniform(stream, seed_state(4), sampler.lo, sampler.hi)
        assert np.array_equal(filled, stream)  # one stream of the generator, buffer after buffer
    kept, kept_filled = runs[True]
    redrawn, redrawn_filled = runs[False]
    assert len(kept_filled) == kept.metrics.iterations  # every sample drawn was used
    assert len(redrawn_filled) > redrawn.metrics.iterations  # the rest of a buffer is dropped at each improvement
    assert kept.metrics.initial_iteration == redrawn.metrics.initial_iteration


def test_the_spheroid_frame_equals_numpys_cross_products_exactly():
    """The scalar rotation is bit for bit the normalised axis, ``a x h`` and ``a x (a x h)`` of NumPy."""
    rng = np.random.default_rng(5)
    axes = np.vstack([rng.normal(size=(200, 3)), np.eye(3), [[0.95, 0.1, 0.0], [-3.0, 0.0, 0.0]]])
    for axis in axes:
        a = axis / np.sqrt(axis[0] ** 2 + axis[1] ** 2 + axis[2] ** 2)
        helper = np.array([1.0, 0.0, 0.0]) if abs(a[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
        b = np.cross(a, helper)
        b /= np.sqrt(b[0] ** 2 + b[1] ** 2 + b[2] ** 2)
        rot = kernels._basis(*axis)
        assert np.array_equal(rot, np.stack([a, b, np.cross(a, b)], axis=1))
        assert np.allclose(rot.T @ rot, np.eye(3), atol=1e-12)


def test_spheroid_samples_are_the_unit_ball_draws_through_gammells_transform_exactly():
    """Each sample is ``C L x_ball + centre`` of the generator's next unit-ball draw, redrawn while it leaves the
    box: written out here in plain Python from the same stream, bit for bit."""
    from pierguard.sampling.rng import unit_ball

    f1, f2, c = np.array([2.5, 20.5, 3.5]), np.array([26.5, 2.5, 24.5]), 39.45
    lo, hi = np.array([4.0, 0.0, 4.0]), np.array([30.0, 24.0, 26.0])  # cuts the spheroid: draws rejected
    out = np.empty((400, 3))
    kernels.fill_spheroid(out, seed_state(8), f1, f2, c, lo, hi)
    rot, d = kernels._basis(*(f2 - f1)), float(np.sqrt(np.sum((f2 - f1) ** 2)))
    radii = (c / 2.0, np.sqrt(c * c - d * d) / 2.0, np.sqrt(c * c - d * d) / 2.0)
    state, rejected = seed_state(8), 0
    for row in out:
        while True:
            u = [r * x for r, x in zip(radii, unit_ball(state))]
            p = [rot[a, 0] * u[0] + rot[a, 1] * u[1] + rot[a, 2] * u[2] + (f1[a] + f2[a]) / 2.0 for a in range(3)]
            if all(lo[a] <= p[a] < hi[a] for a in range(3)):
                break
            rejected += 1
        assert row.tolist() == p
    assert rejected > 0


def test_a_region_draw_picks_the_voxel_that_bisection_picks():
    """The guide table's lookup is ``np.searchsorted(cdf, x, "right")`` for draws, the running sum's own values and
    runs of zero weights (equal sums)."""
    rng = np.random.default_rng(4)
    weights = rng.uniform(0.0, 1.0, 500) ** 4 * (rng.uniform(size=500) < 0.7)
    weights[[0, 1, 250, 499]] = [0.0, 5.0, 40.0, 0.0]
    cdf = np.cumsum(weights)
    guide = kernels.guide_table(cdf)
    xs = np.concatenate([rng.uniform(0.0, cdf[-1], 20000), cdf, np.nextafter(cdf, 0.0), [0.0]])
    found = np.array([kernels._first_above(cdf, guide, x) for x in xs])
    assert np.array_equal(found, np.searchsorted(cdf, xs, side="right"))


@pytest.mark.parametrize("dtype", [np.float32, np.float64, np.bool_, np.int16])
def test_region_cells_are_the_free_weighted_voxels_in_c_order(problem, dtype):
    """The sampler's cells and weights against numpy's flatnonzero over the free voxels of positive weight."""
    rng = np.random.default_rng(7)
    volume = (rng.random(problem.grid.shape) * 3).astype(dtype) * (rng.random(problem.grid.shape) < 0.4)
    region = RegionSampler(problem, volume)
    flat = np.flatnonzero((volume > 0) & ~problem.checker.blocked)
    assert np.array_equal(region.cells, np.stack(np.unravel_index(flat, volume.shape), axis=1))
    assert region.weights.dtype == np.float64 and np.array_equal(region.weights, volume.ravel()[flat].astype(np.float64))


def test_culling_in_one_pass_is_numpys_cut_and_running_sum():
    rng = np.random.default_rng(11)
    cells = rng.integers(0, 40, size=(3000, 3))
    weights = rng.uniform(0.0, 1.0, size=3000)
    f1, f2 = np.array([5.0, 6.0, 7.0]), np.array([33.0, 30.0, 25.0])
    d = np.linalg.norm(f2 - f1)
    for c in (d * 1.5, d * 1.05, d):
        keep = kernels.cells_near_spheroid(cells, f1, f2, c)
        kept, kept_weights, cdf = kernels.cull_near_spheroid(cells, weights, f1, f2, c)
        assert 0 < keep.sum() < len(cells)
        assert np.array_equal(kept, cells[keep]) and np.array_equal(kept_weights, weights[keep])
        assert np.array_equal(cdf, np.cumsum(weights[keep]))  # bit for bit, not approximately
    empty = kernels.cull_near_spheroid(cells, weights, f1, f2, d / 10)
    assert [a.shape for a in empty] == [(0, 3), (0,), (0,)]


def test_region_culls_from_the_last_cut_as_the_cost_falls_and_from_all_cells_when_it_rises(problem):
    rng = np.random.default_rng(5)
    volume = rng.uniform(0.0, 1.0, size=problem.grid.shape) * (rng.uniform(size=problem.grid.shape) < 0.3)
    sampler = RegionSampler(problem, volume)
    d = float(np.linalg.norm(sampler.goal - sampler.start))
    path = np.zeros((0, 3))
    for c in (1.6 * d, 1.3 * d, 1.1 * d, 1.4 * d, 1.02 * d):
        out = np.empty((64, 3))
        sampler.fill_informed(out, seed_state(3), c, path)
        keep = kernels.cells_near_spheroid(sampler.cells, sampler.start, sampler.goal, c)
        cost, cdf, cells, weights, guide = sampler._culled
        assert np.array_equal(guide, kernels.guide_table(cdf))
        assert cost == c and np.array_equal(cells, sampler.cells[keep])
        assert np.array_equal(weights, sampler.weights[keep]) and np.array_equal(cdf, np.cumsum(sampler.weights[keep]))
        focal_sum = np.linalg.norm(out - sampler.start, axis=1) + np.linalg.norm(out - sampler.goal, axis=1)
        assert np.all(focal_sum <= c + 1e-9)


def _cell_sampler(problem, cell):
    volume = np.zeros(problem.grid.shape)
    volume[cell] = 1.0
    return RegionSampler(problem, volume)


def test_handover_draws_from_first_until_its_count_then_from_then(problem):
    a, b = (5, 5, 5), (30, 10, 2)
    sampler = MixtureSampler(HandoverSampler(_cell_sampler(problem, a), _cell_sampler(problem, b), 40), 0.0)
    state = seed_state(1)
    for run in range(2):
        cells = []
        for _ in range(5):  # fills start at 0, 16, 32 (< 40: first), 48, 64 (then)
            out = np.empty((16, 3))
            sampler.fill(out, state, np.inf, np.zeros((0, 3)))
            idx = np.floor(out).astype(int)
            cells.append({tuple(i) for i in idx})
        assert cells == [{a}, {a}, {a}, {b}, {b}], run
        sampler.begin()  # reaches the handover through the mixture: the count starts again
    only_then = HandoverSampler(_cell_sampler(problem, a), _cell_sampler(problem, b), 0)
    out = np.empty((8, 3))
    only_then.fill(out, state, np.inf, np.zeros((0, 3)))
    assert {tuple(i) for i in np.floor(out).astype(int)} == {b}


def test_handover_is_uniform_until_solved_or_ignores_the_solution_only_when_both_parts_are(problem):
    region = _cell_sampler(problem, (5, 5, 5))
    assert HandoverSampler(GuildSampler(problem), CylinderSampler(problem), 10).uniform_until_solved
    assert not HandoverSampler(GuildSampler(problem), region, 10).uniform_until_solved
    assert HandoverSampler(UniformSampler(problem), UniformSampler(problem), 10).ignores_solution
    assert not HandoverSampler(UniformSampler(problem), GuildSampler(problem), 10).ignores_solution


def test_pierguard_after_its_handover_draws_pierguard_unguideds_samples(problem):
    from pierguard.planners.registry import HANDOVER, MU, build

    sampler = build("pierguard", problem, heuristic=np.ones(problem.grid.shape)).sampler
    unguided = InformedSampler(problem, MixtureSampler(GuildSampler(problem), MU))
    path = np.stack([sampler.start, [20.0, 14.0, 0.5], sampler.goal])
    c = float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum()) * 1.01
    state = seed_state(2)
    got, want = np.empty((256, 3)), np.empty((256, 3))
    drawn = 0
    while drawn < HANDOVER / (1 - MU) + 3 * 256:  # the handover counts the region's share only
        sampler.fill(got, state, c, path)
        drawn += len(got)
    mine = state.copy()
    sampler.fill(got, state, c, path)
    unguided.fill(want, mine, c, path)
    assert np.array_equal(got, want)
    sampler.begin()
    sampler.fill(got, state.copy(), c, path)
    unguided.fill(want, state.copy(), c, path)
    assert not np.array_equal(got, want)  # the region's share again, from the start of a run


def test_a_planner_solving_twice_repeats_its_run_across_the_handover():
    from pierguard.planners.registry import build
    from pierguard.planners.result import Budget
    from pierguard.problems.generate import sample_problems
    from pierguard.world import scenes

    problem = sample_problems(scenes.map2(0, shape=(32, 32, 16)), 1, rng=1, hard=True, clearance=0.5)[0]
    planner = build("pierguard", problem, heuristic=np.ones(problem.grid.shape))
    runs = [planner.solve(problem, Budget(max_iterations=8000), rng=3) for _ in range(2)]
    assert runs[0].solved and np.array_equal(runs[0].path, runs[1].path)
    assert (runs[0].metrics.nodes, runs[0].metrics.collision_checks) == (runs[1].metrics.nodes,
                                                                       runs[1].metrics.collision_checks)


def test_a_spheroids_frame_is_read_by_field():
    from pierguard.sampling.kernels import FRAME, Frame, _frame

    lo, hi = np.full(3, -10.0), np.full(3, 10.0)
    direct, frame = _frame(np.zeros(3), np.array([4.0, 0.0, 0.0]), 5.0, lo, hi)
    assert direct and isinstance(frame, Frame) and FRAME == len(frame) == 15
    assert (frame.l0, frame.l1, frame.l2) == (2.5, 1.5, 1.5) and (frame.x0, frame.y0, frame.z0) == (2.0, 0.0, 0.0)
    assert (frame.c00, frame.c10, frame.c20) == (1.0, 0.0, 0.0)
    assert _frame(np.zeros(3), np.array([4.0, 0.0, 0.0]), 3.0, lo, hi) == (False, Frame(*[0.0] * 15))


def test_a_switch_waits_for_its_region_no_later_than_the_budget_s_end(problem):
    import threading
    import time

    release = threading.Event()

    def slow():
        release.wait()
        return PlaneSampler(problem)

    deferred = DeferredSampler(problem, slow, UniformSampler(problem), start_after=0, switch_after=0)
    deferred.limit_waits(time.perf_counter() - 1.0)  # the budget is already spent
    out, state, path = np.empty((16, 3)), seed_state(0), np.zeros((0, 3))
    deferred.fill(out, state, np.inf, path)  # returns, from the waiting sampler, though the region is not ready
    assert not np.allclose(out[:, 2], deferred.start[2]) and "deferred_samples" not in deferred._report
    release.set()
    deferred.limit_waits(None)
    deferred.fill(out, state, np.inf, path)
    assert np.allclose(out[:, 2], deferred.start[2]) and deferred.finish()["deferred_samples"] == 16


def test_a_region_planner_bounds_its_sampler_s_waits_by_its_time_budget(monkeypatch):
    from pierguard.planners.registry import build
    from pierguard.planners.result import Budget
    from pierguard.problems.generate import sample_problems
    from pierguard.world import scenes

    problem = sample_problems(scenes.map2(0, shape=(32, 32, 16)), 1, rng=1, hard=True, clearance=0.5)[0]
    for budget, bounded in ((Budget(max_time_s=30.0, max_iterations=500), True), (Budget(max_iterations=500), False)):
        planner = build("pierguard", problem, heuristic=lambda: np.ones(problem.grid.shape), switch_after=0)
        deadlines = []
        monkeypatch.setattr(planner.sampler, "limit_waits", deadlines.append)
        planner.solve(problem, budget, rng=0)
        assert len(deadlines) == 1 and (deadlines[0] is not None) == bounded  # the budget's end, or no bound
