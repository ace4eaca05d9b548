"""MkDocs hooks: the repository's own records (results, contributing, changelog) as pages of the site.

The benchmark scripts' page (``benchmark-scripts.md``) is made the same way, from each
script's module docstring, and the registries' page (``registries.md``) from
:func:`pierguard.catalogue.markdown`, the tables ``pierguard list`` prints.

``benchmarks/RESULTS.md``, ``CONTRIBUTING.md`` and ``CHANGELOG.md`` live where the
project keeps them; each becomes a page at the root of the site, read when the site is
built, so the site never holds a stale copy. A file not written yet becomes a short
page that says so. Their relative links are rewritten for the site: a link to another
of these records or to a page under ``docs/`` points at that page, an image is copied
into the site beside it, and a link to any other file of the repository becomes its
path in code.
"""

from __future__ import annotations

import ast
import posixpath
import re
from pathlib import Path

from mkdocs.structure.files import File

ROOT = Path(__file__).resolve().parents[1]
RECORDS = {
    "results.md": ("benchmarks/RESULTS.md", "Results"),
    "contributing.md": ("CONTRIBUTING.md", "Contributing"),
    "changelog.md": ("CHANGELOG.md", "Changelog"),
}
"""Site page -> (the repository file it shows, its title when the file does not exist yet)."""
PAGES = {source: page for page, (source, _) in RECORDS.items()} | {"README.md": "index.md"}
IMAGES = (".png", ".svg", ".jpg", ".jpeg", ".gif")
LINK = re.compile(r"(!?)\[([^\]]*)\]\(([^)\s]+)\)")


def _site_target(source: str, target: str, images: set[str]) -> str | None:
    """Where the link ``target`` of the repository file ``source`` points on the site (None: not a page)."""
    path, _, anchor = target.partition("#")
    repo_path = posixpath.normpath(posixpath.join(posixpath.dirname(source), path))
    suffix = f"#{anchor}" if anchor else ""
    if repo_path in PAGES:
        return PAGES[repo_path] + suffix
    if repo_path.startswith("docs/") and (ROOT / repo_path).is_file():
        return repo_path.removeprefix("docs/") + suffix
    if repo_path.lower().endswith(IMAGES) and (ROOT / repo_path).is_file():
        images.add(repo_path)
        return f"repo/{repo_path}"
    return None


def rewrite_links(source: str, text: str, images: set[str]) -> str:
    """``text`` of the repository file ``source`` with its relative links pointed at the site (images collected)."""

    def replace(match: re.Match) -> str:
        bang, label, target = match.groups()
        if re.match(r"^[a-z][a-z0-9+.-]*:", target) or target.startswith(("#", "/")):
            return match.group(0)
        site = _site_target(source, target, images)
        if site is not None:
            return f"{bang}[{label}]({site})"
        return f"{label} (`{posixpath.normpath(posixpath.join(posixpath.dirname(source), target))}`)"

    return LINK.sub(replace, text)


def scripts_page() -> str:
    """A page listing every ``benchmarks/*.py`` with the first paragraph of its docstring and how to run it."""
    lines = ["# The benchmark scripts", "",
             "Each script in `benchmarks/` says in its module docstring what it measures and how to run it;",
             "this page lists them, read from those docstrings when the site is built.", ""]
    for path in sorted((ROOT / "benchmarks").glob("*.py")):
        doc = ast.get_docstring(ast.parse(path.read_text(encoding="utf-8"))) or ""
        paragraphs = [p.strip() for p in doc.split("\n\n") if p.strip()]
        run = next((p for p in paragraphs if p.startswith("Run:")), None)
        lines += [f"## `{path.name}`", "", paragraphs[0] if paragraphs else "", ""]
        if run is not None and run is not paragraphs[0]:
            lines += [run, ""]
    return "\n".join(lines)


def registries_page() -> str:
    """Every registry of the package as a table per family (what ``pierguard list`` prints)."""
    from pierguard.catalogue import markdown

    return ("# Registries\n\nEvery pluggable family (planners, samplers, scenes, importers, exporters, ...) is one\n"
            "registry of name -> spec, built in one place; `pierguard list [FAMILY]` prints the same tables.\n"
            "[CONTRIBUTING.md](contributing.md) says how to add an entry.\n\n" + markdown())


def on_files(files, config):
    """Add the records, the benchmark scripts' and the registries' pages, and the images they show."""
    files.append(File.generated(config, "benchmark-scripts.md", content=scripts_page()))
    files.append(File.generated(config, "registries.md", content=registries_page()))
    images: set[str] = set()
    for page, (source, title) in RECORDS.items():
        path = ROOT / source
        if path.is_file():
            text = rewrite_links(source, path.read_text(encoding="utf-8"), images)
        else:
            text = f"# {title}\n\nThe project keeps this record in `{source}`; it has not been written yet.\n"
        files.append(File.generated(config, page, content=text))
    for image in sorted(images):
        files.append(File.generated(config, f"repo/{image}", abs_src_path=str(ROOT / image)))
    return files
