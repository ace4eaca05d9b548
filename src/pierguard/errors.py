"""Exceptions with one-line messages that the command line prints as they are."""

from __future__ import annotations


class PierGuardError(Exception):
    """Base class of every error PierGuard reports to a user."""


class InputError(PierGuardError, ValueError):
    """A value a user gave (an option, a setting) is out of range or malformed; a :class:`ValueError` too, for
    callers of the library."""


class MapFormatError(PierGuardError):
    """A map file is missing, truncated, malformed or of an unsupported kind."""


class InvalidProblemError(PierGuardError):
    """A start or goal is unusable: non-finite, outside the map or not in free space.

    ``endpoint`` names which one (``"start"`` or ``"goal"``), or is ``None`` for the problem as a whole.
    """

    def __init__(self, message: str, endpoint: str | None = None) -> None:
        super().__init__(message)
        self.endpoint = endpoint


class NoPathError(PierGuardError):
    """No collision-free path joins the start and the goal."""


class ResourceLimitError(PierGuardError):
    """A computation would allocate more memory than the cap allows (see :mod:`pierguard.limits`)."""


class TrainError(PierGuardError):
    """A training configuration, run folder or dataset cannot be used."""
