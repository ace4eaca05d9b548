"""Samplers: where a tree planner draws its next random states.

Every sampler is bound to a problem and fills a buffer per call::

    sampler.fill(out, state, best_cost, best_path)

``out`` (n, 3) receives n samples in continuous voxel coordinates; ``state`` is the
run's generator (:mod:`pierguard.sampling.rng`, advanced in place); ``best_cost`` is
the best solution's length in voxels (``inf`` before the first) and ``best_path``
its vertices (m, 3) in voxels (m = 0 before the first). The tree core calls ``fill``
between chunks of iterations and again after every improvement, so a sampler sees
the current solution whenever it draws, and the core never knows which sampler it
runs. A new sampler is one subclass with ``fill`` and, for speed, a small compiled
kernel (:mod:`pierguard.sampling.kernels`).

Combinators take any samplers: :class:`MixtureSampler` (a share from one, the rest
from the other; PierGuard Alg. 2), :class:`HandoverSampler` (one for a number of
samples, then the other) and :class:`InformedSampler` (only states inside
the informed set once a solution exists; Gammell et al. 2018), which asks its inner
sampler for :meth:`Sampler.fill_informed` so a sampler can intersect faster than
by rejection.
"""

from __future__ import annotations

import functools
import math
import time
from abc import ABC, abstractmethod
from collections.abc import Callable
from concurrent.futures import Future, ThreadPoolExecutor

import numpy as np

from pierguard.problems.problem import Problem
from pierguard.sampling import kernels
from pierguard.sampling.rng import seed_state
from pierguard.world.sparse import SparseVolume


class Sampler(ABC):
    """Base class: binds a problem's box and end points in voxel coordinates."""

    name = "sampler"

    @property
    def uniform_until_solved(self) -> bool:
        """Whether the sampler draws :class:`UniformSampler`'s samples, from the same generator state, until a first
        solution exists (a mixture of such samplers then draws no shares and follows the same stream). A leaf
        sampler sets it as a class attribute; a combinator has it when all its :attr:`parts` do."""
        return bool(self.parts) and all(part.uniform_until_solved for part in self.parts)

    @property
    def ignores_solution(self) -> bool:
        """Whether :meth:`fill` never reads ``best_cost`` or ``best_path``: the run then keeps a filled buffer
        across improvements instead of drawing again, and the samples are one stream of the generator. A leaf
        sampler sets it as a class attribute; a combinator has it when all its :attr:`parts` do."""
        return bool(self.parts) and all(part.ignores_solution for part in self.parts)

    def __init__(self, problem: Problem) -> None:
        grid = problem.grid
        self.problem = problem
        self.lo = np.zeros(3)
        self.hi = np.array(grid.shape, dtype=np.float64)
        self.start = grid.world_to_voxel(problem.start)
        self.goal = grid.world_to_voxel(problem.goal)

    @abstractmethod
    def fill(self, out: np.ndarray, state: np.ndarray, best_cost: float, best_path: np.ndarray) -> None:
        """Write ``len(out)`` samples (voxel coordinates) into ``out`` (n, 3); see the module notes."""

    def fill_informed(self, out: np.ndarray, state: np.ndarray, best_cost: float, best_path: np.ndarray) -> None:
        """Like :meth:`fill`, keeping only samples inside the informed set of ``best_cost`` (finite).

        By rejection, :data:`~pierguard.sampling.kernels.TRIES` rounds at most; what
        is still missing then comes from the informed set directly.
        """
        self._by_rejection(out, state, best_cost, lambda buffer: self.fill(buffer, state, best_cost, best_path))

    def _by_rejection(self, out: np.ndarray, state: np.ndarray, best_cost: float,
                      draw: Callable[[np.ndarray], None]) -> None:
        """Fill ``out`` with the samples ``draw(buffer)`` puts inside the informed set of ``best_cost``."""
        scratch = np.empty_like(out)
        m = 0
        for _ in range(kernels.TRIES):
            rest = scratch[: len(out) - m]
            draw(rest)
            m = kernels.keep_informed(rest, self.start, self.goal, best_cost, out, m)
            if m == len(out):
                return
        kernels.fill_spheroid(out[m:], state, self.start, self.goal, best_cost, self.lo, self.hi)

    def warm_up(self, state: np.ndarray) -> None:
        """Compile (or load) the kernels a run will call: fills before and after a first solution from ``state``
        (pass a copy; it is advanced)."""
        _warm_kernels()
        out = np.zeros((2, 3))
        path = np.stack([self.start, self.goal])
        self.fill(out, state, np.inf, path[:0])
        self.fill(out, state, 1.5 * float(np.linalg.norm(self.goal - self.start)) + 2.0, path)

    @property
    def parts(self) -> tuple[Sampler, ...]:
        """The samplers this one draws from (a combinator's; none by default)."""
        return ()

    def begin(self) -> None:
        """Called when the run's clock starts (before the first :meth:`fill`); passed on to :attr:`parts`."""
        for part in self.parts:
            part.begin()

    def finish(self) -> dict:
        """Called when the run ends; what the sampler has to report (its :attr:`parts`' reports by default)."""
        report: dict = {}
        for part in self.parts:
            report.update(part.finish())
        return report

    def sample(self, rng: int | np.random.Generator | None, best_cost: float = np.inf,
               best_path: np.ndarray | None = None) -> np.ndarray:
        """One sample in metres, shape (3,), for a best solution of ``best_cost`` metres through ``best_path`` (m, 3) metres."""
        grid = self.problem.grid
        path = np.zeros((0, 3)) if best_path is None else grid.world_to_voxel(np.asarray(best_path, dtype=np.float64))
        out = np.empty((1, 3))
        self.fill(out, seed_state(rng), float(best_cost) / grid.resolution, path)
        return grid.origin + grid.resolution * out[0]


@functools.cache
def _warm_kernels() -> None:
    """Call every sampling kernel once on tiny arrays, so none is compiled while a run is timed."""
    state, lo, hi = seed_state(0), np.zeros(3), np.ones(3)
    out, f1, f2 = np.zeros((1, 3)), np.zeros(3), np.full(3, 0.5)
    path = np.stack([f1, f2, hi])
    kernels.fill_uniform(out, state, lo, hi)
    kernels.fill_spheroid(out, state, f1, f2, 1.0, lo, hi)
    kernels.fill_tube(out, state, path, 3, 1.0, lo, hi)
    kernels.fill_beacons(out, state, f1, hi, 3.0, path, 3, lo, hi)
    kernels.fill_region(out, state, np.ones(1), kernels.guide_table(np.ones(1)), np.zeros((1, 3), np.int64))
    pick = np.zeros(1, np.bool_)
    kernels.choose(state, 0.5, pick)
    kernels.scatter(out, pick, out, out)
    kernels.keep_informed(out, f1, f2, 1.0, out, 0)
    kernels.cull_near_spheroid(np.zeros((1, 3), np.int64), np.ones(1), f1, f2, 1.0)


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
            raise ValueError(f"region volume has shape {volume.shape}, the map {problem.grid.shape}")
        if volume.dtype.kind not in "biuf":
            raise ValueError(f"region volume must hold numbers, got dtype {volume.dtype}")
        if volume.dtype != np.float32:  # one compiled kernel for the network's float32, one for the rest
            volume = volume.astype(np.float64, copy=False)
        self.cells, self.weights, bad = kernels.weighted_cells(np.ascontiguousarray(volume), problem.checker.blocked)
        if bad:
            raise ValueError("region volume must be finite and non-negative")
        self._finish(power)

    @staticmethod
    def _sparse(problem: Problem, volume: SparseVolume) -> tuple[np.ndarray, np.ndarray]:
        if tuple(volume.shape) != tuple(problem.grid.shape):
            raise ValueError(f"region volume has shape {volume.shape}, the map {problem.grid.shape}")
        weights = np.asarray(volume.weights, dtype=np.float64)
        if not np.all(np.isfinite(weights)) or np.any(weights < 0):
            raise ValueError("region volume must be finite and non-negative")
        keep = (weights > 0) & ~problem.checker.blocked.reshape(-1)[volume.flat]
        return volume.cells[keep], weights[keep]

    def _finish(self, power: float) -> None:
        if len(self.cells) == 0:
            raise ValueError("region volume has no weight in free space")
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


class MixtureSampler(Sampler):
    """``other`` with probability ``mu``, otherwise ``inner`` (PierGuard Alg. 2).

    Parameters
    ----------
    inner : Sampler
        Any sampler bound to the problem.
    mu : float
        Probability of a sample from ``other``, in [0, 1].
    other : Sampler, optional
        Uniform over the map by default (the paper's mixture).

    Its informed intersection is the mixture of its parts' intersections with the
    same shares, so the ``mu`` share keeps covering the whole informed set. While both
    parts are uniform (before a first solution, see :attr:`Sampler.uniform_until_solved`)
    it draws no shares: its stream is then the uniform sampler's.
    """

    name = "mixture"

    def __init__(self, inner: Sampler, mu: float, other: Sampler | None = None) -> None:
        super().__init__(inner.problem)
        if not 0.0 <= float(mu) <= 1.0:
            raise ValueError(f"mu must lie in [0, 1], got {mu}")
        self.inner = inner
        self.mu = float(mu)
        self.other = other if other is not None else UniformSampler(inner.problem)

    def _split(self, out, state, best_cost, best_path, informed):
        pick = np.empty(len(out), np.bool_)
        k = kernels.choose(state, self.mu, pick)
        first, second = np.empty((k, 3)), np.empty((len(out) - k, 3))
        for part, buffer in ((self.other, first), (self.inner, second)):
            if len(buffer):
                (part.fill_informed if informed else part.fill)(buffer, state, best_cost, best_path)
        kernels.scatter(out, pick, first, second)

    @property
    def parts(self) -> tuple[Sampler, ...]:
        return (self.inner, self.other)

    def fill(self, out, state, best_cost, best_path):
        if not math.isfinite(best_cost) and self.uniform_until_solved:
            kernels.fill_uniform(out, state, self.lo, self.hi)
            return
        self._split(out, state, best_cost, best_path, informed=False)

    def fill_informed(self, out, state, best_cost, best_path):
        self._split(out, state, best_cost, best_path, informed=True)


class HandoverSampler(Sampler):
    """``first`` for its first ``after`` samples, then ``then`` for the rest of the run.

    PierGuard hands its region's share to GuILD's local subsets this way, so a region
    that holds the trees in the wrong class of paths cannot hold them there for the
    rest of the run (``benchmarks/RESULTS.md`` measures it). The switch comes at a
    fill boundary: the first fill that starts once ``after`` samples were drawn is
    ``then``'s. The count starts at construction and again at :meth:`begin`.

    Parameters
    ----------
    first, then : Sampler
        Bound to the same problem.
    after : int
        Samples drawn from ``first`` (at least; the fill that reaches the count ends
        with ``first``). 0 draws from ``then`` only.
    """

    name = "handover"

    def __init__(self, first: Sampler, then: Sampler, after: int) -> None:
        super().__init__(first.problem)
        if after < 0:
            raise ValueError(f"after must be non-negative, got {after}")
        self.first, self.then, self.after = first, then, int(after)
        self.drawn = 0

    @property
    def parts(self) -> tuple[Sampler, ...]:
        return (self.first, self.then)

    def warm_up(self, state: np.ndarray) -> None:
        self.first.warm_up(state)
        self.then.warm_up(state)

    def begin(self) -> None:
        self.drawn = 0
        super().begin()

    def _current(self, n: int) -> Sampler:
        part = self.first if self.drawn < self.after else self.then
        self.drawn += n
        return part

    def fill(self, out, state, best_cost, best_path):
        self._current(len(out)).fill(out, state, best_cost, best_path)

    def fill_informed(self, out, state, best_cost, best_path):
        self._current(len(out)).fill_informed(out, state, best_cost, best_path)


@functools.cache
def _worker() -> ThreadPoolExecutor:
    """The one worker thread deferred samplers build on (started once; a thread costs ~0.2 ms to start)."""
    return ThreadPoolExecutor(max_workers=1, thread_name_prefix="pierguard-deferred")


class DeferredSampler(Sampler):
    """``waiting`` until the sampler that ``make`` builds on a worker thread is ready, then that one.

    This lets an expensive sampler (the network's heuristic region) be computed while
    the trees already grow. The build starts at the first fill after a first solution
    exists or ``start_after`` samples were drawn, whichever comes first, so it does not
    compete with the search for the first solution on an easy problem (two cores).

    Parameters
    ----------
    problem : Problem
    make : callable
        ``make() -> Sampler``, run on a worker thread; what it raises is raised by the
        fill that switches.
    waiting : Sampler
        Drawn from until the switch.
    start_after : int
        Samples after which the build starts even without a solution (0: at once).
    switch_after : int, optional
        Switch at the first fill after this many samples, waiting for ``make`` if it
        is not done then: the run is then fixed by its seed. By default switch at the
        first fill after ``make`` finished, which depends on the machine's speed;
        :meth:`finish` reports the sample count at which that happened, and passing
        it back as ``switch_after`` replays the run exactly.
    """

    name = "deferred"

    def __init__(self, problem: Problem, make: Callable[[], Sampler], waiting: Sampler, start_after: int = 2000,
                 switch_after: int | None = None) -> None:
        super().__init__(problem)
        if start_after < 0 or (switch_after is not None and switch_after < 0):
            raise ValueError(f"start_after and switch_after must be non-negative, got {start_after}, {switch_after}")
        self.make, self.waiting = make, waiting
        self.start_after, self.switch_after = start_after, switch_after
        self.begin()

    def warm_up(self, state: np.ndarray) -> None:
        self.waiting.warm_up(state)

    def begin(self) -> None:
        self.active: Sampler | None = None
        self._future: Future | None = None
        self._drawn, self._report = 0, {}
        self._began = time.perf_counter()
        self.waiting.begin()

    def _build(self) -> tuple[Sampler, float, float]:
        began = time.perf_counter()
        return self.make(), began - self._began, time.perf_counter() - began

    def _current(self, best_cost: float) -> Sampler:
        if self.active is not None:
            return self.active
        if self._future is None and (math.isfinite(best_cost) or self._drawn >= self.start_after):
            self._future = _worker().submit(self._build)
        if self._future is None:
            return self.waiting
        ready = self._future.done()
        if (self.switch_after is None and not ready) or (self.switch_after is not None and self._drawn < self.switch_after):
            return self.waiting
        self.active = self._future.result()[0]
        self._report = {"deferred_samples": self._drawn, "deferred_ready_s": time.perf_counter() - self._began,
                        "deferred_waited": not ready}
        return self.active

    def fill(self, out, state, best_cost, best_path):
        self._current(best_cost).fill(out, state, best_cost, best_path)
        self._drawn += len(out)

    def fill_informed(self, out, state, best_cost, best_path):
        self._current(best_cost).fill_informed(out, state, best_cost, best_path)
        self._drawn += len(out)

    def finish(self) -> dict:
        """``deferred_started_s`` and ``deferred_build_s`` (clock start to the build's start, and its duration) once
        the build started, and ``deferred_samples`` (drawn before the switch), ``deferred_ready_s`` (clock start to the
        switch) and ``deferred_waited`` once it switched. A build still running is waited for, so no work is left
        behind; what it raised is raised here when the run never switched."""
        report = self.waiting.finish()
        if self._future is None:
            return report
        _, started, build_s = self._future.result()
        if self.active is not None:
            report.update(self.active.finish())
        return {**report, "deferred_started_s": started, "deferred_build_s": build_s, **self._report}
