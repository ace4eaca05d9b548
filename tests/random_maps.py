"""Seeded random voxel maps with a start and a goal, shared by the search tests."""

import numpy as np


def random_problems(seed: int, draws: int, sizes: tuple[int, int], max_density: float):
    """Yield ``(blocked, start, goal)`` for each of ``draws`` random maps with two free voxels.

    Each map's edges are drawn from ``sizes`` (low inclusive, high exclusive), its
    density from ``[0, max_density)``; start and goal are two distinct free voxels.
    """
    rng = np.random.default_rng(seed)
    for _ in range(draws):
        shape = tuple(int(n) for n in rng.integers(*sizes, size=3))
        blocked = rng.random(shape) < rng.uniform(0.0, max_density)
        free = np.argwhere(~blocked)
        if len(free) < 2:
            continue
        start, goal = free[rng.choice(len(free), 2, replace=False)]
        yield blocked, start, goal
