"""The package's layering, enforced: no module imports against the table of docs/concepts/architecture.md.

The table below is that page's allowed-import table as data (with the
bottom tier ``errors``, ``fileio``, ``progress``, ``limits``, ``workers``, ``registry`` and
``_numba_cache`` open to every package; ``catalogue``, the listing of every registry, sits
beside ``cli``). Every module of the package is parsed with ``ast``; an import of another
top-level part that its own part may not use fails the test and names it.
"""

import ast
import re
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "src" / "pierguard"
LAZY = re.compile(r"pierguard(\.[a-z_0-9]+)+:[A-Za-z_0-9]+")
"""A ``"module:function"`` reference, imported on first use, that the table covers as an import."""
BOTTOM = {"errors", "fileio", "progress", "limits", "workers", "_numba_cache", "registry"}
BELOW_BENCH = {"world", "collision", "search", "problems", "sampling", "planners", "heuristic", "inspection",
               "mission", "sim"}
ALLOWED = {
    **{part: set() for part in ("errors", "fileio", "progress", "_numba_cache")},
    "limits": {"errors"},
    "workers": {"errors"},
    "registry": {"errors"},
    "world": set(),
    "collision": {"world"},
    "search": {"world", "collision"},
    "problems": {"world", "collision", "search"},
    "sampling": {"world", "collision", "problems"},
    "planners": {"sampling", "problems", "collision", "search", "world"},
    "heuristic": {"problems", "search", "world"},
    "inspection": {"planners", "problems", "collision", "world"},
    "mission": {"planners", "collision", "world"},
    "sim": {"mission", "inspection", "collision", "problems", "planners", "world"},
    "bench": BELOW_BENCH,
    "viz": BELOW_BENCH,
    "catalogue": BELOW_BENCH,
    "cli": BELOW_BENCH | {"bench", "viz", "catalogue"},
    "__init__": {"world", "problems", "planners", "collision", "search", "sampling", "heuristic", "mission"},
    "__main__": {"cli"},
}


def part_of(path: Path, root: Path) -> str:
    """The top-level part a module belongs to: its subpackage, or the module's own name."""
    relative = path.relative_to(root)
    return relative.parts[0] if len(relative.parts) > 1 else relative.stem


def imported_parts(tree: ast.AST) -> list[tuple[int, str]]:
    """(line, top-level part) of every ``pierguard`` import in a module."""
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names = [node.module] if node.module != "pierguard" else [f"pierguard.{a.name}" for a in node.names]
        elif isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        else:
            continue
        for name in names:
            parts = name.split(".")
            if parts[0] == "pierguard" and len(parts) > 1:
                found.append((node.lineno, parts[1]))
    for node in ast.walk(tree):  # "pierguard.part.module:function", a registry's entry imported on first use
        if isinstance(node, ast.Constant) and isinstance(node.value, str) and LAZY.fullmatch(node.value):
            found.append((node.lineno, node.value.split(".")[1].split(":")[0]))
    return found


def violations(root: Path = PACKAGE) -> list[str]:
    """One line per import against the table (and per module outside it) below ``root``."""
    bad = []
    for path in sorted(root.rglob("*.py")):
        part = part_of(path, root)
        if part not in ALLOWED:
            bad.append(f"{path.relative_to(root)}: part {part!r} is not in the layering table")
            continue
        allowed = ALLOWED[part] | ({part} if part in BOTTOM else BOTTOM | {part})
        for line, target in imported_parts(ast.parse(path.read_text(encoding="utf-8"))):
            if target not in allowed:
                bad.append(f"{path.relative_to(root)}:{line}: {part} may not import {target}")
    return bad


def test_every_import_follows_the_layering_table():
    assert violations() == []


@pytest.mark.parametrize("module, line, message", [
    ("world/extra.py", "from pierguard.planners.api import plan", "world may not import planners"),
    ("search/extra.py", "from pierguard.problems.problem import Problem", "search may not import problems"),
    ("planners/extra.py", "import pierguard.heuristic.runtime", "planners may not import heuristic"),
    ("errors.py", "from pierguard.world.grid import OccupancyGrid", "errors may not import world"),
    ("heuristic/extra.py", "from pierguard import planners", "heuristic may not import planners"),
    ("world/extra.py", "READER = 'pierguard.sim.run:simulate'", "world may not import sim"),
])
def test_a_forbidden_import_is_caught(tmp_path, module, line, message):
    target = tmp_path / "pierguard" / module
    target.parent.mkdir(parents=True, exist_ok=True)
    target.write_text(f"import numpy\nfrom pierguard.errors import PierGuardError\n{line}\n")
    assert violations(tmp_path / "pierguard") == [f"{module}:3: {message}"]
