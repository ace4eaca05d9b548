"""Every command and code block of the getting-started page and the tutorials runs, in order, as written.

A page is one walk: its ``bash`` and ``console`` blocks run in bash (``-e``, ``-o pipefail``) and
its ``python`` blocks in one Python namespace, in the order they appear, in a fresh folder
that holds what a clone holds for them (a copy of ``examples/``, ``configs/`` and
``benchmarks/`` linked). The venv's ``bin`` comes first on ``PATH``, so the pages' bare
``pierguard`` and ``python`` are the ones under test. ``text`` blocks are not run.
"""

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
DOCS = ROOT / "docs"
WALKS = [DOCS / "getting-started.md", *sorted((DOCS / "tutorials").glob("*.md"))]
FENCE = re.compile(r"^```(\w+)[^\n]*\n(.*?)^```\s*$", re.S | re.M)
RUN = ("bash", "console", "python")
WALKS = [page for page in WALKS if page.name != "index.md"]


def blocks(text: str) -> list[tuple[str, str, int]]:
    """The fenced blocks of ``text`` to run: (language, code, line of the fence), in order."""
    found = []
    for match in FENCE.finditer(text):
        language, code = match.group(1), match.group(2)
        if language in RUN:
            if language == "console":  # commands after '$ ', output lines left out
                code = "\n".join(line[2:] for line in code.splitlines() if line.startswith("$ ")) + "\n"
            found.append((language, code, text.count("\n", 0, match.start()) + 1))
    return found


def clone_folder(folder: Path) -> None:
    """Give ``folder`` what a walk reads from the root of a clone."""
    shutil.copytree(ROOT / "examples", folder / "examples", ignore=shutil.ignore_patterns("pier_scan.xyz", "__pycache__"))
    for name in ("configs", "benchmarks", "scripts"):
        (folder / name).symlink_to(ROOT / name)


def test_every_walk_has_blocks_and_no_unknown_fences():
    assert len(WALKS) >= 6
    for page in WALKS:
        text = page.read_text(encoding="utf-8")
        assert blocks(text), page.name
        languages = {m.group(1) for m in FENCE.finditer(text)}
        assert languages <= {"bash", "console", "python", "text", "toml"}, (page.name, languages)


def test_the_api_tour_imports_only_the_public_subpackages():
    code = "".join(c for language, c, _ in blocks((DOCS / "tutorials" / "python-api.md").read_text(encoding="utf-8"))
                   if language == "python")
    deep = [line for line in code.splitlines() if line.startswith("from pierguard.")]
    assert deep and all(line.split()[1].count(".") == 1 for line in deep), deep  # pierguard.<subpackage> only


@pytest.mark.slow
@pytest.mark.parametrize("page", WALKS, ids=[p.stem for p in WALKS])
def test_walk_runs(page, tmp_path, monkeypatch):
    clone_folder(tmp_path)
    env = dict(os.environ, PATH=os.pathsep.join([str(Path(sys.executable).parent), os.environ.get("PATH", "")]),
               COLUMNS="100")
    monkeypatch.chdir(tmp_path)
    scope = {"__name__": "__main__"}
    for language, code, line in blocks(page.read_text(encoding="utf-8")):
        where = f"{page.relative_to(ROOT)}:{line}"
        if language == "python":
            exec(compile(code, where, "exec"), scope)
            continue
        done = subprocess.run(["bash", "-e", "-o", "pipefail", "-c", code], cwd=tmp_path, env=env,
                              capture_output=True, text=True, timeout=300)
        assert done.returncode == 0, f"{where} exited {done.returncode}:\n{code}\n{done.stdout[-3000:]}\n{done.stderr[-3000:]}"
