"""Long plans show a progress line on a terminal; a first run says it compiles."""

import io

import numpy as np
from rich.console import Console

from pierguard.cli.progress import PlanProgress


def test_progress_line_appears_after_a_second_on_a_terminal_and_once_in_a_pipe():
    screen = io.StringIO()
    with PlanProgress(Console(file=screen, force_terminal=True)) as progress:
        progress(100, 0.5, np.inf)
        assert screen.getvalue() == ""
        progress(25_000, 1.2, 31.25)
        assert "planning:   1.2 s, 25,000 iterations, best 31.250 m" in screen.getvalue()
    assert screen.getvalue().endswith("\r")
    piped = io.StringIO()
    with PlanProgress(Console(file=piped, force_terminal=False)) as progress:
        progress(100, 0.5, 40.0)  # within the first second: nothing
        progress(20_000, 1.5, np.inf)  # no path yet: nothing
        assert piped.getvalue() == ""
        progress(25_000, 5.0, 31.25)
        progress(30_000, 6.0, 30.0)  # said once only
    assert piped.getvalue() == ("planning: a path of 31.250 m after 5.0 s; improving it until the budget ends "
                                "(Ctrl-C stops and writes the best so far)\n")


def test_the_compile_notice_knows_a_warm_cache(monkeypatch, tmp_path):
    from pierguard._numba_cache import kernels_cached

    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path))
    assert not kernels_cached()
    (tmp_path / "pierguard" / "x").mkdir(parents=True)
    (tmp_path / "pierguard" / "x" / "core.grow-1.py311.nbi").write_bytes(b"")
    assert kernels_cached()


def test_a_first_run_says_it_compiles_and_a_second_does_not(tmp_path):
    import os
    import subprocess
    import sys

    from pierguard.world.grid import OccupancyGrid
    from pierguard.world.io import save_grid

    save_grid(OccupancyGrid(np.zeros((6, 6, 6), bool), 1.0), tmp_path / "room.npz")
    command = [sys.executable, "-m", "pierguard", "astar", str(tmp_path / "room.npz"), "--start", "1.5", "1.5", "1.5",
               "--goal", "4.5", "4.5", "4.5"]
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "cache")}
    first, second = (subprocess.run(command, env=env, capture_output=True, text=True) for _ in range(2))
    assert first.returncode == second.returncode == 0
    from pierguard.cli.common import COMPILING_NOTICE

    assert COMPILING_NOTICE in first.stderr and "30 s" not in COMPILING_NOTICE
    assert "compiling" not in second.stderr


def test_long_jobs_write_plain_progress_lines_when_not_on_a_terminal():
    """A log file gets a line per stage when it finishes and at most one a minute before; a terminal gets a bar."""
    from pierguard.cli.common import LineProgress, bar_callback, progress_bar

    now = [0.0]
    piped = io.StringIO()
    bar = LineProgress(Console(file=piped, force_terminal=False, width=200), interval=60.0, clock=lambda: now[0])
    update = bar_callback(bar)
    for done, at in ((100, 0.0), (400, 61.0), (500, 90.0), (1500, 125.0)):
        now[0] = at
        update("epoch 1/3", done, 1500)
    task = bar.add_task("samples", total=0)
    bar.advance(task, 0)
    assert piped.getvalue().splitlines() == ["epoch 1/3: 400/1,500 (27 %), 1:01 elapsed",
                                             "epoch 1/3: 1,500/1,500 (100 %), 2:05 elapsed"]
    assert isinstance(progress_bar(Console(file=io.StringIO(), force_terminal=False)), LineProgress)
    assert not isinstance(progress_bar(Console(file=io.StringIO(), force_terminal=True)), LineProgress)
