"""Every registry of the package, listed: for ``pierguard list`` and the documentation.

Each pluggable family (:mod:`pierguard.registry`) is one :class:`Family` of
:data:`FAMILIES`, naming the registry it lists; a family's module is imported only when
it is listed, so listing the scenes imports no torch. :func:`markdown` gives the Markdown
of every registry (a table per family) for the docs.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass

from pierguard.errors import PierGuardError
from pierguard.registry import Registry

COLUMNS = ("suffixes", "kind", "trigger", "citation")
"""Spec fields a family's table shows besides the name and description, where its specs have them."""


@dataclass(frozen=True)
class Family:
    """A pluggable family: its registry (``"module:NAME"``, imported by :meth:`load`) and what installs it."""

    name: str
    description: str
    registry: str
    extra: str = ""
    """The extra (``pip install 'pierguard[EXTRA]'``) the registry's module needs, if any."""

    def load(self) -> Registry:
        """The family's registry.

        Raises
        ------
        PierGuardError
            When its module needs an extra that is not installed.
        """
        module, _, attr = self.registry.partition(":")
        try:
            return getattr(importlib.import_module(module), attr)
        except ModuleNotFoundError as exc:
            if not self.extra:
                raise
            raise PierGuardError(f"the {self.name} need {exc.name}: pip install 'pierguard[{self.extra}]'") from None


FAMILIES: Registry[Family] = Registry("family", (
    Family("planners", "named recipes: a tree strategy with a sampler (Table I, then the variants)",
           "pierguard.planners.registry:ALL_PLANNERS"),
    Family("samplers", "where a tree draws its next states; leaves, then combinators",
           "pierguard.sampling.registry:SAMPLERS"),
    Family("postprocess", "steps applied to a solution after the planner (plan --postprocess)",
           "pierguard.planners.postprocess:POSTPROCESS"),
    Family("scenes", "seeded map generators (generate KIND)", "pierguard.world.scenes:SCENES"),
    Family("importers", "map files read by import and by every command taking a map",
           "pierguard.world.formats:MAP_FORMATS"),
    Family("exporters", "mission formats written by export --format", "pierguard.mission.formats:EXPORTERS"),
    Family("patterns", "inspection patterns (inspect --pattern)", "pierguard.inspection.patterns:PATTERNS"),
    Family("faults", "fault kinds injected into a simulated run (simulate --fault KIND@T)",
           "pierguard.sim.faults:FAULTS"),
    Family("losses", "losses of the heuristic network (the loss ablation trains each)",
           "pierguard.heuristic.losses:LOSSES", extra="train"),
))
"""The families, in the order :func:`markdown` and ``pierguard list`` show them."""


def _text(value: object) -> str:
    """A spec field as one line of text (a tuple of suffixes space-separated, ``""`` as a folder)."""
    if isinstance(value, tuple):
        value = " ".join(v or "(folder)" for v in value)
    return str(value).replace("\n", " ")


def rows(family: str) -> tuple[list[str], list[list[str]]]:
    """The header and one row per entry of ``family``: name, description and the :data:`COLUMNS` its specs have."""
    registry = FAMILIES.get(family).load()
    specs = list(registry.values())
    extra = [c for c in COLUMNS if specs and all(hasattr(s, c) for s in specs)]
    header = ["name", "description", *extra]
    return header, [[spec.name, spec.description, *(_text(getattr(spec, c)) for c in extra)] for spec in specs]


def markdown(families: tuple[str, ...] | None = None, level: int = 2) -> str:
    """The Markdown of every registry (or of ``families``): a heading and a table per family.

    A family whose module needs an extra that is not installed gets a line saying so instead of its table.
    """
    parts = []
    for name in families if families is not None else tuple(FAMILIES):
        family = FAMILIES.get(name)
        parts.append(f"{'#' * level} {family.name.capitalize()}\n\n{family.description[0].upper()}"
                     f"{family.description[1:]}.\n")
        try:
            header, table = rows(name)
        except PierGuardError as exc:
            parts.append(f"*{exc}*\n")
            continue
        lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
        lines += ["| " + " | ".join([f"`{row[0]}`", *(cell.replace("|", "\\|") for cell in row[1:])]) + " |"
                  for row in table]
        parts.append("\n".join(lines) + "\n")
    return "\n".join(parts)
