"""benchmarks/make_results.py: the generated suite sections of RESULTS.md, the hand-kept head left alone."""

import json
import sys

import pytest

from repo_scripts import load_script

LONG = """Optimal: within 1 % of the reference optimum; means over the runs that reached each metric.

| Map | Method | Initial Iteration | Optimal Iteration | reached |
|---|---|---|---|---|
| a | rrt_star | 304.7 | 279152.0 | 10/10 |
| a | pierguard | 56.1 | 6928.8 | 10/10 |
| b | rrt_star | 979.1 | 276635.4 | 9/10 |
"""
TIMES = """Medians over all runs.

| Map | Method | Time to first (s) | Time to optimal (s) | of which inference (s) | solved | reached | colliding |
|---|---|---|---|---|---|---|---|
| a | rrt_star | 0.0006 | 0.4031 | 0.0000 | 10/10 | 10/10 | 0/10 |
| a | ompl:AORRTC | 0.0022 | 1.5313 | 0.0000 | 10/10 | 10/10 | 1/10 |
| b | rrt_star | 0.0015 | not reached | 0.0000 | 10/10 | 0/10 | 0/10 |
"""


def _folder(tmp_path, name, table="table1.md"):
    folder = tmp_path / name
    folder.mkdir()
    (folder / table).write_text(LONG, encoding="utf-8")
    (folder / "times.md").write_text(TIMES, encoding="utf-8")
    session = {"started_at": "2026-12-23T12:29:22+00:00", "jobs": 1, "versions": {"git": "abc1234", "numba": "0.68.1"}}
    (folder / "sessions.json").write_text(json.dumps([session]), encoding="utf-8")
    return folder


@pytest.fixture
def script(tmp_path, monkeypatch):
    module = load_script("benchmarks/make_results.py")
    monkeypatch.setattr(module, "RESULTS", tmp_path / "RESULTS.md")
    monkeypatch.setattr(module, "HERE", tmp_path)
    return module


def _run(script, monkeypatch, *args):
    monkeypatch.setattr(sys, "argv", ["make_results.py", *map(str, args)])
    script.main()
    return script.RESULTS.read_text(encoding="utf-8")


def test_pivot_copies_every_cell_as_printed(script):
    lines = script.pivot(LONG, "Optimal Iteration")
    assert lines[0] == "| Map | rrt_star | pierguard |"
    assert lines[2:] == ["| a | 279152.0 | 6928.8 |", "| b | 276635.4 | – |"]
    assert script.by_method(LONG)[2] == "| rrt_star | 304.7 | 279152.0 | 10/10 | 979.1 | 276635.4 | 9/10 |"
    assert script.colliding(TIMES).endswith("a ompl:AORRTC 1/10.")


def test_a_suite_named_is_rewritten_and_the_rest_kept(script, tmp_path, monkeypatch):
    head = "# Benchmark results\n\nHand-kept reading guide.\n\n"
    script.RESULTS.write_text(head + script.MARKER + "\n", encoding="utf-8")
    page = _run(script, monkeypatch, "--paper", _folder(tmp_path, "paper"),
                "--scalability", _folder(tmp_path, "scalability", "scalability.md"))
    assert page.startswith(head + script.MARKER)
    assert "source `abc1234`" in page and "| a | 0.4031 | 1.5313 |" in page and "| b | not reached | – |" in page
    paper = page[page.index("<!-- make_results: paper -->"):page.index("<!-- make_results: scalability -->")]
    other = _folder(tmp_path, "paper2")
    (other / "table1.md").write_text(LONG.replace("6928.8", "7000.0"), encoding="utf-8")
    again = _run(script, monkeypatch, "--paper", other)
    assert "7000.0" in again and again.count("<!-- make_results: paper -->") == 1
    assert again.replace("7000.0", "6928.8").index(paper) > 0
    assert again.split("<!-- make_results: scalability -->")[1] == page.split("<!-- make_results: scalability -->")[1]
    assert _run(script, monkeypatch) == again


def test_a_page_without_the_marker_is_refused(script, monkeypatch):
    script.RESULTS.write_text("# Benchmark results\n", encoding="utf-8")
    with pytest.raises(SystemExit, match="no marker line"):
        _run(script, monkeypatch)
