import numpy as np
import pytest

from pierguard.problems.problem import Problem
from pierguard.sampling.samplers import (
    CylinderSampler,
    GuildSampler,
    InformedSampler,
    MixtureSampler,
    RegionSampler,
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
    sampler = RegionSampler(problem, volume, informed=True)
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
    pts = draws(MixtureSampler(RegionSampler(problem, volume, informed=True), mu=0.3), 5000, best=17.0)
    assert np.all(_in_spheroid(problem, pts, 17.0))
    outside = ~np.all(problem.grid.world_to_index(pts)[:, 1:] == [10, 10], axis=1)
    assert outside.mean() == pytest.approx(0.3, abs=0.02)


def test_informed_region_falls_back_to_the_informed_set_when_they_do_not_meet(problem):
    volume = np.zeros(problem.grid.shape)
    volume[0, 0, 19] = 1.0
    pts = draws(RegionSampler(problem, volume, informed=True), 500, best=16.0)
    assert np.all(_in_spheroid(problem, pts, 16.0))
    assert not np.any(np.all(problem.grid.world_to_index(pts) == [0, 0, 19], axis=1))


@pytest.mark.parametrize(
    "make, message",
    [
        (lambda p: RegionSampler(p, np.ones((2, 2, 2))), "shape"),
        (lambda p: RegionSampler(p, -np.ones(p.grid.shape)), "non-negative"),
        (lambda p: RegionSampler(p, np.zeros(p.grid.shape)), "no weight"),
        (lambda p: MixtureSampler(UniformSampler(p), 1.5), "mu"),
        (lambda p: MixtureSampler(MixtureSampler(UniformSampler(p), 0.5), 0.5), "another mixture"),
    ],
)
def test_bad_sampler_arguments(problem, make, message):
    with pytest.raises(ValueError, match=message):
        make(problem)
