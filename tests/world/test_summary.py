"""``pierguard info``'s reading of a map: facts whole for JSON, metadata one short line a key for people."""

import doctest
import json

import numpy as np

from pierguard.world import summary
from pierguard.world.grid import OccupancyGrid
from tests.cli_helpers import run


def test_the_examples_hold():
    assert doctest.testmod(summary).failed == 0


def test_brief_keeps_short_values_and_sizes_long_ones():
    assert summary.brief([1, 2]) == "[1, 2]"
    assert summary.brief(list(range(100))) == "100 items"
    assert summary.brief("x" * 100) == "x" * 57 + "..."
    assert len(summary.brief({"a": "y" * 100}, limit=20)) == len("a: ") + 20


def test_info_shows_a_jetty_in_a_screen_and_its_structure_whole_in_json(tmp_path, monkeypatch, capsys):
    path = tmp_path / "jetty.npz"
    assert run(monkeypatch, capsys, "generate", "jetty", "--length", "30", "--resolution", "0.5", "-o", str(path))[0] == 0
    code, text, _ = run(monkeypatch, capsys, "info", str(path))
    assert code == 0 and len(text.splitlines()) <= 20, text
    assert "metadata.structure" in text and "piles:" in text and "items" in text
    code, text, _ = run(monkeypatch, capsys, "info", str(path), "--json")
    facts = json.loads(text)
    assert isinstance(facts["metadata"]["structure"]["piles"], list) and len(facts["metadata"]["structure"]["piles"]) > 10


def test_map_facts_are_the_grid_s_own():
    grid = OccupancyGrid(np.zeros((4, 5, 6), bool), 0.5, (1.0, 2.0, 3.0), {"seed": 3})
    facts = summary.map_facts(grid, "m.npz")
    assert facts["shape"] == [4, 5, 6] and facts["voxels"] == 120 and facts["extent_m"] == [2.0, 2.5, 3.0]
    assert facts["metadata"] == {"seed": 3} and facts["free_volume_m3"] == 120 * 0.125
