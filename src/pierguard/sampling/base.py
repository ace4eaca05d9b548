"""The sampler contract: where a tree planner draws its next random states.

Every sampler is bound to a problem and fills a buffer per call::

    sampler.fill(out, state, best_cost, best_path)

``out`` (n, 3) receives n samples in continuous voxel coordinates; ``state`` is the
run's generator (:mod:`pierguard.sampling.rng`, advanced in place); ``best_cost`` is
the best solution's length in voxels (``inf`` before the first) and ``best_path``
its vertices (m, 3) in voxels (m = 0 before the first). The tree core calls ``fill``
between chunks of iterations and again after every improvement, so a sampler sees
the current solution whenever it draws, and the core never knows which sampler it
runs. A new sampler is one subclass with ``fill`` and, for speed, a small compiled
kernel (:mod:`pierguard.sampling.kernels`), and one entry of
:data:`pierguard.sampling.registry.SAMPLERS` (whose ``warm`` calls that kernel once).

Combinators take any samplers: :class:`MixtureSampler` (a share from one, the rest
from the other; PierGuard Alg. 2), :class:`HandoverSampler` (one for a number of
samples, then the other) and :class:`InformedSampler` (only states inside
the informed set once a solution exists; Gammell et al. 2018), which asks its inner
sampler for :meth:`Sampler.fill_informed` so a sampler can intersect faster than
by rejection.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable

import numpy as np

from pierguard.problems.problem import Problem
from pierguard.sampling import kernels
from pierguard.sampling.rng import seed_state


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

    def limit_waits(self, deadline: float | None) -> None:
        """Wait for nothing past the clock reading ``deadline`` (:func:`time.perf_counter`, the end of the run's time
        budget; ``None``: no bound), passed on to :attr:`parts`. Called before :meth:`begin`."""
        for part in self.parts:
            part.limit_waits(deadline)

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


_WARMED: set[str] = set()


def _warm_kernels() -> None:
    """Call every registered sampler's kernels once on tiny arrays (:data:`~pierguard.sampling.registry.SAMPLERS`'
    ``warm``), so none is compiled while a run is timed; an entry is warmed once per process."""
    from pierguard.sampling.registry import SAMPLERS  # the registry imports every sampler, this module among them

    for name, spec in SAMPLERS.items():
        if name not in _WARMED:
            spec.warm()
            _WARMED.add(name)
