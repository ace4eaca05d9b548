"""Paired speed comparisons of two checkouts: one long-lived process per checkout, every measurement made by both.

A script passed to :class:`Worker` prints, as its first line, a JSON list of what it can
measure, then answers each JSON line it reads on stdin with one JSON line on stdout.
:func:`in_turn` asks both workers the same thing, the order alternating with the caller's
count, so a drift of the machine's speed falls on both checkouts alike.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys


class Worker:
    """A process running ``script`` (Python source) with the code of the ``src`` folder."""

    def __init__(self, script: str, src: str) -> None:
        self.process = subprocess.Popen([sys.executable, "-c", script], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                        text=True, env={**os.environ, "PYTHONPATH": src})
        self.names = json.loads(self._line())
        """What the process can measure (its first line)."""

    def _line(self) -> str:
        line = self.process.stdout.readline()
        if not line:
            raise SystemExit("error: a measuring process ended: see its messages above")
        return line

    def ask(self, *request):
        """The process's answer to ``request`` (JSON values)."""
        self.process.stdin.write(json.dumps(list(request)) + "\n")
        self.process.stdin.flush()
        return json.loads(self._line())

    def close(self) -> None:
        self.process.stdin.close()
        self.process.wait()


def in_turn(mine: Worker, other: Worker, turn: int, *request) -> tuple:
    """``(mine's answer, other's answer)`` to ``request``, ``other`` asked first when ``turn`` is even."""
    if turn % 2:
        first = mine.ask(*request)
        return first, other.ask(*request)
    second = other.ask(*request)
    return mine.ask(*request), second
