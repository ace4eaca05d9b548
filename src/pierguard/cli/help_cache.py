"""A command's ``--help`` kept on disk for this source version, so it prints without importing the command.

A command's help is built from its options, and its options from the registries of
the library (planners, scenes, sensors), whose modules import numba and SciPy. The
first ``pierguard COMMAND --help`` builds it as usual and keeps the text in
``<user cache>/pierguard/help/<source digest>/``, keyed by the command words and
the width the help is laid out for; later ones print that text. The digest is the
one numba's cache is keyed by (:mod:`pierguard._numba_cache`): any change to the
package's sources makes a new folder, so a help is never older than its code.
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path

from pierguard import _numba_cache
from pierguard.fileio import atomic_write_text


def is_help(argv: list[str], commands) -> bool:
    """Whether ``argv`` (without the program) asks only for a command's (or sub-command's) help."""
    return 2 <= len(argv) <= 3 and argv[-1] == "--help" and argv[0] in commands and not any(
        a.startswith("-") for a in argv[:-1])


def _path(argv: list[str]) -> Path | None:
    folder = os.environ.get("NUMBA_CACHE_DIR")
    if folder is None:
        return None
    numba = Path(folder)
    digest = numba.name if numba.parent.name == "numba" else _numba_cache.source_digest(Path(_numba_cache.__file__).parent)
    width = min(shutil.get_terminal_size().columns, 80)  # click lays help out to at most 80 columns
    base = numba.parent.parent if numba.parent.name == "numba" else Path.home() / ".cache" / "pierguard"
    return base / "help" / digest / f"{'-'.join(argv[:-1])}-{width}.txt"


def read(argv: list[str]) -> str | None:
    """The kept help of ``argv``, or None."""
    path = _path(argv)
    try:
        return path.read_text(encoding="utf-8") if path is not None and path.is_file() else None
    except OSError:
        return None


def keep(argv: list[str], text: str) -> None:
    """Keep ``text`` as the help of ``argv`` (silently not, where the cache cannot be written)."""
    path = _path(argv)
    if path is not None and text:
        try:
            atomic_write_text(path, text)
        except OSError:
            pass
