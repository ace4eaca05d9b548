"""One convention for every pluggable family: a read-only mapping of name -> spec.

A family (planners, samplers, scenes, importers, exporters, post-processing, losses,
inspection patterns, fault kinds) is one :class:`Registry` built in one place. A spec
is a frozen dataclass with at least ``name``, ``description`` and the callable that
does the work; the registry maps names to specs, refuses a second spec of the same
name and reports an unknown name with the names it knows::

    EXPORTERS = Registry("exporter", [Exporter("csv", ...), Exporter("json", ...), ...])
    EXPORTERS["csv"]                    # a Mapping: [], in, iteration, len
    EXPORTERS.get("cvs")                # PierGuardError: unknown exporter 'cvs': one of csv, json, ...

Tests add an entry for the length of a ``with`` block::

    with EXPORTERS.temporarily(Exporter("kml", ...)):
        ...
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Mapping
from contextlib import contextmanager
from typing import Any, Generic, TypeVar

from pierguard.errors import PierGuardError

Spec = TypeVar("Spec")


class UnknownNameError(PierGuardError, KeyError):
    """A name that no entry of a registry has (a ``KeyError`` too, so mapping-style callers keep working)."""

    def __str__(self) -> str:
        return str(self.args[0]) if self.args else ""


class Registry(Mapping, Generic[Spec]):
    """The entries of one family, name -> spec, in the order they were registered.

    Parameters
    ----------
    family : str
        What an entry is, in the singular (``"sampler"``): used in messages and listings.
    specs : iterable of spec, optional
        Registered in order (see :meth:`register`).
    """

    def __init__(self, family: str, specs: Iterable[Spec] = ()) -> None:
        self.family = family
        self._entries: dict[str, Spec] = {}
        for spec in specs:
            self.register(spec)

    def register(self, spec: Spec) -> Spec:
        """Add ``spec`` under ``spec.name`` and return it (so it can decorate or be assigned).

        Raises
        ------
        PierGuardError
            When the name is not a non-empty string or another entry already has it.
        """
        name = getattr(spec, "name", None)
        if not isinstance(name, str) or not name:
            raise PierGuardError(f"a {self.family} spec needs a non-empty string name, got {name!r}")
        if name in self._entries:
            raise PierGuardError(f"{self.family} {name!r} is already registered")
        self._entries[name] = spec
        return spec

    def get(self, name: Any, default: Any = ...) -> Spec:  # type: ignore[override]
        """The spec named ``name``; ``default`` when given and there is none.

        Raises
        ------
        UnknownNameError
            A :class:`~pierguard.errors.PierGuardError` naming every known entry, when there is
            none and no default.
        """
        if name in self._entries:
            return self._entries[name]
        if default is not ...:
            return default
        raise UnknownNameError(f"unknown {self.family} {name!r}: one of {', '.join(self._entries) or '(none)'}")

    def __getitem__(self, name: str) -> Spec:
        return self.get(name)

    def __iter__(self) -> Iterator[str]:
        return iter(self._entries)

    def __len__(self) -> int:
        return len(self._entries)

    def __contains__(self, name: object) -> bool:
        return name in self._entries

    def __repr__(self) -> str:
        return f"Registry({self.family!r}, [{', '.join(self._entries)}])"

    @contextmanager
    def temporarily(self, spec: Spec) -> Iterator[Spec]:
        """Register ``spec`` for the length of a ``with`` block, removing it on exit (for tests)."""
        self.register(spec)
        try:
            yield spec
        finally:
            del self._home()[spec.name]

    def _home(self) -> dict:
        """The entries :meth:`register` adds to."""
        return self._entries

    def describe(self) -> list[tuple[str, str]]:
        """``(name, description)`` of every entry, in order."""
        return [(name, getattr(spec, "description", "")) for name, spec in self._entries.items()]


class ChainedRegistry(Registry):
    """The entries of several registries, live and in order, as one registry (``ALL_PLANNERS``).

    :meth:`register` adds to the last of them, so an entry registered here is seen by both.
    """

    def __init__(self, family: str, *parts: Registry) -> None:
        self.family = family
        self.parts = parts

    @property
    def _entries(self) -> dict:  # type: ignore[override]
        return {name: spec for part in self.parts for name, spec in part._entries.items()}

    def register(self, spec: Spec) -> Spec:
        if getattr(spec, "name", None) in self:
            raise PierGuardError(f"{self.family} {spec.name!r} is already registered")
        return self.parts[-1].register(spec)

    def _home(self) -> dict:
        return self.parts[-1]._entries
