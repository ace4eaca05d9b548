"""Write the generated suite sections of ``benchmarks/RESULTS.md`` from finished benchmark folders.

    python benchmarks/make_results.py --paper results/paper --scalability results/scalability \\
        --generalisation results/generalisation --movingai results/movingai --ablation runs/ablation

Every option is optional: a suite named is rewritten from its folder, a suite not named keeps
the section the page already holds. The hand-kept sections above the marker line (the reading
guide, the targets, the maps of real size, inspection and simulation) are left as they are;
everything below the marker is written here, one section per suite, each opened by a comment
naming the suite. A section holds the command that reproduces it and the session it ran in
(date, source version, library versions); then, for Table I, the paper's table with one row per
planner and both maps side by side, and for the others the median time to 1 % of the reference
optimum (for Table III also the mean optimal iteration), one row per map and one column per
planner. Cells are copied as the folders print them. The folders keep the full tables
(``table1.md``, ``times.md``, ``ratios.md``, ``references.json``); the paper suite's figures
are copied into ``benchmarks/figures/``.
"""

from __future__ import annotations

import argparse
import json
import shutil
from pathlib import Path

from pierguard.fileio import atomic_write_text

HERE = Path(__file__).parent
RESULTS = HERE / "RESULTS.md"
MARKER = "<!-- Everything below is written by benchmarks/make_results.py; edit the suites' folders, not these lines. -->"
SUITE_TAG = "<!-- make_results: {} -->"
ORDER = ("paper", "scalability", "generalisation", "movingai", "ablation")
COMMANDS = {
    "paper": "pierguard bench benchmarks/suites/paper.toml --out results/paper --jobs 1",
    "scalability": "pierguard bench benchmarks/suites/scalability.toml --out results/scalability --jobs 1",
    "generalisation": "pierguard bench benchmarks/suites/generalisation.toml --out results/generalisation --jobs 1",
    "movingai": "pierguard bench benchmarks/suites/movingai.toml --out results/movingai --jobs 1",
    "ablation": "pierguard ablation --data data/ds30k --config configs/ablation.toml --out runs/ablation --problems 10 --seeds 5",
}
TITLES = {
    "paper": "Table I: the two representative maps",
    "scalability": "Table III: scalability",
    "generalisation": "Generalisation: pier structure families, seen in training and held out",
    "movingai": "Generalisation: crops of a public Moving AI map, held out",
    "ablation": "Table II: loss ablation",
}


def _sessions(folder: Path) -> str:
    """When and with what each run into ``folder`` was made (from its ``sessions.json``)."""
    held = json.loads((folder / "sessions.json").read_text(encoding="utf-8"))
    return "; ".join(f"{s['started_at']}, {s['jobs']} worker(s), source `{s['versions'].get('git', s['versions'].get('pierguard'))}`, "
                     f"numba {s['versions'].get('numba')}, onnxruntime {s['versions'].get('onnxruntime')}, "
                     f"ompl {s['versions'].get('ompl', 'not installed')}" for s in held)


def _read(path: Path) -> str:
    return path.read_text(encoding="utf-8").strip()


def _rows(markdown: str) -> tuple[list[str], list[list[str]]]:
    """The header and body rows of the first Markdown table in ``markdown``."""
    lines = [line for line in markdown.splitlines() if line.startswith("|")]
    cells = [[c.strip() for c in line.strip().strip("|").split("|")] for line in lines]
    if len(cells) < 2:
        return [], []
    return cells[0], [row for row in cells[2:] if len(row) == len(cells[0])]


def pivot(markdown: str, value: str) -> list[str]:
    """One row per map, one column per method, each cell the column ``value`` of the long table.

    The cells are copied as the long table prints them, so the figures are the measured ones;
    a method without a row for a map gets a dash.
    """
    header, body = _rows(markdown)
    if not body or value not in header:
        return []
    at_map, at_method, at_value = header.index("Map"), header.index("Method"), header.index(value)
    maps = list(dict.fromkeys(row[at_map] for row in body))
    methods = list(dict.fromkeys(row[at_method] for row in body))
    cell = {(row[at_map], row[at_method]): row[at_value] for row in body}
    lines = ["| Map | " + " | ".join(methods) + " |", "|---" * (len(methods) + 1) + "|"]
    lines += [f"| {m} | " + " | ".join(cell.get((m, meth), "–") for meth in methods) + " |" for m in maps]
    return lines


def by_method(markdown: str) -> list[str]:
    """The paper's long table (one row per map and method) as one row per method, each map's columns side by side."""
    header, body = _rows(markdown)
    if not body:
        return []
    at_map, at_method = header.index("Map"), header.index("Method")
    metrics = [h for i, h in enumerate(header) if i not in (at_map, at_method)]
    maps = list(dict.fromkeys(row[at_map] for row in body))
    methods = list(dict.fromkeys(row[at_method] for row in body))
    cell = {(row[at_map], row[at_method]): [c for i, c in enumerate(row) if i not in (at_map, at_method)] for row in body}
    blank = ["–"] * len(metrics)
    lines = ["| Method | " + " | ".join(f"{m}: {h}" for m in maps for h in metrics) + " |",
             "|---" * (1 + len(maps) * len(metrics)) + "|"]
    lines += [f"| {meth} | " + " | ".join(c for m in maps for c in cell.get((m, meth), blank)) + " |" for meth in methods]
    return lines


def colliding(markdown: str) -> str:
    """The methods whose returned paths failed the exact check, as one sentence."""
    header, body = _rows(markdown)
    if "colliding" not in header:
        return ""
    at = header.index("colliding")
    hits = [f"{row[0]} {row[1]} {row[at]}" for row in body if not row[at].startswith("0/")]
    return "Returned paths that fail PierGuard's exact check: " + ("; ".join(hits) if hits else "none") + "."


def _figures(folder: Path, prefix: str) -> list[str]:
    target = HERE / "figures"
    target.mkdir(exist_ok=True)
    lines = []
    for png in sorted(folder.glob("*.png")):
        name = f"{prefix}-{png.name}"
        shutil.copyfile(png, target / name)
        lines.append(f"![{prefix} {png.stem}](figures/{name})")
    return lines


def _suite(name: str, folder: Path) -> list[str]:
    """A bench suite's section: command, session, its tables in compact form."""
    table = folder / ("scalability.md" if name == "scalability" else "table1.md")
    times = _read(folder / "times.md")
    lines = [f"`{COMMANDS[name]}` ({_sessions(folder)})", ""]
    if name == "movingai":
        lines[0] = "`python benchmarks/movingai_crops.py A1.3dmap --out benchmarks/suites/maps/movingai`, then " + lines[0]
    if name == "paper":
        lines += ["Optimal: within 1 % of the reference optimum; means over the runs that reached each metric.", "",
                  *by_method(_read(table)), ""]
    elif name == "scalability":
        lines += ["Mean optimal iteration (over the runs that reached 1 % of the reference):", "",
                  *pivot(_read(table), "Optimal Iteration"), ""]
    lines += ["Median time to 1 % of the reference, seconds (all runs; inference included):", "",
              *pivot(times, "Time to optimal (s)"), "", colliding(times), ""]
    if name == "paper":
        lines += [" ".join(_figures(folder, "paper")), ""]
    return lines


def section(name: str, folder: Path) -> str:
    """The text of one generated section, its tag line first."""
    body = [f"`{COMMANDS[name]}`", "", _read(folder / "ablation.md"), ""] if name == "ablation" else _suite(name, folder)
    return "\n".join([SUITE_TAG.format(name), f"## {TITLES[name]}", "", *body]).strip() + "\n"


def split(page: str) -> tuple[str, dict[str, str]]:
    """The hand-kept head of the page (through the marker) and its generated sections by suite."""
    if MARKER not in page:
        raise SystemExit(f"{RESULTS} has no marker line; add it where the generated sections start: {MARKER}")
    head, tail = page.split(MARKER, 1)
    sections: dict[str, str] = {}
    for chunk in tail.split("<!-- make_results: ")[1:]:
        name, _, text = chunk.partition(" -->")
        sections[name] = SUITE_TAG.format(name) + text.rstrip() + "\n"
    return head + MARKER + "\n", sections


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    for name in ORDER:
        parser.add_argument(f"--{name}", type=Path, help=f"the {name} suite's folder (its section kept if not given)")
    args = parser.parse_args()
    head, sections = split(RESULTS.read_text(encoding="utf-8"))
    for name in ORDER:
        folder = getattr(args, name)
        if folder is not None:
            sections[name] = section(name, folder)
    body = "\n".join(sections[name] for name in ORDER if name in sections)
    atomic_write_text(RESULTS, head + "\n" + body)
    print(f"wrote {RESULTS}")


if __name__ == "__main__":
    main()
