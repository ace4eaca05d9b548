"""Exceptions with one-line messages that the command line prints as they are."""


class PierGuardError(Exception):
    """Base class of every error PierGuard reports to a user."""


class MapFormatError(PierGuardError):
    """A map file is missing, truncated, malformed or of an unsupported kind."""


class InvalidProblemError(PierGuardError):
    """A start or goal is unusable: non-finite, outside the map or not in free space."""


class NoPathError(PierGuardError):
    """No collision-free path joins the start and the goal."""


class ResourceLimitError(PierGuardError):
    """A computation would allocate more memory than the cap allows (see :mod:`pierguard.limits`)."""
