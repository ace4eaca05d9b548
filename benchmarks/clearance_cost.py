"""What the guaranteed-clearance rule costs against a centre-distance rule.

A centre-distance rule blocks a voxel when its centre lies within the clearance of a
blocked voxel's centre, and does nothing for clearances below one voxel; it lets paths
pass closer than the clearance to obstacles. The guaranteed rule
(``OccupancyGrid.inflate``) keeps the clearance from every blocked cube. On each map
family, start/goal pairs are drawn in the centre rule's largest free component
(seeded); the script reports how many stay valid and connected under the guaranteed
rule, and how the grid A* length changes on those.

    python benchmarks/clearance_cost.py
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from pierguard.search.astar import astar
from pierguard.world import scenes

PAIRS = 25
FAMILIES = {
    "map1 64^3 0.5 m": (lambda seed: scenes.map1(seed), 0.5),
    "map2 64^3 0.5 m": (lambda seed: scenes.map2(seed), 0.5),
    "demo pier 0.5 m": (lambda seed: scenes.demo_pier(), 0.5),
    "random 32^3 10 % 1 m": (lambda seed: scenes.random_map(seed, size=32, density=0.1), 0.5),
}
SEEDS = range(1, 5)


def old_rule(grid, clearance: float) -> np.ndarray:
    """The centre-distance inflation: centre-to-centre distance, nothing below one voxel."""
    if clearance < grid.resolution:
        return grid.occupancy.copy()
    return ndimage.distance_transform_edt(~grid.occupancy, sampling=grid.resolution) <= clearance + 1e-9 * grid.resolution


def pairs(blocked: np.ndarray, rng: np.random.Generator, count: int) -> list[tuple[np.ndarray, np.ndarray]]:
    labels, n = ndimage.label(~blocked)
    sizes = np.bincount(labels.reshape(-1))[1:]
    cells = np.argwhere(labels == 1 + int(np.argmax(sizes)))
    need = 0.5 * np.linalg.norm(blocked.shape)
    found = []
    while len(found) < count:
        a, b = cells[rng.choice(len(cells), 2, replace=False)]
        if np.linalg.norm(a - b) >= need:
            found.append((a, b))
    return found


def main() -> None:
    print(f"{'family':<22} {'pairs':>5} {'still valid':>11} {'still joined':>12} {'A* length new/old':>18}")
    for family, (make, clearance) in FAMILIES.items():
        total = valid = joined = 0
        ratios = []
        for seed in SEEDS:
            grid = make(seed)
            before, after = old_rule(grid, clearance), grid.inflate(clearance).occupancy
            for a, b in pairs(before, np.random.default_rng(seed), PAIRS):
                total += 1
                if after[tuple(a)] or after[tuple(b)]:
                    continue
                valid += 1
                new = astar(after, a, b)
                if not new.found:
                    continue
                joined += 1
                ratios.append(new.cost / astar(before, a, b).cost)
        ratio = f"{np.mean(ratios):.4f} (max {np.max(ratios):.4f})" if ratios else "-"
        print(f"{family:<22} {total:>5} {valid / total:>10.0%} {joined / total:>12.0%} {ratio:>18}")


if __name__ == "__main__":
    main()
