"""How much of the best paths the network's pooled input blocks, and which way round it leads.

Run: ``python benchmarks/pooled_input.py``.

The network sees each map block-max pooled to its cube
(:func:`pierguard.heuristic.encoding.encode`): a network voxel is blocked when any map
voxel of its block is. For every problem of the paper and generalisation suites this
prints the share of the voxels of the grid A* path and of the Lazy Theta* path whose
block is blocked in that input, and how far (Hausdorff, metres) the shortest path of
the pooled map, read back at its blocks' centres, lies from each of the two: where the
two full-map paths go different ways round an obstacle, this says which way the
network's input points.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from scipy.spatial.distance import directed_hausdorff

from pierguard.bench.suite import Suite
from pierguard.search import astar, lazy_theta
from pierguard.world.arrays import network_index, pool_max

SUITES = Path(__file__).parent / "suites"
GRID = 32
"""The shipped model's cube."""


def hausdorff(a: np.ndarray, b: np.ndarray) -> float:
    """Symmetric Hausdorff distance between point sets ``a`` (n, 3) and ``b`` (m, 3)."""
    return max(directed_hausdorff(a, b)[0], directed_hausdorff(b, a)[0])


def main() -> None:
    print(f"{'problem':16s} {'A* blocked':>10s} {'theta blocked':>13s} {'pooled to A*':>12s} "
          f"{'pooled to theta':>15s} {'A* to theta':>11s}")
    for name in ("paper", "generalisation"):
        for problem in Suite.load(SUITES / f"{name}.toml").problems():
            blocked, inflated = problem.checker.blocked, problem.checker.inflated
            start, goal = inflated.voxel_of(problem.start), inflated.voxel_of(problem.goal)
            pooled = pool_max(blocked, (GRID,) * 3)
            blocks = [network_index(np.arange(n), n, GRID) for n in blocked.shape]

            def block_of(voxels: np.ndarray) -> tuple[np.ndarray, ...]:
                return tuple(b[v] for b, v in zip(blocks, np.asarray(voxels).T))

            grid_path = astar(blocked, start, goal).path
            theta_path = lazy_theta(blocked, start, goal).voxels(blocked)
            shares = [f"{pooled[block_of(p)].mean():10.2f}" for p in (grid_path, theta_path)]
            ends = [tuple(int(b[i]) for b, i in zip(blocks, v)) for v in (start, goal)]
            found = None if pooled[ends[0]] or pooled[ends[1]] else astar(pooled, *ends)
            if found is None or not found.found:
                why = "an end's block is blocked" if found is None else "no path"
                print(f"{problem.name:16s} {shares[0]} {shares[1]:>13s}   pooled map: {why}")
                continue
            scale = np.asarray(blocked.shape) / GRID * inflated.resolution
            back = (found.path + 0.5) * scale - 0.5 * inflated.resolution
            full = [p * inflated.resolution for p in (grid_path, theta_path)]
            print(f"{problem.name:16s} {shares[0]} {shares[1]:>13s} {hausdorff(back, full[0]):10.1f} m "
                  f"{hausdorff(back, full[1]):13.1f} m {hausdorff(full[0], full[1]):9.1f} m", flush=True)


if __name__ == "__main__":
    main()
