"""The README's walk from a pier scan to a mission, checked independently of the planner.

The plan must keep the clearance from every blocked cube of the imported map, stay
below the water surface and above the scanned seabed, and keep nearly the clearance
from the true pier the scan was taken of (less the scan's few centimetres of noise).
"""

import json
from pathlib import Path

import numpy as np

from pierguard.world import scenes
from pierguard.world.io import load_map

from cli_helpers import run
from geometry import clearance_of
from repo_scripts import load_script

START, GOAL = ("29.666", "26.688", "7.648"), ("0.666", "20.188", "10.648")


def _make_scan(path: Path) -> Path:
    return load_script("examples/make_scan.py").main(path=path)


def test_the_readme_walk_gives_a_plan_that_keeps_its_clearance(monkeypatch, capsys, tmp_path):
    scan = _make_scan(tmp_path / "pier_scan.xyz")
    pier, geo, plan = tmp_path / "pier.npz", tmp_path / "pier-geo.npz", tmp_path / "plan.json"
    assert run(monkeypatch, capsys, "import", scan, "-o", pier, "--resolution", 0.5, "--clearance", 0.5,
               "--min-points", 2)[0] == 0
    assert run(monkeypatch, capsys, "georef", pier, "--lat", 43.2951, "--lon", 5.3625, "--surface-z", 12.0,
               "-o", geo)[0] == 0
    code, out, err = run(monkeypatch, capsys, "plan", geo, "--start", *START, "--goal", *GOAL,
                         "--planner", "pierguard", "--json", "-o", plan)
    assert code == 0, err
    report = json.loads(out)
    assert report["clearance"] == 0.5 and report["clearance_source"] == "map"
    path = np.array(report["path"])
    grid = load_map(geo)
    assert clearance_of(path, grid) >= 0.5
    assert path[:, 2].max() <= 12.0 - 0.5
    # above the scanned seabed: each point higher than the deepest scan return around it, by the clearance
    points = np.loadtxt(scan)
    seabed = points[points[:, 2] < 1.5]
    for p in path:
        near = seabed[np.linalg.norm(seabed[:, :2] - p[:2], axis=1) < 1.0]
        assert len(near) == 0 or p[2] >= near[:, 2].max() + 0.5 - 0.1
    truth = scenes.demo_pier()
    assert clearance_of(path, truth) >= 0.5 - 0.1  # the scan's noise is 3 cm
    wpl = tmp_path / "pier.waypoints"
    assert run(monkeypatch, capsys, "export", plan, "--format", "wpl", "-o", wpl)[0] == 0
    rows = [line.split("\t") for line in wpl.read_text().splitlines()[2:]]
    assert rows and all(float(row[10]) <= -0.5 for row in rows)
