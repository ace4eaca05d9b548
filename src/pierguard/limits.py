"""The memory cap: allocations that would exceed it are refused before they happen.

The cap is ``PIERGUARD_MAX_MEMORY_MB`` (default :data:`DEFAULT_MAX_MEMORY_MB`), or the
value a command's ``--max-memory-mb`` passes. Each large allocation states its size
in bytes and calls :func:`check_memory` first.
"""

from __future__ import annotations

import os

from pierguard.errors import ResourceLimitError

DEFAULT_MAX_MEMORY_MB = 8192.0
"""Cap in megabytes when neither the environment nor an option sets one."""
ENV_VAR = "PIERGUARD_MAX_MEMORY_MB"


def max_memory_mb(override: float | None = None) -> float:
    """The cap in megabytes: ``override``, else the environment, else the default."""
    if override is not None:
        value, source = override, "--max-memory-mb"
    else:
        value, source = os.environ.get(ENV_VAR, DEFAULT_MAX_MEMORY_MB), ENV_VAR
    try:
        value = float(value)
    except (TypeError, ValueError):
        raise ResourceLimitError(f"{source} must be a number of megabytes, got {value!r}") from None
    if not value > 0:
        raise ResourceLimitError(f"{source} must be positive, got {value:g}")
    return value


def check_memory(nbytes: float, what: str, override: float | None = None) -> None:
    """Refuse ``what`` when it would need more than the cap.

    Parameters
    ----------
    nbytes : float
        Bytes the allocation would need at its peak.
    what : str
        What is being allocated, for the message (e.g. "a 100000 x 100000 x 100000 map").
    override : float, optional
        A cap in megabytes given by the caller.

    Raises
    ------
    ResourceLimitError
    """
    cap = max_memory_mb(override)
    need = nbytes / 1e6
    if need > cap:
        raise ResourceLimitError(f"{what} would need about {need:,.0f} MB, over the {cap:,.0f} MB memory cap "
                                 f"(set {ENV_VAR} or --max-memory-mb to raise it)")
