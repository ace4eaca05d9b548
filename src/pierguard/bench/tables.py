"""Table I of the paper from a ``runs.csv``: the mean of each metric per map and planner.

Rows are grouped by suite entry (the problem name without its ``-index``), planners
in registry order, columns in the paper's order. A metric's mean is over the runs
that reached it; the ``reached`` column says how many of the runs reached the
optimum, so a mean over few runs is never mistaken for one over all.
"""

from __future__ import annotations

import csv
import os
from collections import defaultdict
from pathlib import Path

import numpy as np

from pierguard.planners.registry import PLANNERS

METRICS = ("initial_iteration", "initial_nodes", "initial_time_s", "initial_cost",
           "optimal_iteration", "optimal_nodes", "optimal_time_s")
HEADERS = ("Initial Iteration", "Initial Nodes", "Initial Time (s)", "Initial Cost (m)",
           "Optimal Iteration", "Optimal Nodes", "Optimal Time (s)")
FORMATS = (".1f", ".1f", ".4f", ".2f", ".1f", ".1f", ".4f")


def read_runs(path: str | os.PathLike) -> list[dict]:
    """The rows of a ``runs.csv``."""
    with open(path, newline="", encoding="utf-8") as handle:
        return list(csv.DictReader(handle))


def table_one(rows: list[dict]) -> list[dict]:
    """One summary per (map, planner): metric means, runs, and runs that reached the optimum."""
    groups: dict[tuple[str, str], list[dict]] = defaultdict(list)
    for row in rows:
        groups[(row["problem"].rsplit("-", 1)[0], row["planner"])].append(row)
    order = {name: i for i, name in enumerate(PLANNERS)}
    summary = []
    for (entry, planner), runs in sorted(groups.items(), key=lambda kv: (kv[0][0], order.get(kv[0][1], 99))):
        means = {}
        for metric in METRICS:
            values = [float(r[metric]) for r in runs if r[metric] not in ("", "None")]
            means[metric] = float(np.mean(values)) if values else None
        reached = sum(r["optimal_iteration"] not in ("", "None") for r in runs)
        summary.append({"map": entry, "planner": planner, "runs": len(runs), "reached": reached, **means})
    return summary


def _cell(value, spec: str) -> str:
    return "–" if value is None else format(value, spec)


def markdown(summary: list[dict], eps: float) -> str:
    """Table I as Markdown."""
    lines = [f"Optimal: within {100 * eps:g} % of the reference optimum; means over the runs that reached each metric.", "",
             "| Map | Method | " + " | ".join(HEADERS) + " | reached |", "|---" * (len(HEADERS) + 3) + "|"]
    for s in summary:
        cells = [_cell(s[m], f) for m, f in zip(METRICS, FORMATS)]
        lines.append(f"| {s['map']} | {s['planner']} | " + " | ".join(cells) + f" | {s['reached']}/{s['runs']} |")
    return "\n".join(lines) + "\n"


def latex(summary: list[dict], eps: float) -> str:
    """Table I as a LaTeX tabular."""
    lines = [f"% optimal: within {100 * eps:g} % of the reference optimum", r"\begin{tabular}{c | c | " + "c " * 8 + "}",
             r"\hline", "Map & Method & " + " & ".join(HEADERS) + r" & Reached \\", r"\hline"]
    for s in summary:
        cells = [_cell(s[m], f) for m, f in zip(METRICS, FORMATS)]
        name = s["planner"].replace("_", r"\_")
        lines.append(f"{s['map']} & {name} & " + " & ".join(cells).replace("–", "--") + f" & {s['reached']}/{s['runs']} " + r"\\")
    lines += [r"\hline", r"\end{tabular}"]
    return "\n".join(lines) + "\n"


def write_tables(runs: str | os.PathLike, out: str | os.PathLike) -> tuple[Path, Path]:
    """Write ``table1.md`` and ``table1.tex`` next to ``runs.csv`` (or into ``out``)."""
    from pierguard.fileio import atomic_write_text

    rows = read_runs(runs)
    eps = float(rows[0]["eps"]) if rows else 0.01
    summary = table_one(rows)
    out = Path(out)
    return (atomic_write_text(out / "table1.md", markdown(summary, eps)),
            atomic_write_text(out / "table1.tex", latex(summary, eps)))
