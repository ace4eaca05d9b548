"""The paper's IMU figures (Sec. V, Figs. of the field tests): accelerometer and gyroscope, three axes each."""

from __future__ import annotations

import io
import os
from pathlib import Path

from pierguard.fileio import atomic_write, atomic_write_text
from pierguard.sim.imu_logs import ImuSeries

AXES = ("x", "y", "z")
COLOURS = ("#d62728", "#2ca02c", "#1f77b4")
PANELS = (("accel", "Accelerometer", "specific force (m/s$^2$)", "m/s²"), ("gyro", "Gyroscope", "angular rate (rad/s)", "rad/s"))


def imu_png(series: ImuSeries, destination: str | os.PathLike, title: str = "IMU", dpi: int = 120) -> Path:
    """PNG with the accelerometer (top) and gyroscope (bottom) time series, axes labelled with units."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, panels = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    for axis, (key, name, label, _) in zip(panels, PANELS):
        values = getattr(series, key)
        for i, (a, colour) in enumerate(zip(AXES, COLOURS)):
            axis.plot(series.time, values[:, i], color=colour, lw=0.8, label=f"{a}{'acc' if key == 'accel' else 'gyro'}")
        axis.set_title(name)
        axis.set_ylabel(label)
        axis.grid(alpha=0.3)
        axis.legend(loc="upper right", ncols=3, fontsize=8)
    panels[-1].set_xlabel("time (s)")
    figure.suptitle(f"{title} ({series.source}, {len(series.time)} samples)")
    figure.tight_layout()
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=dpi)
    plt.close(figure)
    return atomic_write(destination, lambda handle: handle.write(buffer.getvalue()))


def imu_html(series: ImuSeries, destination: str | os.PathLike, title: str = "IMU") -> Path:
    """The same two panels as an interactive, offline HTML file."""
    import plotly.graph_objects as go
    from plotly.subplots import make_subplots

    figure = make_subplots(rows=2, cols=1, shared_xaxes=True, subplot_titles=[p[1] for p in PANELS])
    for row, (key, _, _, unit) in enumerate(PANELS, start=1):
        values = getattr(series, key)
        for i, (a, colour) in enumerate(zip(AXES, COLOURS)):
            figure.add_trace(go.Scatter(x=series.time, y=values[:, i], name=f"{a}{'acc' if key == 'accel' else 'gyro'}",
                                        line={"color": colour, "width": 1}), row=row, col=1)
        figure.update_yaxes(title_text=unit, row=row, col=1)
    figure.update_xaxes(title_text="time (s)", row=2, col=1)
    figure.update_layout(title=f"{title} ({series.source})")
    return atomic_write_text(destination, figure.to_html(include_plotlyjs=True, full_html=True))
