"""Progress reporting shared by the long jobs: ``progress(stage, done, total)`` callbacks."""

from __future__ import annotations

from collections.abc import Callable

Progress = Callable[[str, int, int], None]


def stage_counter(progress: Progress | None, stage: str, total: int) -> Callable[[int], None] | None:
    """A callback adding ``n`` finished items of ``stage`` and reporting the count (None without ``progress``)."""
    if progress is None:
        return None
    done = [0]

    def advance(n: int) -> None:
        done[0] += n
        progress(stage, done[0], total)

    return advance
