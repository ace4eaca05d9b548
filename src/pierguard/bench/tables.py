"""The paper's tables from a ``runs.csv``, plus time-to-solution and ratio tables.

``table1.md`` / ``table1.tex``
    Table I: the mean of each metric per map and planner. Rows are grouped by suite
    entry (the problem name without its ``-index``) in the order the runs name them,
    planners in registry order,
    columns in the paper's order. A metric's mean is over the runs that reached it;
    the ``reached`` column says how many runs reached the optimum, so a mean over few
    runs is never mistaken for one over all. OMPL planners are left out (they report
    no nodes); they are in the times table.
``scalability.md``
    Table III: initial/optimal iterations and nodes of each planner per map.
``times.md``
    Every planner, OMPL's included: median time to the first solution and to the
    optimum (inference included; a run that never got there counts as infinite), how
    many reached it, and how many returned paths collide under the exact check.
``ratios.md``
    Baseline / PierGuard per map: mean optimal iteration (Table I planners) and
    median time to the optimum (all), with the targets they are held to.
"""

from __future__ import annotations

import csv
import os
from collections import defaultdict
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pierguard.planners.registry import ALL_PLANNERS, PLANNERS

METRICS = ("initial_iteration", "initial_nodes", "initial_time_s", "initial_cost",
           "optimal_iteration", "optimal_nodes", "optimal_time_s")
HEADERS = ("Initial Iteration", "Initial Nodes", "Initial Time (s)", "Initial Cost (m)",
           "Optimal Iteration", "Optimal Nodes", "Optimal Time (s)")
FORMATS = (".1f", ".1f", ".4f", ".2f", ".1f", ".1f", ".4f")


def read_runs(path: str | os.PathLike) -> list[dict]:
    """The rows of a ``runs.csv``."""
    with open(path, newline="", encoding="utf-8") as handle:
        return list(csv.DictReader(handle))


def planner_order(names) -> list[str]:
    """``names`` in registry order (Table I, then variants), OMPL planners after."""
    order = {name: i for i, name in enumerate(ALL_PLANNERS)}
    return sorted(names, key=lambda n: (order.get(n, len(order)), n))


def _value(row: dict, metric: str) -> float | None:
    return None if row[metric] in ("", "None") else float(row[metric])


def _groups(rows: list[dict]) -> dict[tuple[str, str], list[dict]]:
    groups: dict[tuple[str, str], list[dict]] = defaultdict(list)
    for row in rows:
        groups[(row["problem"].rsplit("-", 1)[0], row["planner"])].append(row)
    ranked = {name: i for i, name in enumerate(planner_order({planner for _, planner in groups}))}
    entries = {entry: i for i, entry in enumerate(dict.fromkeys(entry for entry, _ in groups))}
    return dict(sorted(groups.items(), key=lambda kv: (entries[kv[0][0]], ranked[kv[0][1]])))


def table_one(rows: list[dict]) -> list[dict]:
    """One summary per (map, planner) of the registry: metric means, runs, and runs that reached the optimum."""
    summary = []
    for (entry, planner), runs in _groups(rows).items():
        if planner not in ALL_PLANNERS:
            continue
        means = {}
        for metric in METRICS:
            values = [v for v in (_value(r, metric) for r in runs) if v is not None]
            means[metric] = float(np.mean(values)) if values else None
        reached = sum(_value(r, "optimal_iteration") is not None for r in runs)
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


def scalability(summary: list[dict], eps: float) -> str:
    """Table III as Markdown: iterations and nodes of each planner per map."""
    keys = ("initial_iteration", "initial_nodes", "optimal_iteration", "optimal_nodes")
    lines = [f"Optimal: within {100 * eps:g} % of the reference optimum; means over the runs that reached each metric.", "",
             "| Map | Method | Initial Iteration | Initial Nodes | Optimal Iteration | Optimal Nodes | reached |",
             "|---|---|---|---|---|---|---|"]
    for s in summary:
        cells = [_cell(s[k], ".1f") for k in keys]
        lines.append(f"| {s['map']} | {s['planner']} | " + " | ".join(cells) + f" | {s['reached']}/{s['runs']} |")
    return "\n".join(lines) + "\n"


def _median_time(runs: list[dict], metric: str) -> float:
    return float(np.median([np.inf if _value(r, metric) is None else _value(r, metric) for r in runs]))


def times(rows: list[dict]) -> list[dict]:
    """Per (map, planner), OMPL's included: median times to first and optimal, reached and colliding counts."""
    found = []
    for (entry, planner), runs in _groups(rows).items():
        valid = [r["path_valid"] for r in runs if r["path_valid"] not in ("", "None")]
        found.append({"map": entry, "planner": planner, "runs": len(runs),
                      "first": _median_time(runs, "initial_time_s"), "optimal": _median_time(runs, "optimal_time_s"),
                      "inference": float(np.median([_value(r, "heuristic_time_s") or 0.0 for r in runs])),
                      "solved": sum(_value(r, "initial_time_s") is not None for r in runs),
                      "reached": sum(_value(r, "optimal_time_s") is not None for r in runs),
                      "colliding": sum(v == "False" for v in valid), "paths": len(valid)})
    return found


def _seconds(value: float) -> str:
    return "not reached" if not np.isfinite(value) else f"{value:.4f}"


def times_markdown(found: list[dict], eps: float) -> str:
    """The times table as Markdown."""
    lines = [f"Medians over all runs (a run that never got there counts as infinite); optimal: within {100 * eps:g} % "
             "of the reference optimum; inference included; colliding: returned paths that fail the exact check.", "",
             "| Map | Method | Time to first (s) | Time to optimal (s) | of which inference (s) | solved | reached | colliding |",
             "|---|---|---|---|---|---|---|---|"]
    for f in found:
        lines.append(f"| {f['map']} | {f['planner']} | {_seconds(f['first'])} | {_seconds(f['optimal'])} | {f['inference']:.4f} | "
                     f"{f['solved']}/{f['runs']} | {f['reached']}/{f['runs']} | {f['colliding']}/{f['paths']} |")
    return "\n".join(lines) + "\n"


GEOMETRIC = ("informed_rrt_star", "guild_rrt_star", "rrt_star_connect", "brrt_star_dwa", "cyl_irrt_star", "rbi_rrt_star")
"""The geometric-heuristic baselines of the optimal-iteration target."""


@dataclass(frozen=True)
class Targets:
    """The ratios a suite holds PierGuard to (its ``[targets]`` table); each is baseline / PierGuard, at least.

    Attributes
    ----------
    rrt_star, best_geometric, neural : float
        Optimal-iteration ratios of RRT*, the best of :data:`GEOMETRIC`, and Neural RRT*.
    ompl_time : float
        Median-time-to-optimal ratio of every OMPL planner in the suite.
    """

    rrt_star: float = 10.0
    best_geometric: float = 3.0
    neural: float = 1.5
    ompl_time: float = 1.0


def ratios(summary: list[dict], found: list[dict], ours: str = "pierguard", targets: Targets = Targets()) -> str:
    """Baseline / ``ours`` per map as Markdown, with the suite's targets checked."""
    lines = []
    for entry in dict.fromkeys([s["map"] for s in summary] + [f["map"] for f in found]):
        mine = next((s for s in summary if s["map"] == entry and s["planner"] == ours), None)
        my_time = next((f["optimal"] for f in found if f["map"] == entry and f["planner"] == ours), None)
        if mine is None or my_time is None:
            continue
        lines += [f"### {entry}", "", f"| Baseline | Optimal iteration / {ours} | Median time to optimal / {ours} |",
                  "|---|---|---|"]
        iteration = {s["planner"]: s["optimal_iteration"] for s in summary if s["map"] == entry}
        for f in (f for f in found if f["map"] == entry and f["planner"] != ours):
            it = iteration.get(f["planner"])
            it_ratio = "–" if it is None or mine["optimal_iteration"] is None else f"{it / mine['optimal_iteration']:.2f}"
            time_ratio = "–" if not np.isfinite(my_time) else (
                "∞ (not reached)" if not np.isfinite(f["optimal"]) else f"{f['optimal'] / my_time:.2f}")
            lines.append(f"| {f['planner']} | {it_ratio} | {time_ratio} |")
        lines += ["", *_best_on_table_one(entry, summary, ours),
                  *_targets(entry, iteration, mine["optimal_iteration"], my_time, found, targets), ""]
    return "\n".join(lines) + "\n" if lines else "No PierGuard runs to compare with.\n"


def _best_on_table_one(entry: str, summary: list[dict], ours: str) -> list[str]:
    """Whether ``ours`` has the lowest mean of every Table I metric among the nine planners."""
    rows = [s for s in summary if s["map"] == entry and s["planner"] in PLANNERS]
    mine = next(s for s in summary if s["map"] == entry and s["planner"] == ours)
    missed = []
    for metric, header, spec in zip(METRICS, HEADERS, FORMATS):
        values = [s for s in rows if s[metric] is not None]
        best = min(values, key=lambda s: s[metric]) if values else None
        if best is not None and (mine[metric] is None or best[metric] < mine[metric]):
            missed.append(f"{header} ({_cell(mine[metric], spec)} vs {best['planner']} {_cell(best[metric], spec)})")
    won = len(METRICS) - len(missed)
    verdict = "met" if not missed else "MISSED on " + "; ".join(missed)
    return [f"- PierGuard best on every Table I metric: {won}/{len(METRICS)}, {verdict}"]


def _targets(entry: str, iteration: dict, mine: float | None, my_time: float, found: list[dict],
             targets: Targets) -> list[str]:
    def check(label: str, ratio: float | None, goal: float) -> str:
        if ratio is None:
            return f"- {label}: not measurable"
        verdict = "met" if ratio >= goal else f"MISSED by {goal / ratio:.2f}x"
        shown = "∞ (never reached)" if not np.isfinite(ratio) else f"{ratio:.2f}"
        return f"- {label}: {shown} (target >= {goal:g}) {verdict}"

    def over(name: str | None) -> float | None:
        return None if name is None or iteration.get(name) is None or mine is None else iteration[name] / mine

    geometric = [g for g in GEOMETRIC if iteration.get(g) is not None]
    best = min(geometric, key=lambda g: iteration[g]) if geometric else None
    lines = [check("RRT* / PierGuard optimal iteration", over("rrt_star") if "rrt_star" in iteration else None,
                   targets.rrt_star),
             check(f"best geometric ({best}) / PierGuard optimal iteration", over(best), targets.best_geometric),
             check("Neural RRT* / PierGuard optimal iteration",
                   over("neural_rrt_star") if "neural_rrt_star" in iteration else None, targets.neural)]
    for f in (f for f in found if f["map"] == entry and f["planner"].startswith("ompl:")):
        ratio = f["optimal"] / my_time if np.isfinite(my_time) else None
        lines.append(check(f"{f['planner']} / PierGuard median time to optimal", ratio, targets.ompl_time))
    return lines


def write_tables(runs: str | os.PathLike, out: str | os.PathLike, kind: str = "table1",
                 targets: Targets = Targets()) -> list[Path]:
    """Write the tables of a ``runs.csv`` into ``out``: Table I (or Table III for
    ``kind="scalability"``), the times table and the ratios; return the files."""
    from pierguard.fileio import atomic_write_text

    rows = read_runs(runs)
    eps = float(rows[0]["eps"]) if rows else 0.01
    summary = table_one(rows)
    found = times(rows)
    out = Path(out)
    if kind == "scalability":
        written = [atomic_write_text(out / "scalability.md", scalability(summary, eps))]
    else:
        written = [atomic_write_text(out / "table1.md", markdown(summary, eps)),
                   atomic_write_text(out / "table1.tex", latex(summary, eps))]
    return written + [atomic_write_text(out / "times.md", times_markdown(found, eps)),
                      atomic_write_text(out / "ratios.md", ratios(summary, found, targets=targets))]
