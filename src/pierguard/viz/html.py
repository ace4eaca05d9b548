"""An interactive, self-contained 3D view of a map, a heuristic region, trees and a path.

One HTML file with plotly's JavaScript embedded: it opens offline in any browser.
Obstacles are grey (a deck covering the top layers nearly translucent, so the view
from above shows what lies under it), the heuristic region translucent blue, tree edges light red, the
path green, the start and goal marked. Axes are metres with equal scale.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from pierguard.fileio import atomic_write_text
from pierguard.viz.surface import surface
from pierguard.world.grid import OccupancyGrid

OBSTACLE_COLOUR = "#8a8f98"
REGION_COLOUR = "#3b7dd8"
TREE_COLOURS = ("rgba(230, 120, 120, 0.45)", "rgba(240, 160, 140, 0.45)")
PATH_COLOUR = "#1fa84f"


def _mesh(go, mask: np.ndarray, grid: OccupancyGrid, name: str, colour: str, opacity: float):
    vertices, triangles = surface(mask, grid.origin, grid.resolution)
    return go.Mesh3d(x=vertices[:, 0], y=vertices[:, 1], z=vertices[:, 2], i=triangles[:, 0], j=triangles[:, 1],
                     k=triangles[:, 2], color=colour, opacity=opacity, name=name, showlegend=True, flatshading=True,
                     hoverinfo="name")


def deck_layers(occupancy: np.ndarray, cover: float = 0.5) -> np.ndarray:
    """The top horizontal layers blocked over more than ``cover`` of their area (a pier deck), as a mask."""
    covered = occupancy.mean(axis=(0, 1)) > cover
    deck = np.zeros_like(occupancy)
    k = occupancy.shape[2]
    while k > 0 and covered[k - 1]:
        k -= 1
    deck[:, :, k:] = occupancy[:, :, k:]
    return deck


def _segments(edges: np.ndarray) -> np.ndarray:
    """Edges (m, 2, 3) as one polyline with NaN breaks, (3m, 3)."""
    gaps = np.full((len(edges), 1, 3), np.nan)
    return np.concatenate([edges, gaps], axis=1).reshape(-1, 3)


def scene_figure(grid: OccupancyGrid, *, path: np.ndarray | None = None, region: np.ndarray | None = None,
                 trees: list[np.ndarray] | tuple = (), start: np.ndarray | None = None, goal: np.ndarray | None = None,
                 run: dict | None = None, title: str = "PierGuard"):
    """A plotly figure of ``grid`` with optional region mask (nx, ny, nz), tree edges (m, 2, 3) and path (k, 3).

    ``run`` (from :func:`pierguard.sim.logs.read_run`) adds the executed trajectory coloured by
    cross-track error and its safety events.
    """
    import plotly.graph_objects as go

    deck = deck_layers(grid.occupancy)
    data = [_mesh(go, grid.occupancy & ~deck, grid, "obstacles", OBSTACLE_COLOUR, 1.0)]
    if deck.any():
        data.append(_mesh(go, deck, grid, "deck", OBSTACLE_COLOUR, 0.15))
    if region is not None and np.any(region):
        data.append(_mesh(go, region, grid, "heuristic region", REGION_COLOUR, 0.18))
    for t, edges in enumerate(trees):
        if len(edges):
            line = _segments(np.asarray(edges, dtype=np.float64))
            data.append(go.Scatter3d(x=line[:, 0], y=line[:, 1], z=line[:, 2], mode="lines", name=f"tree {t + 1}",
                                     line={"color": TREE_COLOURS[t % 2], "width": 1.5}, hoverinfo="skip"))
    if path is not None and len(path):
        path = np.asarray(path, dtype=np.float64)
        data.append(go.Scatter3d(x=path[:, 0], y=path[:, 1], z=path[:, 2], mode="lines+markers", name="path",
                                 line={"color": PATH_COLOUR, "width": 7}, marker={"size": 3, "color": PATH_COLOUR}))
    if run is not None:
        data.extend(_run_traces(go, run))
    for label, point, symbol in (("start", start, "circle"), ("goal", goal, "diamond")):
        if point is not None:
            data.append(go.Scatter3d(x=[point[0]], y=[point[1]], z=[point[2]], mode="markers+text", text=[label],
                                     name=label, marker={"size": 7, "symbol": symbol, "color": "#111111"}))
    lo, hi = grid.bounds
    axes = {f"{a}axis": {"title": f"{a} (m)", "range": [float(lo[i]), float(hi[i])]} for i, a in enumerate("xyz")}
    figure = go.Figure(data=data)
    figure.update_layout(title=title, scene={**axes, "aspectmode": "data", "camera": {"eye": {"x": 1.3, "y": -1.5, "z": 0.7}}}, margin={"l": 0, "r": 0, "t": 40, "b": 0},
                         legend={"itemsizing": "constant"})
    return figure


def _run_traces(go, run: dict) -> list:
    """The executed trajectory (coloured by cross-track error, m) and the run's events as labelled markers."""
    position, track = run["position"], np.nan_to_num(run["cross_track"], nan=0.0)
    traces = [go.Scatter3d(x=position[:, 0], y=position[:, 1], z=position[:, 2], mode="lines", name="executed",
                           line={"color": track, "colorscale": "Viridis", "width": 5, "cmin": 0.0,
                                 "cmax": max(float(track.max()), 0.05), "colorbar": {"title": "cross-track (m)", "x": 1.0}},
                           hovertext=[f"t {t:.1f} s, cross-track {e:.2f} m" for t, e in zip(run["time"], track)],
                           hoverinfo="text")]
    events = [e for e in run["events"] if e["kind"] != "clamp"]
    if events:
        where = np.array([e["position"] for e in events], dtype=np.float64).reshape(-1, 3)
        traces.append(go.Scatter3d(x=where[:, 0], y=where[:, 1], z=where[:, 2], mode="markers+text", name="safety events",
                                   text=[e["kind"].removeprefix("trigger:") for e in events],
                                   hovertext=[f"t {e['time']:.2f} s: {e['message']}" for e in events], hoverinfo="text",
                                   marker={"size": 6, "symbol": "x", "color": "#d62728"}))
    return traces


def write_html(figure, destination: str | os.PathLike) -> Path:
    """Write ``figure`` as one offline HTML file (plotly.js embedded), atomically."""
    return atomic_write_text(destination, figure.to_html(include_plotlyjs=True, full_html=True))
