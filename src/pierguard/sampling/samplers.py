"""Samplers: where a tree planner draws its next random state.

Every sampler is bound to a problem and follows one contract::

    sampler.sample(rng, best_cost, best_path=None) -> ndarray (3,)   # metres

``best_cost`` is the length in metres of the best solution so far (``inf`` before
the first) and ``best_path`` its vertices, shape (m, 3) metres, which the
solution-shaped samplers (cylinder, GuILD) need. The compiled planners read the
same sampler through :meth:`Sampler.spec`, so both paths run one kernel.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, field

import numpy as np

from pierguard.problems.problem import Problem
from pierguard.sampling import kernels
from pierguard.sampling.rng import seed_state

@dataclass(frozen=True)
class SamplerSpec:
    """What the compiled loop needs: kernel ``kind``, uniform share ``mu``, region CDF and voxels, tube scale."""

    kind: int
    mu: float = 0.0
    cdf: np.ndarray = field(default_factory=lambda: np.zeros(1))
    cells: np.ndarray = field(default_factory=lambda: np.zeros((1, 3), np.int64))
    tube_scale: float = 0.5


class Sampler(ABC):
    """Base class: binds a problem's box and end points in voxel coordinates."""

    name = "sampler"

    def __init__(self, problem: Problem) -> None:
        grid = problem.grid
        self.problem = problem
        self.lo = np.zeros(3)
        self.hi = np.array(grid.shape, dtype=np.float64)
        self.start = grid.world_to_voxel(problem.start)
        self.goal = grid.world_to_voxel(problem.goal)

    @abstractmethod
    def spec(self) -> SamplerSpec:
        """The kernel parameters of this sampler."""

    def sample(self, rng: int | np.random.Generator | None, best_cost: float = np.inf, best_path: np.ndarray | None = None) -> np.ndarray:
        """One sample in metres, shape (3,); see the module notes for the arguments."""
        grid = self.problem.grid
        spec = self.spec()
        path = np.zeros((2, 3)) if best_path is None else grid.world_to_voxel(np.asarray(best_path, dtype=np.float64))
        point = kernels.draw(
            spec.kind, spec.mu, seed_state(rng), self.lo, self.hi, self.start, self.goal,
            float(best_cost) / grid.resolution, path, len(path) if best_path is not None else 0,
            spec.cdf, spec.cells, spec.tube_scale,
        )
        return grid.origin + grid.resolution * point


class UniformSampler(Sampler):
    """Uniform over the map's box (Karaman & Frazzoli 2011)."""

    name = "uniform"

    def spec(self) -> SamplerSpec:
        return SamplerSpec(kernels.UNIFORM)


class InformedSampler(Sampler):
    """Direct sampling of the L2-informed set, a prolate hyperspheroid (Gammell et al. 2018).

    Uniform until the first solution; then the spheroid with foci at start and goal
    and diameter ``best_cost``, intersected with the map's box.
    """

    name = "informed"

    def spec(self) -> SamplerSpec:
        return SamplerSpec(kernels.INFORMED)


class CylinderSampler(Sampler):
    """A tube around the current solution that shrinks with its cost (after Yu et al. 2023, Cyl-iRRT*).

    The tube's radius is ``tube_scale * sqrt(c_best^2 - c_min^2)`` voxels, at least one
    voxel, with ``c_min`` the start-goal distance: half the informed set's minor
    diameter by default. Uniform until the first solution.
    """

    name = "cylinder"

    def __init__(self, problem: Problem, tube_scale: float = 0.5) -> None:
        super().__init__(problem)
        self.tube_scale = float(tube_scale)

    def spec(self) -> SamplerSpec:
        return SamplerSpec(kernels.CYLINDER, tube_scale=self.tube_scale)


class GuildSampler(Sampler):
    """Guided incremental local densification with beacons (Scalise et al. 2023, GuILD).

    A beacon is drawn from the current solution's interior vertices; the sample comes
    from the start-beacon or beacon-goal local informed set, in proportion to their
    volumes. Uniform until the first solution.
    """

    name = "guild"

    def spec(self) -> SamplerSpec:
        return SamplerSpec(kernels.GUILD)


class RegionSampler(Sampler):
    """Samples a probability volume: a voxel in proportion to its value, then uniform inside.

    Only the voxels with weight are kept: the CDF and its voxel list are as long as
    the region (a few per cent of the map), not the map.

    Parameters
    ----------
    problem : Problem
        The problem; ``volume`` must have its grid's shape.
    volume : ndarray of float, shape (nx, ny, nz)
        Non-negative weights, e.g. a heuristic network's probabilities; voxels blocked
        in the inflated map are dropped.
    informed : bool
        Once a solution exists, keep only samples inside its informed set (the prolate
        spheroid of Gammell et al. 2018), which holds every state that can improve it;
        a mixture's uniform share is then drawn from that set too.
    """

    name = "region"

    def __init__(self, problem: Problem, volume: np.ndarray, informed: bool = False) -> None:
        super().__init__(problem)
        self.informed = bool(informed)
        volume = np.asarray(volume, dtype=np.float64)
        if volume.shape != problem.grid.shape:
            raise ValueError(f"region volume has shape {volume.shape}, the map {problem.grid.shape}")
        if not np.all(np.isfinite(volume)) or np.any(volume < 0):
            raise ValueError("region volume must be finite and non-negative")
        weights = np.where(problem.checker.blocked, 0.0, volume)
        self.cells = np.argwhere(weights > 0)
        if len(self.cells) == 0:
            raise ValueError("region volume has no weight in free space")
        self.cdf = np.cumsum(weights[tuple(self.cells.T)])

    def spec(self) -> SamplerSpec:
        return SamplerSpec(kernels.INFORMED_REGION if self.informed else kernels.REGION, cdf=self.cdf, cells=self.cells)


class MixtureSampler(Sampler):
    """Uniform with probability ``mu``, otherwise ``inner`` (PierGuard Alg. 2).

    Parameters
    ----------
    inner : Sampler
        Any non-mixture sampler bound to the same problem.
    mu : float
        Probability of a uniform sample, in [0, 1].
    """

    name = "mixture"

    def __init__(self, inner: Sampler, mu: float) -> None:
        super().__init__(inner.problem)
        if isinstance(inner, MixtureSampler):
            raise ValueError("a mixture's inner sampler cannot be another mixture")
        if not 0.0 <= float(mu) <= 1.0:
            raise ValueError(f"mu must lie in [0, 1], got {mu}")
        self.inner = inner
        self.mu = float(mu)

    def spec(self) -> SamplerSpec:
        inner = self.inner.spec()
        return SamplerSpec(inner.kind, self.mu, inner.cdf, inner.cells, inner.tube_scale)
