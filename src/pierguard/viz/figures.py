"""Static report figures with matplotlib: a plan view and a side view of a map and a path."""

from __future__ import annotations

import io
import os
from pathlib import Path

import numpy as np

from pierguard.fileio import atomic_write
from pierguard.world.grid import OccupancyGrid


def plan_and_side(grid: OccupancyGrid, path: np.ndarray | None = None, region: np.ndarray | None = None,
                  destination: str | os.PathLike = "view.png", dpi: int = 120) -> Path:
    """PNG with the obstacles seen from above (x-y) and from the side (x-z), region shaded, path on top.

    The plan view shades each column by how much of it is blocked, leaving out the
    layers blocked over more than half their area (seabed, deck), which would hide
    everything else.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    lo, hi = grid.bounds
    layers = grid.occupancy.mean(axis=(0, 1)) > 0.5
    between = grid.occupancy.copy()
    between[:, :, layers] = False
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.8), gridspec_kw={"width_ratios": [1, 1]})
    for ax, (a, b), name in zip(axes, ((0, 1), (0, 2)), ("plan view (x-y)", "side view (x-z)")):
        drop = 3 - a - b
        shade = between.mean(axis=drop) if drop == 2 else grid.occupancy.any(axis=drop)
        ax.imshow(shade.T, origin="lower", cmap="Greys", alpha=0.8, vmin=0.0, vmax=1.0 if drop != 2 else max(shade.max(), 1e-9),
                  extent=(lo[a], hi[a], lo[b], hi[b]), interpolation="nearest")
        if region is not None:
            ax.imshow(np.ma.masked_equal(region.any(axis=drop).T.astype(float), 0.0), origin="lower", cmap="Blues",
                      alpha=0.35, vmin=0, vmax=1.5, extent=(lo[a], hi[a], lo[b], hi[b]), interpolation="nearest")
        if path is not None and len(path):
            ax.plot(path[:, a], path[:, b], color="#1fa84f", linewidth=2.2)
            ax.plot(*path[0, [a, b]], "ko", markersize=6)
            ax.plot(*path[-1, [a, b]], "kD", markersize=6)
        ax.set_xlabel(f"{'xyz'[a]} (m)")
        ax.set_ylabel(f"{'xyz'[b]} (m)")
        ax.set_title(name)
        ax.set_aspect("equal")
    fig.tight_layout()
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=dpi)
    plt.close(fig)
    return atomic_write(destination, lambda handle: handle.write(buffer.getvalue()))
