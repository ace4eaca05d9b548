"""The leaf samplers: uniform, informed, cylinder, GuILD beacons and a heuristic region."""

from __future__ import annotations

import math

import numpy as np

from pierguard.errors import InputError
from pierguard.problems.problem import Problem
from pierguard.sampling import kernels
from pierguard.sampling.base import Sampler
from pierguard.world.sparse import SparseVolume


class UniformSampler(Sampler):
    """Uniform over the map's box (Karaman & Frazzoli 2011); its informed intersection is drawn directly."""

    name = "uniform"
    uniform_until_solved = True
    ignores_solution = True

    def fill(self, out, state, best_cost, best_path):
        kernels.fill_uniform(out, state, self.lo, self.hi)

    def fill_informed(self, out, state, best_cost, best_path):
        kernels.fill_spheroid(out, state, self.start, self.goal, best_cost, self.lo, self.hi)


class InformedSampler(Sampler):
    """The informed set of the current solution (Gammell, Barfoot & Srinivasa 2018).

    Before the first solution it is ``inner``; after, ``inner`` kept inside the
    prolate spheroid with foci at start and goal and diameter ``best_cost``. Without
    ``inner`` the spheroid (intersected with the map's box) is sampled directly:
    Informed RRT*'s sampler.

    Parameters
    ----------
    problem : Problem
    inner : Sampler, optional
        Any sampler bound to the same problem (uniform over the map by default).
    """

    name = "informed"

    def __init__(self, problem: Problem, inner: Sampler | None = None) -> None:
        super().__init__(problem)
        self.inner = inner if inner is not None else UniformSampler(problem)

    ignores_solution = False
    """It reads ``best_cost`` whatever its inner sampler does."""

    @property
    def parts(self) -> tuple[Sampler, ...]:
        return (self.inner,)

    def fill(self, out, state, best_cost, best_path):
        if math.isfinite(best_cost):
            self.inner.fill_informed(out, state, best_cost, best_path)
        else:
            self.inner.fill(out, state, best_cost, best_path)

    def fill_informed(self, out, state, best_cost, best_path):
        self.inner.fill_informed(out, state, best_cost, best_path)


class CylinderSampler(Sampler):
    """A tube around the current solution that shrinks with its cost (after Yu et al. 2023, Cyl-iRRT*).

    The tube's radius is ``tube_scale * sqrt(c_best^2 - c_min^2)`` voxels, at least one
    voxel, with ``c_min`` the start-goal distance: half the informed set's minor
    diameter by default. Uniform until the first solution.
    """

    name = "cylinder"
    uniform_until_solved = True

    def __init__(self, problem: Problem, tube_scale: float = 0.5) -> None:
        super().__init__(problem)
        if not float(tube_scale) > 0:
            raise ValueError(f"tube_scale must be positive, got {tube_scale}")
        self.tube_scale = float(tube_scale)

    def fill(self, out, state, best_cost, best_path):
        if not math.isfinite(best_cost) or len(best_path) < 2:
            kernels.fill_uniform(out, state, self.lo, self.hi)
            return
        d = float(np.linalg.norm(self.goal - self.start))
        radius = max(1.0, self.tube_scale * np.sqrt(max(best_cost * best_cost - d * d, 0.0)))
        kernels.fill_tube(out, state, best_path, len(best_path), radius, self.lo, self.hi)


class GuildSampler(Sampler):
    """Guided incremental local densification with beacons (Scalise et al. 2023, GuILD).

    A beacon is drawn from the current solution's interior vertices; the sample comes
    from the start-beacon or beacon-goal local informed set, in proportion to their
    volumes. Uniform until the first solution.
    """

    name = "guild"
    uniform_until_solved = True

    def fill(self, out, state, best_cost, best_path):
        if not math.isfinite(best_cost):
            kernels.fill_uniform(out, state, self.lo, self.hi)
            return
        kernels.fill_beacons(out, state, self.start, self.goal, best_cost, best_path, len(best_path), self.lo, self.hi)


class RegionSampler(Sampler):
    """Samples a probability volume: a voxel in proportion to its value (to the power ``power``), then uniform
    inside.

    Only the voxels with weight are kept: the CDF and its voxel list are as long as
    the region (a few per cent of the map), not the map. Its informed intersection
    first drops the voxels that cannot meet the informed set (once per cost, from the
    previous cost's voxels, since a cheaper solution's set lies inside the last one's), so
    late in a run, when that set is thin, few draws are rejected and culling is cheap.

    Parameters
    ----------
    problem : Problem
        The problem; ``volume`` must have its grid's shape.
    volume : ndarray of float, shape (nx, ny, nz)
        Non-negative weights, e.g. a heuristic network's probabilities; voxels blocked
        in the inflated map are dropped.
    power : float
        A voxel of weight ``w > 0`` is drawn in proportion to ``w ** power``: 1 (the
        default) samples the volume as given (PierGuard Alg. 2), a larger power crowds
        the samples where the weights are highest, 0 draws the region's voxels alike.
    """

    name = "region"

    def __init__(self, problem: Problem, volume: np.ndarray, power: float = 1.0) -> None:
        super().__init__(problem)
        power = float(power)
        if not 0.0 <= power < np.inf:
            raise ValueError(f"region power must be finite and non-negative, got {power}")
        if isinstance(volume, SparseVolume):
            self.cells, self.weights = self._sparse(problem, volume)
            self._finish(power)
            return
        volume = np.asarray(volume)
        if volume.shape != problem.grid.shape:
            raise InputError(f"region volume has shape {volume.shape}, the map {problem.grid.shape}")
        if volume.dtype.kind not in "biuf":
            raise ValueError(f"region volume must hold numbers, got dtype {volume.dtype}")
        if volume.dtype != np.float32:  # one compiled kernel for the network's float32, one for the rest
            volume = volume.astype(np.float64, copy=False)
        self.cells, self.weights, bad = kernels.weighted_cells(np.ascontiguousarray(volume), problem.checker.blocked)
        if bad:
            raise InputError("region volume must be finite and non-negative")
        self._finish(power)

    @staticmethod
    def _sparse(problem: Problem, volume: SparseVolume) -> tuple[np.ndarray, np.ndarray]:
        if tuple(volume.shape) != tuple(problem.grid.shape):
            raise InputError(f"region volume has shape {volume.shape}, the map {problem.grid.shape}")
        weights = np.asarray(volume.weights, dtype=np.float64)
        if not np.all(np.isfinite(weights)) or np.any(weights < 0):
            raise InputError("region volume must be finite and non-negative")
        keep = (weights > 0) & ~problem.checker.blocked.reshape(-1)[volume.flat]
        return volume.cells[keep], weights[keep]

    def _finish(self, power: float) -> None:
        if len(self.cells) == 0:
            raise InputError("the heuristic region has no weight in free water")
        if power != 1.0:
            with np.errstate(over="ignore", under="ignore"):
                self.weights = self.weights ** power
            if not np.all(np.isfinite(self.weights)) or self.weights.sum() == 0.0:
                raise ValueError(f"region volume to the power {power} has weights that are not finite or all zero")
        self.cdf = np.cumsum(self.weights)
        self.guide = kernels.guide_table(self.cdf)
        self._culled: tuple[float, np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None = None

    def fill(self, out, state, best_cost, best_path):
        kernels.fill_region(out, state, self.cdf, self.guide, self.cells)

    def fill_informed(self, out, state, best_cost, best_path):
        culled = self._culled
        if culled is None or culled[0] != best_cost:
            # A cheaper solution's informed set lies inside the last one's: cull from the last cut when it is wider.
            wider = culled is not None and culled[0] > best_cost
            cells, weights = (culled[2], culled[3]) if wider else (self.cells, self.weights)
            cells, weights, cdf = kernels.cull_near_spheroid(cells, weights, self.start, self.goal, best_cost)
            guide = kernels.guide_table(cdf) if len(cdf) else cdf.astype(np.int64)
            self._culled = culled = (best_cost, cdf, cells, weights, guide)
        _, cdf, cells, _, guide = culled
        if len(cells) == 0:
            kernels.fill_spheroid(out, state, self.start, self.goal, best_cost, self.lo, self.hi)
            return
        self._by_rejection(out, state, best_cost, lambda buffer: kernels.fill_region(buffer, state, cdf, guide, cells))
