"""A progress line for planning runs that last more than a second."""

from __future__ import annotations

import math

from rich.console import Console


class PlanProgress:
    """``progress(iterations, seconds, best_cost)`` callback that shows one updating line on a terminal.

    Nothing is shown during the first :attr:`delay` seconds; the line is cleared when the
    block ends. In a log or a pipe one plain line says, once a path exists after that
    delay, that planning goes on and what Ctrl-C does.
    """

    delay = 1.0
    interval = 0.2

    def __init__(self, console: Console) -> None:
        self.console = console
        self.shown = False
        self.said = False
        self._next = self.delay

    def __enter__(self) -> PlanProgress:
        return self

    def __call__(self, iterations: int, seconds: float, best_cost: float) -> None:
        if seconds < self._next:
            return
        if not self.console.is_terminal:
            if math.isfinite(best_cost) and not self.said:
                self.console.file.write(f"planning: a path of {best_cost:.3f} m after {seconds:.1f} s; improving it "
                                        "until the budget ends (Ctrl-C stops and writes the best so far)\n")
                self.console.file.flush()
                self.said = True
            return
        self._next = seconds + self.interval
        best = f"best {best_cost:.3f} m" if math.isfinite(best_cost) else "no path yet"
        self.console.file.write(f"\rplanning: {seconds:5.1f} s, {iterations:,} iterations, {best}   ")
        self.console.file.flush()
        self.shown = True

    def __exit__(self, *exc) -> None:
        if self.shown:
            self.console.file.write("\r" + " " * 72 + "\r")
            self.console.file.flush()
