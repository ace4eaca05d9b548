"""The paper's figures from a results folder (``bench`` extra: matplotlib).

``boxplots-<map>.png``
    Initial iteration, initial nodes, optimal iteration and optimal nodes per planner
    (PierGuard Figs. 6-7), over the runs that reached each metric.
``convergence-<map>.png``
    Best cost over wall time, divided by the reference optimum: the median and the
    interquartile band over the map's runs of each planner, OMPL's included. A run
    counts as infinite cost before its first solution, so the median appears once half
    the runs have one.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from pierguard.bench.runner import trace_path
from pierguard.bench.tables import planner_order, read_runs
from pierguard.fileio import atomic_write

UNSOLVED = 1e9
"""Stand-in for the infinite cost before a first solution (off the plotted range)."""
BOX_METRICS = (("initial_iteration", "Initial iteration"), ("initial_nodes", "Initial nodes"),
               ("optimal_iteration", "Optimal iteration"), ("optimal_nodes", "Optimal nodes"))


def _save(fig, path: Path) -> Path:
    import io

    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=110)
    return atomic_write(path, lambda handle: handle.write(buffer.getvalue()))


def best_cost_at(trace: np.ndarray, times: np.ndarray) -> np.ndarray:
    """Best cost (len(times),) of a trace (m, 4: iteration, nodes, time, cost) at each time; inf before the first."""
    if len(trace) == 0:
        return np.full(len(times), np.inf)
    index = np.searchsorted(trace[:, 2], times, side="right") - 1
    return np.where(index >= 0, np.minimum.accumulate(trace[:, 3])[np.maximum(index, 0)], np.inf)


def read_trace(path: Path) -> np.ndarray:
    """A trace file as an array (m, 4): iteration, nodes, time, cost; (0, 4) when the run saw no solution."""
    lines = path.read_text(encoding="utf-8").splitlines()[1:]
    if not lines:
        return np.empty((0, 4))
    return np.loadtxt(lines, delimiter=",", ndmin=2).reshape(-1, 4)


def write_figures(folder: str | os.PathLike) -> list[Path]:
    """Write the boxplots and convergence curves of every map in ``folder``; return the files."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    folder = Path(folder)
    rows = read_runs(folder / "runs.csv")
    maps = sorted({r["problem"].rsplit("-", 1)[0] for r in rows})
    planners = planner_order({r["planner"] for r in rows})
    ours = [p for p in planners if not p.startswith("ompl:")]
    written = []
    for name in maps:
        runs = [r for r in rows if r["problem"].rsplit("-", 1)[0] == name]
        fig, axes = plt.subplots(1, 4, figsize=(18, 4.8))
        for ax, (metric, label) in zip(axes, BOX_METRICS):
            data = [[float(r[metric]) for r in runs if r["planner"] == p and r[metric] not in ("", "None")] for p in ours]
            ax.boxplot([d if d else [np.nan] for d in data], tick_labels=ours, showfliers=True)
            ax.set_title(label)
            ax.set_yscale("log")
            ax.tick_params(axis="x", rotation=60, labelsize=8)
        fig.suptitle(f"{name}: per-planner distributions over seeds and problems")
        fig.tight_layout()
        written.append(_save(fig, folder / f"boxplots-{name}.png"))
        plt.close(fig)

        fig, ax = plt.subplots(figsize=(10, 5.5))
        colours = plt.get_cmap("tab20")
        end = max(float(r["time_s"]) for r in runs if r["time_s"] not in ("", "None"))  # crashed runs have none
        times = np.geomspace(1e-4, max(end, 2e-4), 200)
        for index, planner in enumerate(planners):
            curves = []
            for r in (r for r in runs if r["planner"] == planner):
                path = trace_path(folder / "traces", r["problem"], planner, r["seed"])
                trace = read_trace(path)
                curves.append(best_cost_at(trace, times) / float(r["reference"]))
            unsolved = np.array(curves)
            q1, median, q3 = np.percentile(np.where(np.isfinite(unsolved), unsolved, UNSOLVED), [25, 50, 75], axis=0)
            line = ax.plot(times, median, label=planner, color=colours(index % 20),
                           linestyle="--" if planner.startswith("ompl:") else "-",
                           linewidth=2.5 if planner == "pierguard" else 1.2)[0]
            ax.fill_between(times, q1, q3, color=line.get_color(), alpha=0.15)
        ax.set_xscale("log")
        ax.set_ylim(0.995, 1.25)
        ax.axhline(1.0 + float(runs[0]["eps"]), color="k", linestyle=":", linewidth=1)
        ax.set_xlabel("wall time (s), heuristic inference included")
        ax.set_ylabel("best cost / reference optimum")
        ax.set_title(f"{name}: convergence (median and interquartile band)")
        ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
        fig.tight_layout()
        written.append(_save(fig, folder / f"convergence-{name}.png"))
        plt.close(fig)
    return written
