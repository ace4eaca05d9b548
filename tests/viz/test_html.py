import base64
import json
import re

import numpy as np

from pierguard.planners.api import plan
from pierguard.planners.result import Budget
from pierguard.problems.generate import sample_problems
from pierguard.viz import html as html_module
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


def _column(value) -> np.ndarray:
    """A trace coordinate as plotly wrote it: a list, or a typed array ``{"dtype", "bdata"}``."""
    if isinstance(value, dict):
        return np.frombuffer(base64.b64decode(value["bdata"]), dtype=np.dtype(value["dtype"]))
    return np.array([np.nan if v is None else v for v in value], dtype=np.float64)


def traces_of(html: str) -> dict[str, dict]:
    """The traces passed to ``Plotly.newPlot`` in a written view, by name."""
    call = html.rindex("Plotly.newPlot(")  # the figure's call comes after the embedded library
    data, _ = json.JSONDecoder().raw_decode(html, html.index("[", call))
    return {trace["name"]: trace for trace in data}


def test_view_is_self_contained_with_every_layer(tmp_path):
    grid, result, region, path = demo_view(tmp_path)
    html = path.read_text()
    assert not re.search(r"<script[^>]+src=", html) and "Plotly.newPlot" in html
    traces = traces_of(html)
    assert list(traces) == ["obstacles", "seabed", "deck", "heuristic region", "tree 1", "tree 2", "path", "start", "goal"]
    assert traces["tree 1"]["visible"] == "legendonly" and traces["obstacles"]["opacity"] < 1
    drawn = np.column_stack([_column(traces["path"][a]) for a in "xyz"])
    np.testing.assert_allclose(drawn, result.path)
    assert traces["path"]["line"]["color"] == html_module.PATH_COLOUR
    for t, edges in enumerate(result.trees):
        line = np.column_stack([_column(traces[f"tree {t + 1}"][a]) for a in "xyz"])
        assert len(line) == 3 * len(edges) and np.isnan(line[2::3]).all()
        np.testing.assert_allclose(line[0::3], edges[:, 0]) and np.testing.assert_allclose(line[1::3], edges[:, 1])
    assert traces["start"]["x"] == [result.path[0, 0]] and traces["goal"]["z"] == [result.path[-1, 2]]
    region_points = np.column_stack([_column(traces["heuristic region"][a]) for a in "xyz"])
    lo, hi = grid.origin + grid.resolution * np.array([10, 10, 5]), grid.origin + grid.resolution * np.array([20, 20, 10])
    assert np.all(region_points >= lo - 1e-9) and np.all(region_points <= hi + 1e-9)  # the region's box, no more
    assert traces["heuristic region"]["color"] == html_module.REGION_COLOUR


def test_png_figure(tmp_path):
    import matplotlib.image

    grid, result, region, _ = demo_view(tmp_path)
    png = plan_and_side(grid, result.path, region, tmp_path / "view.png")
    image = matplotlib.image.imread(png)[..., :3]
    assert image.shape[0] > 400 and image.shape[1] > 1000
    path_colour = np.array([0x1F, 0xA8, 0x4F]) / 255
    drawn = np.all(np.abs(image - path_colour) < 0.02, axis=2)
    # the path appears in both panels: green pixels in the left and the right half
    half = image.shape[1] // 2
    assert drawn[:, :half].sum() > 50 and drawn[:, half:].sum() > 50
