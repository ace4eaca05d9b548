"""An interactive, self-contained 3D view of a map, a heuristic region, trees, a path, a run or an inspection.

One HTML file with plotly's JavaScript embedded: it opens offline in any browser.
What matters is drawn so that it shows first: the path (or tour) thick and bright,
obstacles semi-transparent grey so that the path behind a pile still shows through,
the deck nearly clear, the seabed a light sand colour, the heuristic region
translucent blue; tree edges are listed but hidden until clicked in the legend. The
default camera looks down at 50 degrees from the south-west over the whole map.
Axes are metres with equal scale.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from pierguard.fileio import atomic_write_text
from pierguard.viz.surface import surface
from pierguard.world.arrays import deck_layers, seabed_layers
from pierguard.world.grid import OccupancyGrid

OBSTACLE_COLOUR = "#8a8f98"
OBSTACLE_OPACITY = 0.45
SEABED_COLOUR = "#e3d6b4"
REGION_COLOUR = "#3b7dd8"
TREE_COLOURS = ("rgba(200, 60, 60, 0.5)", "rgba(200, 110, 40, 0.5)")
PATH_COLOUR = "#1fa84f"
SEEN_COLOUR, UNSEEN_COLOUR, FRUSTUM_COLOUR = "#2c7fb8", "#e6550d", "#6a3d9a"
CAMERA_EYE = {"x": -1.1, "y": -1.3, "z": 1.6}


def _mesh(go, mask: np.ndarray, grid: OccupancyGrid, name: str, colour: str, opacity: float):
    vertices, triangles = surface(mask, grid.origin, grid.resolution)
    return go.Mesh3d(x=vertices[:, 0], y=vertices[:, 1], z=vertices[:, 2], i=triangles[:, 0], j=triangles[:, 1],
                     k=triangles[:, 2], color=colour, opacity=opacity, name=name, showlegend=True, flatshading=True,
                     hoverinfo="name")


def _segments(edges: np.ndarray) -> np.ndarray:
    """Edges (m, 2, 3) as one polyline with NaN breaks, (3m, 3)."""
    gaps = np.full((len(edges), 1, 3), np.nan)
    return np.concatenate([edges, gaps], axis=1).reshape(-1, 3)


def scene_figure(grid: OccupancyGrid, *, path: np.ndarray | None = None, region: np.ndarray | None = None,
                 trees: list[np.ndarray] | tuple = (), start: np.ndarray | None = None, goal: np.ndarray | None = None,
                 run: dict | None = None, inspection: dict | None = None, title: str = "PierGuard"):
    """A plotly figure of ``grid`` with optional region mask (nx, ny, nz), tree edges (m, 2, 3) and path (k, 3).

    ``run`` (from :func:`pierguard.sim.logs.read_run`) adds the executed trajectory coloured by
    cross-track error and its safety events; ``inspection`` (an ``inspect`` mission) the
    viewpoints as camera frusta and the target surface coloured seen / unseen.
    """
    import plotly.graph_objects as go

    deck = deck_layers(grid.occupancy)
    seabed = seabed_layers(grid.occupancy, grid.resolution) & ~deck
    data = [_mesh(go, grid.occupancy & ~deck & ~seabed, grid, "obstacles", OBSTACLE_COLOUR, OBSTACLE_OPACITY)]
    if seabed.any():
        data.append(_mesh(go, seabed, grid, "seabed", SEABED_COLOUR, 0.6))
    if deck.any():
        data.append(_mesh(go, deck, grid, "deck", OBSTACLE_COLOUR, 0.12))
    if region is not None and np.any(region):
        data.append(_mesh(go, region, grid, "heuristic region", REGION_COLOUR, 0.18))
    for t, edges in enumerate(trees):
        if len(edges):
            line = _segments(np.asarray(edges, dtype=np.float64))
            data.append(go.Scatter3d(x=line[:, 0], y=line[:, 1], z=line[:, 2], mode="lines", name=f"tree {t + 1}",
                                     line={"color": TREE_COLOURS[t % 2], "width": 1.5}, hoverinfo="skip",
                                     visible="legendonly"))
    if path is not None and len(path):
        path = np.asarray(path, dtype=np.float64)
        data.append(go.Scatter3d(x=path[:, 0], y=path[:, 1], z=path[:, 2], mode="lines+markers",
                                 name="tour" if inspection is not None else "path",
                                 line={"color": PATH_COLOUR, "width": 9}, marker={"size": 3, "color": PATH_COLOUR}))
    if inspection is not None:
        data.extend(_inspection_traces(go, inspection))
    if run is not None:
        data.extend(_run_traces(go, run))
    for label, point, symbol in (("start", start, "circle"), ("goal", goal, "diamond")):
        if point is not None:
            data.append(go.Scatter3d(x=[point[0]], y=[point[1]], z=[point[2]], mode="markers+text", text=[label],
                                     name=label, marker={"size": 7, "symbol": symbol, "color": "#111111"}))
    lo, hi = grid.bounds
    axes = {f"{a}axis": {"title": f"{a} (m)", "range": [float(lo[i]), float(hi[i])]} for i, a in enumerate("xyz")}
    figure = go.Figure(data=data)
    figure.update_layout(title=title, scene={**axes, "aspectmode": "data", "camera": {"eye": CAMERA_EYE}},
                         margin={"l": 0, "r": 0, "t": 40, "b": 0}, legend={"itemsizing": "constant"})
    return figure


def frusta(positions: np.ndarray, yaw: np.ndarray, tilt: np.ndarray, horizontal_fov: float, vertical_fov: float,
           depth: float = 0.6) -> np.ndarray:
    """Camera pyramids as one polyline with NaN breaks: apex to four corners and the rim, (16 m, 3)."""
    from pierguard.inspection.camera import optical_axes

    forward, right, up = optical_axes(yaw, tilt)
    a, b = np.tan(np.radians(horizontal_fov) / 2), np.tan(np.radians(vertical_fov) / 2)
    corners = [positions + depth * (forward + sx * a * right + sy * b * up) for sx, sy in ((-1, -1), (1, -1), (1, 1), (-1, 1))]
    gap = np.full_like(positions, np.nan)
    parts = []
    for c in corners:
        parts += [positions, c, gap]
    parts += [corners[0], corners[1], corners[2], corners[3], corners[0], gap]
    return np.stack(parts, axis=1).reshape(-1, 3)


def _inspection_traces(go, inspection: dict) -> list:
    """Viewpoint frusta and the target surface elements coloured by coverage."""
    capture = np.asarray(inspection["capture"], dtype=bool)
    points = np.asarray(inspection["waypoints"], dtype=np.float64)[capture]
    yaw = np.asarray(inspection["yaw"], dtype=np.float64)[capture]
    tilt = np.asarray(inspection["tilt"], dtype=np.float64)[capture]
    camera = inspection.get("camera", {})
    pyramid = frusta(points, yaw, tilt, camera.get("horizontal_fov", 80.0), camera.get("vertical_fov", 64.0))
    traces = [go.Scatter3d(x=pyramid[:, 0], y=pyramid[:, 1], z=pyramid[:, 2], mode="lines", name="viewpoints",
                           line={"color": FRUSTUM_COLOUR, "width": 2}, hoverinfo="skip")]
    surface = inspection.get("surface")
    if surface:
        table = np.asarray(surface, dtype=np.float64).reshape(-1, 4)
        for label, colour, mask in (("seen", SEEN_COLOUR, table[:, 3] > 0), ("unseen", UNSEEN_COLOUR, table[:, 3] <= 0)):
            if mask.any():
                traces.append(go.Scatter3d(x=table[mask, 0], y=table[mask, 1], z=table[mask, 2], mode="markers",
                                           name=f"surface {label} ({int(mask.sum())})",
                                           marker={"size": 2, "color": colour}, hoverinfo="name"))
    return traces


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
