"""Work spread over local processes or Ray gives the results, and the files, of the same work done inline."""

import csv
import time

import pytest

from pierguard.bench.runner import run_suite
from pierguard.bench.suite import Suite
from pierguard.heuristic import dataset as ds
from pierguard.workers import RayError, Workers, check_ray

TIMING = {"time_s", "initial_time_s", "optimal_time_s", "heuristic_time_s", "heuristic_ready_s"}


def _square_after(job):
    value, pause = job
    time.sleep(pause)  # later items end first: the order of results must not follow the order of ending
    return value * value


@pytest.mark.parametrize("where", [(1, None), (2, None), (2, "ray")])
def test_results_come_back_in_order_or_as_they_end(where, request):
    jobs, ray = where
    if ray:
        ray = request.getfixturevalue("ray_local")
    items = [(v, 0.2 if v < 2 else 0.0) for v in range(5)]
    with Workers(jobs, ray) as workers:
        assert list(workers.imap(_square_after, items)) == [0, 1, 4, 9, 16]
        assert sorted(workers.imap_unordered(_square_after, items)) == [0, 1, 4, 9, 16]


@pytest.mark.parametrize("address, message", [
    ("127.0.0.1:1", "no Ray cluster answers there"),
    ("somewhere", "write 'local', 'auto', HOST:PORT"),
    ("ray://127.0.0.1:1", "no Ray cluster answers there"),
])
def test_an_address_that_does_not_answer_is_refused_at_once(address, message):
    began = time.perf_counter()
    with pytest.raises(RayError, match=message):
        check_ray(address)
    assert time.perf_counter() - began < 10  # a probe, not Ray's own minute-long retries


def test_a_dataset_built_on_ray_is_byte_identical(ray_local, tmp_path):
    spec = ds.DatasetSpec(samples=24, size=16, seed=5, problems_per_map=2, maps_per_shard=3)
    ds.build(spec, tmp_path / "here", jobs=1)
    ds.build(spec, tmp_path / "ray", jobs=2, ray=ray_local)
    here = sorted(p.name for p in (tmp_path / "here").iterdir())
    assert here == sorted(p.name for p in (tmp_path / "ray").iterdir()) and len(here) == 1 + spec.shards
    for name in here:
        assert (tmp_path / "here" / name).read_bytes() == (tmp_path / "ray" / name).read_bytes(), name


def test_a_suite_run_on_ray_gives_the_same_rows_and_traces(ray_local, tmp_path):
    suite = Suite.from_dict({"name": "mini", "seeds": 2, "planners": ["rrt_star", "pierguard_unguided"],
                             "budget": {"max_iterations": 1500}, "reference": {"seeds": 1, "seconds": 0.5},
                             "problems": [{"name": "m1", "scene": "map1", "scene_seed": 1, "shape": [24, 24, 12],
                                           "count": 2, "problem_seed": 3}]})
    rows = {}
    for where, ray in (("here", None), ("ray", ray_local)):
        with open(run_suite(suite, tmp_path / where, jobs=1 if ray is None else 2, ray=ray), newline="") as handle:
            rows[where] = [{k: v for k, v in row.items() if k not in TIMING} for row in csv.DictReader(handle)]
    assert len(rows["here"]) == 2 * 2 * 2 and rows["here"] == rows["ray"]
    traces = sorted(p.name for p in (tmp_path / "here" / "traces").iterdir())
    assert traces == sorted(p.name for p in (tmp_path / "ray" / "traces").iterdir()) and len(traces) == 8
    for name in traces:  # the same iterations, nodes and costs; only the clock differs
        here = [r[:2] + r[3:] for r in csv.reader(open(tmp_path / "here" / "traces" / name))]
        there = [r[:2] + r[3:] for r in csv.reader(open(tmp_path / "ray" / "traces" / name))]
        assert here == there, name
