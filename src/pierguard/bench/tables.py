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
    median time to the optimum (all), then every target checked (the time ratios with
    a paired bootstrap interval over the runs), and PierGuard's own variants against it.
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


def _times(runs: list[dict], metric: str) -> np.ndarray:
    """``metric`` of each run, infinite where the run never got there."""
    return np.array([np.inf if _value(r, metric) is None else _value(r, metric) for r in runs], dtype=np.float64)


def _median_time(runs: list[dict], metric: str) -> float:
    return float(np.median(_times(runs, metric)))


def times(rows: list[dict]) -> list[dict]:
    """Per (map, planner), OMPL's included: median times to first and optimal, reached and colliding counts,
    and each run's times by ``(problem, seed)`` (infinite where never reached) for the paired intervals."""
    found = []
    for (entry, planner), runs in _groups(rows).items():
        valid = [r["path_valid"] for r in runs if r["path_valid"] not in ("", "None")]
        found.append({"map": entry, "planner": planner, "runs": len(runs),
                      "first": _median_time(runs, "initial_time_s"), "optimal": _median_time(runs, "optimal_time_s"),
                      "inference": float(np.median([_value(r, "heuristic_time_s") or 0.0 for r in runs])),
                      "solved": sum(_value(r, "initial_time_s") is not None for r in runs),
                      "reached": sum(_value(r, "optimal_time_s") is not None for r in runs),
                      "colliding": sum(v == "False" for v in valid), "paths": len(valid),
                      "by_run": {(r["problem"], r["seed"]): r for r in runs}})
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


@dataclass(frozen=True)
class Targets:
    """The ratios a suite holds PierGuard to (its ``[targets]`` table); each is baseline / PierGuard, at least.

    The other planners are those of Table I (:data:`~pierguard.planners.registry.PLANNERS`) but
    PierGuard; its own variants are reported beside it, not held as rivals.

    Attributes
    ----------
    rrt_star, best_other, neural : float
        Mean optimal iteration of RRT*, of the other planner with the fewest, and of Neural RRT*.
    time : float
        Median time to optimal of the fastest other planner.
    ompl_time : float
        Median time to optimal of the fastest OMPL planner in the suite.
    first_time : float
        Median time to the first solution of RRT*-Connect (PierGuard's strategy without a region).
    """

    rrt_star: float = 10.0
    best_other: float = 3.0
    neural: float = 1.5
    time: float = 1.0
    ompl_time: float = 10.0
    first_time: float = 1.0


CONNECT = "rrt_star_connect"
"""The planner PierGuard must solve at least as often as, and find its first solution no later than."""
COMPARED = {"pierguard_corridor": "the A* corridor computed at run time instead of the network",
            "pierguard_unguided": "no region at all",
            "pierguard_untightened": "its solutions not pulled tight",
            "pierguard_no_handover": "its region kept for the whole run",
            "pierguard_unsharpened": "its region sampled by the probability itself, not its cube"}
"""PierGuard's own variants whose time to optimal is reported against it (no target)."""
INTERVAL = (5, 95)
"""Percentiles of the paired bootstrap interval of a time ratio."""


def time_ratio_interval(other: list[dict], mine: list[dict], metric: str = "optimal_time_s", draws: int = 2000,
                        seed: int = 0) -> tuple[float, float]:
    """Paired bootstrap interval (:data:`INTERVAL`) of median(``other``) / median(``mine``) over ``metric``.

    Parameters
    ----------
    other, mine : list of dict
        Runs of two planners on the same ``(problem, seed)`` pairs, in the same order.
    draws : int
        Bootstrap resamples of the pairs; ``seed`` fixes them.

    Returns
    -------
    tuple of float
        The interval; a run that never got there counts as infinite, a resample where neither
        median is finite is left out, and ``(nan, nan)`` means none was left or no runs were given.
    """
    if not other:
        return (np.nan, np.nan)
    a, b = _times(other, metric), _times(mine, metric)
    pick = np.random.default_rng(seed).integers(0, len(a), (draws, len(a)))
    top, bottom = np.median(a[pick], axis=1), np.median(b[pick], axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        ratio = np.where(np.isinf(bottom), np.where(np.isinf(top), np.nan, 0.0), top / bottom)
    ratio = ratio[~np.isnan(ratio)]
    if not len(ratio):
        return (np.nan, np.nan)
    return (float(np.percentile(ratio, INTERVAL[0], method="lower")),
            float(np.percentile(ratio, INTERVAL[1], method="higher")))


def _shown(ratio: float) -> str:
    return "∞ (never reached)" if not np.isfinite(ratio) else f"{ratio:.2f}"


def _paired(other: dict, mine: dict) -> tuple[list[dict], list[dict]]:
    keys = [k for k in mine["by_run"] if k in other["by_run"]]
    return [other["by_run"][k] for k in keys], [mine["by_run"][k] for k in keys]


def _with_interval(other: dict, mine: dict, metric: str, ratio: float) -> str:
    if np.isnan(ratio):
        return "– (neither median gets there)"
    lo, hi = time_ratio_interval(*_paired(other, mine), metric=metric)
    if np.isnan(lo):
        return _shown(ratio)
    bound = lambda v: "∞" if np.isinf(v) else f"{v:.2f}"
    return f"{_shown(ratio)} ({INTERVAL[1] - INTERVAL[0]} % interval {bound(lo)}-{bound(hi)})"


def ratios(summary: list[dict], found: list[dict], ours: str = "pierguard", targets: Targets = Targets()) -> str:
    """Baseline / ``ours`` per map as Markdown, with the suite's targets checked."""
    lines = []
    for entry in dict.fromkeys([s["map"] for s in summary] + [f["map"] for f in found]):
        here = [f for f in found if f["map"] == entry]
        mine = next((s for s in summary if s["map"] == entry and s["planner"] == ours), None)
        my_time = next((f for f in here if f["planner"] == ours), None)
        if mine is None or my_time is None:
            continue
        others = [f for f in here if f["planner"] != ours]
        lines += [f"### {entry}", "", f"| Baseline | Optimal iteration / {ours} | Median time to optimal / {ours} |",
                  "|---|---|---|"]
        iteration = {s["planner"]: s["optimal_iteration"] for s in summary if s["map"] == entry}
        for f in others:
            it = iteration.get(f["planner"])
            it_ratio = "–" if it is None or mine["optimal_iteration"] is None else f"{it / mine['optimal_iteration']:.2f}"
            time_ratio = "–" if not np.isfinite(my_time["optimal"]) else (
                "∞ (not reached)" if not np.isfinite(f["optimal"]) else f"{f['optimal'] / my_time['optimal']:.2f}")
            lines.append(f"| {f['planner']} | {it_ratio} | {time_ratio} |")
        rivals = [f for f in others if f["planner"] in PLANNERS]
        ompl = [f for f in others if f["planner"].startswith("ompl:")]
        lines += ["", *_best_on_table_one(entry, summary, ours),
                  *_targets(iteration, mine["optimal_iteration"], my_time, rivals, ompl, targets),
                  *_compared(my_time, [f for f in others if f["planner"] in COMPARED]), ""]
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


def _check(label: str, ratio: float | None, goal: float, shown: str | None = None) -> str:
    if ratio is None or np.isnan(ratio):
        return f"- {label}: not measurable"
    verdict = "met" if ratio >= goal else f"MISSED by {goal / ratio:.2f}x" if ratio > 0 else "MISSED (never reached)"
    return f"- {label}: {shown or _shown(ratio)} (target >= {goal:g}) {verdict}"


def _over(other: float, mine: float) -> float:
    """``other`` / ``mine`` for times where either may be infinite (never reached); nan when both are."""
    if np.isinf(mine):
        return np.nan if np.isinf(other) else 0.0
    return other / mine


def _targets(iteration: dict, mine_iteration: float | None, mine: dict, rivals: list[dict], ompl: list[dict],
             targets: Targets) -> list[str]:
    """The target lines of one suite entry: iterations, times (with their intervals), solves and collisions."""
    def over(name: str | None) -> float | None:
        return None if name is None or iteration.get(name) is None or mine_iteration is None else iteration[name] / mine_iteration

    others = [name for name in iteration if name in PLANNERS and name != mine["planner"] and iteration[name] is not None]
    fewest = min(others, key=lambda g: iteration[g]) if others else None
    lines = [_check("RRT* / PierGuard optimal iteration", over("rrt_star") if "rrt_star" in iteration else None,
                    targets.rrt_star),
             _check(f"best other ({fewest}) / PierGuard optimal iteration", over(fewest), targets.best_other),
             _check("Neural RRT* / PierGuard optimal iteration",
                    over("neural_rrt_star") if "neural_rrt_star" in iteration else None, targets.neural)]
    for label, group, goal in (("fastest other", rivals, targets.time), ("fastest OMPL", ompl, targets.ompl_time)):
        if group:
            best = min(group, key=lambda f: f["optimal"])
            ratio = _over(best["optimal"], mine["optimal"])
            lines.append(_check(f"{label} ({best['planner']}) / PierGuard median time to optimal", ratio, goal,
                                _with_interval(best, mine, "optimal_time_s", ratio)))
    connect = next((f for f in rivals if f["planner"] == CONNECT), None)
    if connect is not None:
        ratio = _over(connect["first"], mine["first"])
        lines.append(_check(f"{CONNECT} / PierGuard median time to first solution", ratio, targets.first_time,
                            _with_interval(connect, mine, "initial_time_s", ratio)))
        lines.append(_solves(mine, connect))
    lines.append(f"- PierGuard's colliding paths: {mine['colliding']}/{mine['paths']} (target 0) "
                 + ("met" if mine["colliding"] == 0 else "MISSED"))
    return lines


def _solves(mine: dict, connect: dict) -> str:
    """Whether ``mine`` found a first solution at least as often as ``connect`` on every problem of the entry."""
    def per_problem(found: dict) -> dict[str, int]:
        counts: dict[str, int] = defaultdict(int)
        for (problem, _), row in found["by_run"].items():
            counts[problem] += _value(row, "initial_time_s") is not None
        return counts

    ours, theirs = per_problem(mine), per_problem(connect)
    behind = [p for p in theirs if ours.get(p, 0) < theirs[p]]
    verdict = "met" if not behind else "MISSED on " + ", ".join(f"{p} ({ours.get(p, 0)} vs {theirs[p]})" for p in behind)
    return (f"- solved at least as often as {CONNECT} on every problem: PierGuard {mine['solved']}/{mine['runs']}, "
            f"{CONNECT} {connect['solved']}/{connect['runs']}, {verdict}")


def _compared(mine: dict, variants: list[dict]) -> list[str]:
    """PierGuard's own variants against it (no target): their median time to optimal / PierGuard's."""
    return [f"- {f['planner']} ({COMPARED[f['planner']]}) / PierGuard median time to optimal: "
            f"{_with_interval(f, mine, 'optimal_time_s', _over(f['optimal'], mine['optimal']))}; "
            f"reached {f['reached']}/{f['runs']} against {mine['reached']}/{mine['runs']}" for f in variants]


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
