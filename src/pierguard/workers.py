"""Worker processes for the long jobs: local processes, or Ray workers on a cluster, behind one interface.

``dataset build``, ``bench``, ``ablation`` and ``simulate --runs`` hand their pieces
of work (a shard, a run, a loss variant, a flight) to :class:`Workers`. Each piece is a
pure function of its arguments and its seed, and the caller writes every file from
the results as they return, so the same seeds give the same bytes whether the
pieces ran inline, on local processes or on Ray (Moritz et al., OSDI 2018) through
its own multiprocessing API (``ray.util.multiprocessing.Pool``).

``ray`` is ``None`` (local processes), ``"local"`` (start a Ray instance on this
machine with ``jobs`` CPUs, shut down afterwards), ``"auto"`` (the cluster this
machine belongs to) or an address, ``host:port`` of a head node or ``ray://host:port``
of a Ray client server; an address is first probed, so one that does not answer is a
one-line error, not a long wait.
"""

from __future__ import annotations

import os
import socket
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import ProcessPoolExecutor, as_completed
from multiprocessing import get_context

from pierguard.errors import PierGuardError

PROBE_SECONDS = 3.0
"""How long an address may take to accept a connection before it is reported as not answering."""
PASSED_ENVIRONMENT = ("PIERGUARD_", "NUMBA_CACHE_DIR", "OMP_NUM_THREADS")
"""Environment variables (prefixes) a Ray worker gets from the command that started the job."""


class RayError(PierGuardError):
    """A Ray address that cannot be used."""


def _probe(address: str) -> None:
    """Raise :class:`RayError` unless something accepts a TCP connection at ``address`` (``[ray://]host:port``)."""
    where = address.removeprefix("ray://")
    host, _, port = where.rpartition(":")
    if not host or not port.isdigit():
        raise RayError(f"--ray {address}: write 'local', 'auto', HOST:PORT or ray://HOST:PORT")
    try:
        with socket.create_connection((host, int(port)), timeout=PROBE_SECONDS):
            return
    except OSError as exc:
        raise RayError(f"--ray {address}: no Ray cluster answers there ({exc.strerror or exc})") from None


def check_ray(address: str | None) -> str | None:
    """``address`` when Ray can be used there, else a :class:`RayError`: Ray must be installed, and a cluster's
    address must answer (this connects to it; :class:`Workers` then uses that connection).

    Run before any work starts, so that a bad ``--ray`` costs nothing and writes nothing.
    """
    if address is None:
        return None
    address = address.strip()
    try:
        import ray
    except ModuleNotFoundError:
        raise RayError("--ray needs Ray: pip install 'pierguard[ray]'") from None
    if address != "local" and not ray.is_initialized():
        _connect(ray, address)  # probes first
    elif address not in ("local", "auto"):
        _probe(address)
    return address


def _connect(ray, address: str) -> None:
    if address != "auto":
        _probe(address)
    try:
        ray.init(address=address, log_to_driver=False, runtime_env={"env_vars": _environment()}, configure_logging=False)
    except (ConnectionError, RuntimeError, ValueError) as exc:
        raise RayError(f"--ray {address}: {str(exc).splitlines()[0] if str(exc) else 'cannot connect'}") from None


def _environment() -> dict[str, str]:
    return {k: v for k, v in os.environ.items() if any(k.startswith(p) for p in PASSED_ENVIRONMENT)}


class Workers:
    """Run one function over many arguments on ``jobs`` workers.

    Parameters
    ----------
    jobs : int or None
        Workers (1: inline, in this process, unless ``ray`` is given; None: every local core, or every CPU of the
        Ray cluster).
    ray : str, optional
        Where Ray runs (see the module notes); None for local processes.
    spawn : bool
        Start local processes fresh (``spawn``) instead of forking this one.
    initializer : callable, optional
        Called with ``initargs`` once in each worker before its first piece (inline: once here).
    initargs : tuple
    """

    def __init__(self, jobs: int | None, ray: str | None = None, *, spawn: bool = False,
                 initializer: Callable | None = None, initargs: tuple = ()) -> None:
        if jobs is None and ray is None:
            jobs = os.cpu_count() or 1
        self.jobs, self.ray, self.spawn = (None if jobs is None else max(1, int(jobs))), ray, spawn
        self.initializer, self.initargs = initializer, initargs
        self._pool = None
        self._started_ray = False

    def __enter__(self) -> Workers:
        if self.ray is not None:
            self._pool = self._ray_pool()
        elif self.jobs is not None and self.jobs > 1:
            self._pool = ProcessPoolExecutor(self.jobs, mp_context=get_context("spawn") if self.spawn else None,
                                             initializer=self.initializer, initargs=self.initargs)
        elif self.initializer is not None:
            self.initializer(*self.initargs)
        return self

    def __exit__(self, *exc) -> None:
        if self.ray is not None and self._pool is not None:
            self._pool.terminate()
            if self._started_ray:
                import ray

                ray.shutdown()
        elif self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
        self._pool = None

    def _ray_pool(self):
        try:
            import ray
            from ray.util.multiprocessing import Pool
        except ModuleNotFoundError:
            raise RayError("--ray needs Ray: pip install 'pierguard[ray]'") from None
        runtime_env = {"env_vars": _environment()}
        if not ray.is_initialized():
            if self.ray == "local":
                ray.init(num_cpus=self.jobs or os.cpu_count() or 1, include_dashboard=False, log_to_driver=False, runtime_env=runtime_env,
                         configure_logging=False)
            else:
                _connect(ray, self.ray)
            self._started_ray = True
        return Pool(processes=self.jobs, initializer=self.initializer, initargs=self.initargs)

    def imap(self, function: Callable, items: Iterable) -> Iterator:
        """``function(item)`` for each item, in the items' order, each yielded as soon as it and those before it end."""
        return self._results(function, list(items), ordered=True)

    def imap_unordered(self, function: Callable, items: Iterable) -> Iterator:
        """``function(item)`` for each item, yielded in the order they end."""
        return self._results(function, list(items), ordered=False)

    def _results(self, function: Callable, items: list, ordered: bool) -> Iterator:
        if self._pool is None:
            return map(function, items)
        if self.ray is not None:
            run = self._pool.imap if ordered else self._pool.imap_unordered
            return _raised(run(function, items, chunksize=1))
        if ordered:
            return self._pool.map(function, items)
        return (future.result() for future in as_completed([self._pool.submit(function, item) for item in items]))


def _raised(results: Iterator) -> Iterator:
    """Ray's pool yields a failed piece's exception as its result: raise it instead."""
    for result in results:
        if isinstance(result, BaseException):
            raise result
        yield result
