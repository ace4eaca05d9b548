import re

import numpy as np

from pierguard.problems.generate import sample_problems
from pierguard.planners.api import plan
from pierguard.planners.result import Budget
from pierguard.viz.figures import plan_and_side
from pierguard.viz.html import scene_figure, write_html
from pierguard.world import scenes


def demo_view(tmp_path):
    grid = scenes.map2(4, shape=(32, 32, 20))
    problem = sample_problems(grid, 1, rng=1)[0]
    result = plan(problem, "rrt_star_connect", budget=Budget(max_iterations=2000), rng=0)
    region = np.zeros(grid.shape, bool)
    region[10:20, 10:20, 5:10] = True
    figure = scene_figure(grid, path=result.path, region=region, trees=result.trees, start=problem.start, goal=problem.goal)
    return grid, result, region, write_html(figure, tmp_path / "view.html")


def test_view_is_self_contained_with_every_layer(tmp_path):
    _, result, _, path = demo_view(tmp_path)
    html = path.read_text()
    assert not re.search(r"<script[^>]+src=", html)
    assert "Plotly.newPlot" in html and len(html) > 3_000_000
    for name in ("obstacles", "deck", "heuristic region", "tree 1", "tree 2", "path", "start", "goal"):
        assert f'"name":"{name}"' in html


def test_png_figure(tmp_path):
    import matplotlib.image

    grid, result, region, _ = demo_view(tmp_path)
    png = plan_and_side(grid, result.path, region, tmp_path / "view.png")
    image = matplotlib.image.imread(png)
    assert image.shape[0] > 400 and image.shape[1] > 1000
    assert image[..., :3].std() > 0.1
