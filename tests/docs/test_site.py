"""The documentation site builds with warnings as errors, and holds its key pages."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PAGES = ["index.html", "getting-started/index.html", "tutorials/scan-to-mission/index.html",
         "tutorials/inspect-and-fly/index.html", "tutorials/plan-between-points/index.html",
         "tutorials/python-api/index.html", "tutorials/benchmark-your-planner/index.html",
         "tutorials/train-a-heuristic/index.html", "concepts/world-and-clearance/index.html",
         "concepts/contact-rule/index.html", "concepts/beyond-the-paper/index.html", "concepts/safety/index.html",
         "concepts/real-size/index.html", "cli/index.html", "results/index.html", "results-history/index.html",
         "contributing/index.html", "changelog/index.html", "benchmark-scripts/index.html", "registries/index.html"]
SUBPACKAGES = ["world", "collision", "problems", "search", "sampling", "planners", "heuristic", "inspection", "mission",
               "sim", "bench", "viz"]


@pytest.mark.slow
def test_the_site_builds_strict(tmp_path):
    site = tmp_path / "site"
    done = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(site)], cwd=ROOT,
                          env=dict(os.environ, NO_MKDOCS_2_WARNING="1"), capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-5000:] + "\n(the site needs the docs extra: pip install -e '.[docs]')"
    for page in PAGES + [f"api/{name}/index.html" for name in SUBPACKAGES]:
        assert (site / page).is_file(), page
    cli = (site / "cli" / "index.html").read_text(encoding="utf-8")
    assert all(f"pierguard {name}" in cli for name in ("plan", "inspect", "export", "simulate", "dataset build"))
    for page, source in (("results", "benchmarks/RESULTS.md"), ("contributing", "CONTRIBUTING.md"),
                         ("changelog", "CHANGELOG.md")):  # the records themselves where they exist
        shown = (site / page / "index.html").read_text(encoding="utf-8")
        assert ("has not been written yet" in shown) != (ROOT / source).is_file(), page
    planners = (site / "api" / "planners" / "index.html").read_text(encoding="utf-8")
    assert "PlanResult" in planners and "Budget" in planners
