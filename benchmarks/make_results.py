"""Assemble ``benchmarks/RESULTS.md`` from finished benchmark folders.

    python benchmarks/make_results.py --paper results/paper --scalability results/scalability \\
        --generalisation results/generalisation --movingai results/movingai --ablation runs/ablation \\
        --notes benchmarks/results-notes.md

``--movingai`` is optional: that suite needs a map that is downloaded, not shipped.
Copies the figures into ``benchmarks/figures/`` and writes the tables, the target
checks, the commands, the machine and the date. The notes file holds the reading of
the figures, kept by hand.
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import shutil
from pathlib import Path

from pierguard.fileio import atomic_write_text

HERE = Path(__file__).parent
COMMANDS = {
    "paper": "pierguard bench benchmarks/suites/paper.toml --out results/paper --jobs 1",
    "scalability": "pierguard bench benchmarks/suites/scalability.toml --out results/scalability --jobs 1",
    "generalisation": "pierguard bench benchmarks/suites/generalisation.toml --out results/generalisation --jobs 1",
    "movingai": "pierguard bench benchmarks/suites/movingai.toml --out results/movingai --jobs 1",
    "ablation": "pierguard ablation --data data/ds30k --config configs/ablation.toml --out runs/ablation --problems 10 --seeds 5",
}


def _machine() -> str:
    cpu = next((line.split(":", 1)[1].strip() for line in Path("/proc/cpuinfo").read_text().splitlines()
                if line.startswith("model name")), platform.processor()) if Path("/proc/cpuinfo").exists() else platform.processor()
    memory = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") / 2**30
    return f"{cpu}, {os.cpu_count()} cores, {memory:.0f} GiB, {platform.system()} {platform.release()}, Python {platform.python_version()}"


def _sessions(folder: Path) -> str:
    """When and with what each run into ``folder`` was made (from its ``sessions.json``)."""
    held = json.loads((folder / "sessions.json").read_text(encoding="utf-8"))
    return "; ".join(f"{s['started_at']}, {s['jobs']} worker(s), source `{s['versions'].get('git', s['versions'].get('pierguard'))}`, "
                     f"numba {s['versions'].get('numba')}, onnxruntime {s['versions'].get('onnxruntime')}, "
                     f"ompl {s['versions'].get('ompl', 'not installed')}" for s in held)


def _references(folder: Path) -> list[str]:
    held = json.loads((folder / "references.json").read_text(encoding="utf-8"))
    lines = ["| Problem | Straight line (m) | Reference optimum (m) | Detour | How | Computed |", "|---|---|---|---|---|---|"]
    for name, ref in sorted(held.items()):
        lines.append(f"| {name} | {ref['straight_line']:.3f} | {ref['cost']:.3f} | {100 * (ref['cost'] / ref['straight_line'] - 1):.2f} % "
                     f"| {ref['method']} ({ref['seconds']:.0f} s) | {ref['computed_at']} |")
    return lines


def _shipped_families() -> list[str]:
    """The map families the shipped model was trained on, from its card (old cards: the default families)."""
    from pierguard.heuristic.dataset import FAMILIES
    from pierguard.heuristic.runtime import shipped_card

    return list(shipped_card().get("data", {}).get("spec", {}).get("families", FAMILIES))


def _trained_families() -> str:
    return ", ".join(f"`{f}`" for f in _shipped_families()) + " maps (64^3 at 0.5 m)"


def _suite_families() -> str:
    """Which of the generalisation suite's families the shipped model saw in training."""
    trained = set(_shipped_families())
    structures = ("sheet_wall", "pile_bents", "fender_rows")
    seen = [f"`{f}`" for f in structures if f in trained]
    held = [f"`{f}`" for f in structures if f not in trained] + ["`demo_scan` (the demo pier imported from its scan)"]
    return (f"of the families below it saw {' and '.join(seen) or 'none'} and never saw {' and '.join(held)}; "
            "`random_boxes` (random boxes at 20 %, on 1 m voxels) lies between two of its families.")


def _figures(folder: Path, prefix: str) -> list[str]:
    target = HERE / "figures"
    target.mkdir(exist_ok=True)
    lines = []
    for png in sorted(folder.glob("*.png")):
        name = f"{prefix}-{png.name}"
        shutil.copyfile(png, target / name)
        lines.append(f"![{prefix} {png.stem}](figures/{name})")
    return lines


def _read(path: Path) -> str:
    return path.read_text(encoding="utf-8").strip()


def _tables(folder: Path, table: str) -> list[str]:
    """A suite's paper table, reference optima, times and ratios, as the lines of its section."""
    return [
        _read(folder / table), "",
        "### Reference optima", "", *_references(folder), "",
        "### Time to first solution and to the optimum, OMPL side by side", "", _read(folder / "times.md"), "",
        "### Ratios to PierGuard and the targets", "", _read(folder / "ratios.md"), "",
    ]


def _movingai(folder: Path | None) -> list[str]:
    """The Moving AI suite's section, or a line saying it was not run."""
    head = ["## Generalisation: crops of a public Moving AI map, held out", ""]
    if folder is None:
        return [*head, "Not run for this page (its map is downloaded, not shipped; see `benchmarks/suites/movingai.toml`).", ""]
    return [
        *head, "`python benchmarks/movingai_crops.py A1.3dmap --out benchmarks/suites/maps/movingai`, then "
        f"`{COMMANDS['movingai']}` ({_sessions(folder)})", "",
        "Two 64³ crops of the Warframe map `A1.3dmap` (Moving AI 3-D benchmarks), 1 m voxels, a point robot; "
        "the shipped model never saw such a map. One table per crop.", "",
        *_tables(folder, "table1.md"),
    ]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--paper", type=Path, required=True)
    parser.add_argument("--scalability", type=Path, required=True)
    parser.add_argument("--generalisation", type=Path, required=True)
    parser.add_argument("--movingai", type=Path, help="the Moving AI suite's folder (optional)")
    parser.add_argument("--ablation", type=Path, required=True)
    parser.add_argument("--notes", type=Path, required=True)
    args = parser.parse_args()
    today = datetime.date.today().isoformat()
    parts = [
        "# Benchmark results", "",
        f"One full run on {_machine()}, {today}. Regenerate this page with "
        "`python benchmarks/make_results.py --paper results/paper --scalability results/scalability "
        "--generalisation results/generalisation --movingai results/movingai --ablation runs/ablation "
        "--notes benchmarks/results-notes.md` after the commands below.", "",
        _read(args.notes), "",
        "## Table I: the two representative maps", "", f"`{COMMANDS['paper']}` ({_sessions(args.paper)})", "",
        *_tables(args.paper, "table1.md"),
        "### Figures", "", *_figures(args.paper, "paper"), "",
        "## Table III: scalability", "", f"`{COMMANDS['scalability']}` ({_sessions(args.scalability)})", "",
        *_tables(args.scalability, "scalability.md"),
        "## Generalisation: pier structure families, seen in training and held out", "",
        f"`{COMMANDS['generalisation']}` ({_sessions(args.generalisation)})", "",
        f"The shipped model was trained on {_trained_families()}; {_suite_families()} One table per family "
        "(the suite entry), then the times with OMPL side by side.", "",
        *_tables(args.generalisation, "table1.md"),
        *_movingai(args.movingai),
        "## Table II: loss ablation", "", f"`{COMMANDS['ablation']}`", "",
        _read(args.ablation / "ablation.md"), "",
    ]
    atomic_write_text(HERE / "RESULTS.md", "\n".join(parts) + "\n")
    print(f"wrote {HERE / 'RESULTS.md'}")


if __name__ == "__main__":
    main()
