"""CONTRIBUTING.md's worked examples run: each ```python block in a fresh process, its own asserts checking it."""

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
GUIDE = ROOT / "CONTRIBUTING.md"
HEADINGS = ["A planner (a recipe)", "A sampler", "An importer", "An exporter", "A scene", "An inspection pattern",
            "A fault kind"]
"""The sections with a worked example: one per family a contributor adds to."""


def blocks() -> list[tuple[str, str]]:
    """(the heading above it, code) of every ```python block of the guide."""
    found, heading = [], ""
    for part in re.split(r"^(#+ .*|```python\n(?:.*\n)*?```)$", GUIDE.read_text(encoding="utf-8"), flags=re.M):
        if part.startswith("#"):
            heading = part.lstrip("# ").strip()
        elif part.startswith("```python"):
            found.append((heading, part[len("```python\n"):-3]))
    return found


def test_every_family_has_one_worked_example_that_checks_itself():
    assert [heading for heading, _ in blocks()] == HEADINGS
    for heading, code in blocks():
        assert code.rstrip().splitlines()[-1].startswith("assert"), heading


@pytest.mark.parametrize("heading, code", blocks(), ids=[heading for heading, _ in blocks()])
def test_each_example_runs_in_a_fresh_process(heading, code, tmp_path):
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src") + os.pathsep + os.environ.get("PYTHONPATH", "")}
    done = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, env=env, capture_output=True, text=True,
                          timeout=600)
    assert done.returncode == 0, f"{heading}:\n{done.stderr[-3000:]}"
