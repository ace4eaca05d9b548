"""Speed of the foundation's hot loops: A* expansions/s and segment checks/s.

Run: ``python benchmarks/foundation_speed.py`` (add ``--quick`` for a short run;
``--astar-against FILE`` also times another version of ``pierguard/search/astar.py``,
e.g. ``git show HEAD~1:src/pierguard/search/astar.py > /tmp/astar_old.py``, on the same
problems in the same process, and checks that it expands as many voxels).

Maps: a 64^3 ``map2`` scene (0.5 m voxels) inflated by the default 0.5 m clearance and a
128^3 random map at 30 % density (1 m voxels) for a point robot (clearance 0, as in the
paper's scalability table; any positive clearance closes that map on 1 m voxels). Each figure is the
median of several runs, printed beside a baseline measured in the same process:
a pure-Python heapq A* on the same graph, and a NumPy dense-sampling segment check
(0.1-voxel steps), so the ratios survive a noisy machine.
"""

from __future__ import annotations

import argparse
import heapq
import importlib.util
import math
import sys
import time

import numpy as np

from pierguard.collision import traversal
from pierguard.problems.generate import sample_problems
from pierguard.search.astar import MOVE_COSTS, MOVE_MASKS, MOVES, astar
from pierguard.world import scenes


def python_astar_rate(blocked: np.ndarray, start, goal, budget_s: float) -> float:
    """Expansions per second of a plain heapq A* with the same moves and heuristic."""
    padded = np.pad(blocked, 1, constant_values=True)
    moves = [tuple(int(v) for v in m) for m in MOVES]
    boxes = [[(a - 1, b - 1, c - 1) for a in range(3) for b in range(3) for c in range(3) if mask >> (a * 9 + b * 3 + c) & 1] for mask in MOVE_MASKS]
    goal = tuple(int(v) + 1 for v in goal)

    def h(p):
        d = sorted(abs(p[i] - goal[i]) for i in range(3))
        return math.sqrt(3) * d[0] + math.sqrt(2) * (d[1] - d[0]) + (d[2] - d[1])

    start = tuple(int(v) + 1 for v in start)
    g = {start: 0.0}
    closed = set()
    heap = [(h(start), start)]
    expansions = 0
    began = time.perf_counter()
    while heap and time.perf_counter() - began < budget_s:
        _, node = heapq.heappop(heap)
        if node in closed:
            continue
        closed.add(node)
        expansions += 1
        if node == goal:
            break
        for move, box, cost in zip(moves, boxes, MOVE_COSTS):
            if any(padded[node[0] + a, node[1] + b, node[2] + c] for a, b, c in box):
                continue
            nb = (node[0] + move[0], node[1] + move[1], node[2] + move[2])
            cand = g[node] + cost
            if nb not in closed and cand < g.get(nb, math.inf):
                g[nb] = cand
                heapq.heappush(heap, (cand + h(nb), nb))
    return expansions / (time.perf_counter() - began)


def dense_sampling_rate(blocked: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    """Segments per second of a vectorised dense-sampling check (0.1-voxel steps)."""
    steps = int(np.ceil(np.linalg.norm(b - a, axis=1).max() / 0.1)) + 1
    t = np.linspace(0.0, 1.0, steps)[None, :, None]
    began = time.perf_counter()
    points = np.floor(a[:, None, :] + t * (b - a)[:, None, :]).astype(np.int64)
    inside = np.all((points >= 0) & (points < np.array(blocked.shape)), axis=2)
    clipped = np.clip(points, 0, np.array(blocked.shape) - 1)
    hit = blocked[clipped[..., 0], clipped[..., 1], clipped[..., 2]] | ~inside
    hit.any(axis=1)
    return len(a) / (time.perf_counter() - began)


def segments(grid, blocked, count, length_m, rng):
    """Random segments of ``length_m`` metres starting at free voxel centres, voxel units."""
    free = np.argwhere(~blocked)
    a = free[rng.integers(0, len(free), count)] + 0.5
    direction = rng.normal(size=(count, 3))
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    return a, a + direction * (length_m / grid.resolution)


def median_time(fn, repeats):
    times = []
    for _ in range(repeats):
        began = time.perf_counter()
        value = fn()
        times.append(time.perf_counter() - began)
    return float(np.median(times)), value


def load_astar(path: str):
    """The ``astar`` function of another version of the A* module, loaded from its file."""
    spec = importlib.util.spec_from_file_location("astar_against", path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # its dataclass looks its module up
    spec.loader.exec_module(module)
    return module.astar


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats and segments")
    parser.add_argument("--astar-against", metavar="FILE", help="another astar.py to time on the same problems")
    args = parser.parse_args()
    other = load_astar(args.astar_against) if args.astar_against else None
    repeats = 3 if args.quick else 7
    count = 200_000 if args.quick else 1_000_000
    rng = np.random.default_rng(0)
    maps = {
        "map2 64^3 (0.5 m)": (scenes.map2(1, shape=(64, 64, 64)), 0.5),
        "random 128^3 30 % (1 m)": (scenes.random_map(1, size=128, density=0.3), 0.0),
    }
    print(f"{'map':26s} {'A* exp/s':>12s} {'python':>10s} {'ratio':>7s} {'seg/s':>12s} {'dense':>10s} {'ratio':>7s}")
    for name, (grid, clearance) in maps.items():
        problems = sample_problems(grid, 3, rng=1, hard=True, min_separation=0.5, clearance=clearance)
        blocked = problems[0].checker.inflated.occupancy
        ends = [(p.checker.inflated.world_to_index(p.start), p.checker.inflated.world_to_index(p.goal)) for p in problems]
        astar(blocked, *ends[0])
        rates = []
        for start, goal in ends:
            seconds, result = median_time(lambda: astar(blocked, start, goal), repeats)
            rates.append(result.expansions / seconds)
        expansion_rate = float(np.median(rates))
        if other is not None:
            other(blocked, *ends[0])
            other_rates = []
            for (start, goal), rate in zip(ends, rates):
                seconds, result = median_time(lambda: other(blocked, start, goal), repeats)
                assert result.expansions == astar(blocked, start, goal).expansions, "the versions expand differently"
                other_rates.append(result.expansions / seconds)
            print(f"  {name}: A* exp/s per problem {', '.join(f'{r:,.0f}' for r in rates)}; other version "
                  f"{', '.join(f'{r:,.0f}' for r in other_rates)}; median ratio {expansion_rate / np.median(other_rates):.2f}")
        python_rate = python_astar_rate(blocked, *ends[0], budget_s=3.0 if args.quick else 10.0)

        a, b = segments(grid, blocked, count, 2.0, rng)
        traversal.segments_free(blocked, a[:10], b[:10])
        seconds, _ = median_time(lambda: traversal.segments_free(blocked, a, b), repeats)
        segment_rate = count / seconds
        dense_rate = dense_sampling_rate(blocked, a[:20_000], b[:20_000])
        print(
            f"{name:26s} {expansion_rate:12,.0f} {python_rate:10,.0f} {expansion_rate / python_rate:7.0f}"
            f" {segment_rate:12,.0f} {dense_rate:10,.0f} {segment_rate / dense_rate:7.1f}"
        )


if __name__ == "__main__":
    main()
