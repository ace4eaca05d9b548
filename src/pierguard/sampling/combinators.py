"""Samplers over other samplers: a mixture (PierGuard Alg. 2), a handover after a number of samples, and a
deferred sampler built on a worker thread while the trees grow."""

from __future__ import annotations

import functools
import math
import time
from collections.abc import Callable
from concurrent.futures import Future, ThreadPoolExecutor

import numpy as np

from pierguard.problems.problem import Problem
from pierguard.sampling import kernels
from pierguard.sampling.base import Sampler
from pierguard.sampling.leaves import UniformSampler


class MixtureSampler(Sampler):
    """``other`` with probability ``mu``, otherwise ``inner`` (PierGuard Alg. 2).

    Its informed intersection is the mixture of its parts' intersections with the
    same shares, so the ``mu`` share keeps covering the whole informed set. While both
    parts are uniform (before a first solution, see :attr:`Sampler.uniform_until_solved`)
    it draws no shares: its stream is then the uniform sampler's.

    Parameters
    ----------
    inner : Sampler
        Any sampler bound to the problem.
    mu : float
        Probability of a sample from ``other``, in [0, 1].
    other : Sampler, optional
        Uniform over the map by default (the paper's mixture).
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
    """The one worker thread deferred samplers build on (started once, so no run pays for starting a thread)."""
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
        self._deadline: float | None = None
        self.begin()

    def warm_up(self, state: np.ndarray) -> None:
        self.waiting.warm_up(state)

    def limit_waits(self, deadline: float | None) -> None:
        """A switch that must wait for ``make`` waits no later than ``deadline``: the run's time budget ends the wait,
        and the run ends at its next budget check having drawn from ``waiting`` meanwhile."""
        self._deadline = deadline
        self.waiting.limit_waits(deadline)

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
        if not ready and self._deadline is not None:
            try:
                self._future.result(timeout=max(0.0, self._deadline - time.perf_counter()))
            except TimeoutError:  # the budget ran out first: nothing is switched to, the run stops at its next check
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
