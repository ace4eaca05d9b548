"""A command's --help is kept per source version and printed from there the next time."""

import os
import subprocess
import sys


def _help(env, *words):
    done = subprocess.run([sys.executable, "-m", "pierguard", *words, "--help"], capture_output=True, text=True,
                          env=env, timeout=120)
    assert done.returncode == 0, done.stderr
    return done.stdout


def test_a_commands_help_is_kept_for_its_source_version_and_printed_from_there(tmp_path):
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env.update(XDG_CACHE_HOME=str(tmp_path), COLUMNS="80")
    first = _help(env, "plan")
    assert first.startswith("Usage: pierguard plan") and "--planner" in first
    kept = list((tmp_path / "pierguard" / "help").glob("*/plan-80.txt"))
    assert len(kept) == 1 and kept[0].read_text() == first
    assert kept[0].parent.name == next((tmp_path / "pierguard" / "numba").iterdir()).name  # the source digest
    assert _help(env, "plan") == first
    kept[0].write_text("kept text\n")
    assert _help(env, "plan") == "kept text\n"  # read from the cache, not built again
    assert _help(env, "dataset", "build").startswith("Usage: pierguard dataset build")
    assert (kept[0].parent / "dataset-build-80.txt").is_file()
