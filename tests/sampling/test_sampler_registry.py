"""Every registered sampler keeps the contract: inside the map, its informed fill inside the informed set."""

import inspect

import numpy as np
import pytest

import pierguard.sampling as sampling
from pierguard.problems.problem import Problem
from pierguard.sampling import SAMPLERS, Sampler, SamplerSpec, UniformSampler, base
from pierguard.sampling.rng import seed_state
from pierguard.world.grid import OccupancyGrid


@pytest.fixture(scope="module")
def problem():
    occ = np.zeros((40, 20, 20), bool)
    return Problem(OccupancyGrid(occ, 0.5, (100.0, 0.0, -5.0)), (102.25, 5.25, 0.25), (117.75, 5.25, 0.25), clearance=0.0)


def solution(sampler):
    """A bent path from start to goal (voxels) and a cost a little above its length."""
    path = np.stack([sampler.start, (sampler.start + sampler.goal) / 2 + [0.0, 3.0, 1.0], sampler.goal])
    return path, 1.05 * float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum())


@pytest.mark.parametrize("name", list(SAMPLERS))
def test_every_sampler_draws_inside_the_map(problem, name):
    sampler = SAMPLERS[name].make(problem)
    assert isinstance(sampler, SAMPLERS[name].sampler) and sampler.name == name
    state, out = seed_state(1), np.empty((500, 3))
    path, cost = solution(sampler)
    for best_cost, best_path in ((np.inf, path[:0]), (cost, path)):
        sampler.fill(out, state, best_cost, best_path)
        assert np.all(out >= 0) and np.all(out < problem.grid.shape)


@pytest.mark.parametrize("name", list(SAMPLERS))
def test_every_informed_fill_lies_inside_the_informed_set(problem, name):
    sampler = SAMPLERS[name].make(problem)
    state, out = seed_state(2), np.empty((500, 3))
    path, cost = solution(sampler)
    sampler.fill_informed(out, state, cost, path)
    total = np.linalg.norm(out - sampler.start, axis=1) + np.linalg.norm(out - sampler.goal, axis=1)
    assert np.all(total <= cost + 1e-9)
    assert np.all(out >= 0) and np.all(out < problem.grid.shape)


def test_every_sampler_class_of_the_package_has_one_entry():
    classes = {obj for _, obj in inspect.getmembers(sampling, inspect.isclass)
               if issubclass(obj, Sampler) and obj is not Sampler}
    assert {spec.sampler for spec in SAMPLERS.values()} == classes
    assert [spec.name for spec in SAMPLERS.values()] == [spec.sampler.name for spec in SAMPLERS.values()]


def test_the_warm_up_calls_every_registered_samplers_kernels(problem):
    called = []

    class Echo(UniformSampler):
        name = "echo"

    spec = SamplerSpec("echo", "uniform, noting its warm-up", "none", Echo, Echo, lambda: called.append("echo"))
    with SAMPLERS.temporarily(spec):
        Echo(problem).warm_up(seed_state(0))
    assert called == ["echo"] and "echo" not in SAMPLERS
    base._WARMED.discard("echo")
