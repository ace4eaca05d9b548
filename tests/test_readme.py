"""The README's Python API tour runs as written, from the public surfaces."""

import re
from pathlib import Path

import numpy as np

README = Path(__file__).resolve().parents[1] / "README.md"


def test_the_api_tour_runs():
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(encoding="utf-8"), re.S)
    assert len(blocks) == 3
    scope: dict = {}
    exec(compile("\n".join(blocks), str(README), "exec"), scope)
    assert scope["result"].solved and scope["guided"].solved and scope["overlapped"].solved
    band, problem = scope["levelled"], scope["problem"]
    low, high = sorted((problem.start[2], problem.goal[2]))
    assert band.solved and np.all((band.path[:, 2] >= low - 1e-9) & (band.path[:, 2] <= high + 1e-9))
    assert scope["mission"].waypoints.shape[1] == 3 and scope["grid_path"].found
    assert scope["flown"].outcome == "arrived" and scope["flown"].contact is None
    deep = [line for block in blocks for line in block.splitlines() if line.startswith("from pierguard.")]
    assert all(line.split()[1].count(".") == 1 for line in deep), deep  # pierguard.<subpackage> only
