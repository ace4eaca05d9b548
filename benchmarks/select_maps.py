"""How the two representative benchmark problems (``pierguard.bench.builtins``) were chosen.

For each family (map 1: cylinders; map 2: cylinders and piles), scene seeds 1-8 at
64^3 each give up to six hard problems (sampler seeds 0-5, 200 tries each):
straight line blocked and the planner-based optimum estimate at least 2 % above it. The chosen problem is the one
of median detour among those 48, so it is hard yet typical of its family; the rule
looks at map geometry only, never at how any planner does on it.

    python benchmarks/select_maps.py
"""

from __future__ import annotations

from pierguard.bench.reference import estimate_optimum
from pierguard.errors import PierGuardError
from pierguard.problems.generate import sample_problems
from pierguard.world import scenes

FAMILIES = {"map1": scenes.map1, "map2": scenes.map2}
SCENE_SEEDS = range(1, 9)
PROBLEM_SEEDS = range(6)


def candidates(family: str) -> list[tuple[float, int, int, object]]:
    """(detour, scene seed, problem seed, problem) of every hard candidate of ``family``."""
    found = []
    for scene_seed in SCENE_SEEDS:
        grid = FAMILIES[family](scene_seed)
        for problem_seed in PROBLEM_SEEDS:
            try:
                problem = sample_problems(grid, 1, problem_seed, hard=True, optimum=estimate_optimum)[0]
            except PierGuardError:
                continue
            detour = problem.metadata["optimum_estimate"] / problem.straight_line_distance
            found.append((detour, scene_seed, problem_seed, problem))
    return sorted(found, key=lambda item: item[0])


def main() -> None:
    for family in FAMILIES:
        found = candidates(family)
        detour, scene_seed, problem_seed, problem = found[(len(found) - 1) // 2]
        print(f"{family}: {len(found)} hard candidates, detours {found[0][0]:.4f} .. {found[-1][0]:.4f}; "
              f"median {detour:.4f} on scene seed {scene_seed}, problem seed {problem_seed}")
        print(f"  start = {[round(float(v), 4) for v in problem.start]}")
        print(f"  goal = {[round(float(v), 4) for v in problem.goal]}")
        print(f"  straight line {problem.straight_line_distance:.3f} m, estimate {problem.metadata['optimum_estimate']:.3f} m")


if __name__ == "__main__":
    main()
