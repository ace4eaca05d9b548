"""The ``list`` command: every registry's entries with their descriptions (:mod:`pierguard.catalogue`)."""

from __future__ import annotations

from typing import Annotated, Optional

import typer

from pierguard.catalogue import FAMILIES, rows
from pierguard.cli.common import out
from pierguard.errors import PierGuardError


def list_entries(
    family: Annotated[Optional[str], typer.Argument(help=f"One family: {', '.join(FAMILIES)} (default: all).")] = None,
    markdown: Annotated[bool, typer.Option("--markdown", help="Print Markdown tables (as the docs show them).")] = False,
) -> None:
    """List every registry's entries (planners, samplers, scenes, importers, ...) with their descriptions."""
    names = tuple(FAMILIES) if family is None else (FAMILIES.get(family).name,)
    if markdown:
        from pierguard.catalogue import markdown as as_markdown

        out.print(as_markdown(names), end="", markup=False, highlight=False)
        return
    for name in names:
        out.print(f"{name} ({FAMILIES[name].description}):", markup=False, highlight=False)
        try:
            header, table = rows(name)
        except PierGuardError as exc:  # a family whose extra is not installed
            if family is not None:
                raise
            out.print(f"  ({exc})", markup=False, highlight=False)
            continue
        width = max(len(row[0]) for row in table)
        for row in table:
            extra = "; ".join(f"{h} {v}" for h, v in zip(header[2:], row[2:]) if v)
            out.print(f"  {row[0]:<{width}}  {row[1]}" + (f" [{extra}]" if extra else ""), markup=False,
                      highlight=False)


COMMANDS = {"list": list_entries}
