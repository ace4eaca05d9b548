"""Atomic file writes: a file is either absent, its old self, or complete.

Files get the usual permissions (``0o666`` less the umask), not the private mode of a
temporary file.
"""

from __future__ import annotations

import json
import os
import tempfile
import tomllib
import zipfile
from collections.abc import Callable
from pathlib import Path
from typing import BinaryIO

import numpy as np


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def atomic_write(path: str | os.PathLike, write: Callable[[BinaryIO], None]) -> Path:
    """Write a file through ``write`` into a temporary sibling, then rename it.

    Parameters
    ----------
    path : path-like
        Destination. Its folder is created when missing.
    write : callable
        Receives the open binary file and writes the whole content.

    Returns
    -------
    Path
        The destination path.
    """
    path = Path(path)
    if path.is_dir():
        raise IsADirectoryError(f"{path}: is a folder; give a file name to write")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    except OSError as exc:
        raise OSError(f"{path}: cannot write here ({exc.strerror or exc})") from None
    try:
        os.fchmod(fd, 0o666 & ~_umask())
        with os.fdopen(fd, "wb") as handle:
            write(handle)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except OSError as exc:
        Path(tmp).unlink(missing_ok=True)
        raise OSError(f"{path}: cannot write ({exc.strerror or exc})") from None
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def require_file(path: str | os.PathLike, what: str = "file") -> Path:
    """``path`` as a :class:`Path` when it names an existing file; a one-line error otherwise.

    Raises
    ------
    FileNotFoundError, IsADirectoryError
    """
    path = Path(path)
    if path.is_dir():
        raise IsADirectoryError(f"{path}: is a folder, not a {what}")
    if not path.is_file():
        raise FileNotFoundError(f"{what} not found: {path}")
    return path


def check_output(path: str | os.PathLike, inputs=(), *, error: type[Exception]) -> Path:
    """``path`` as a :class:`Path` once it is a file a command may write: not a folder, in a folder that exists,
    and not the same file as any of ``inputs`` (which it would replace while reading it).

    Parameters
    ----------
    path : path-like
        The output file.
    inputs : iterable of path-like or None
        The files the command reads (None entries are skipped).
    error : exception class
        Raised with a one-line message naming the problem.
    """
    path = Path(path)
    if path.is_dir():
        raise error(f"{path}: is a folder; give a file name to write")
    folder = path.parent
    if not folder.is_dir():
        raise error(f"{path}: the folder {folder} does not exist; create it first")
    for source in inputs:
        if source is not None and _same_file(Path(source), path):
            raise error(f"{path}: is the input this command reads; write the output to another file")
    return path


def _same_file(a: Path, b: Path) -> bool:
    if a.exists() and b.exists():
        return os.path.samefile(a, b)
    return a.resolve() == b.resolve()


def make_folder(path: str | os.PathLike, *, error: type[Exception]) -> bool:
    """Create the output folder ``path`` (and its parents) when missing; whether it was created.

    Raises
    ------
    error
        When ``path`` is a file or cannot be created (one line).
    """
    path = Path(path)
    if path.is_dir():
        return False
    if path.exists():
        raise error(f"{path}: is a file; give a folder to write into")
    try:
        path.mkdir(parents=True)
    except OSError as exc:
        raise error(f"{path}: cannot create the folder ({exc.strerror or exc})") from None
    return True


def read_document(path: str | os.PathLike, fmt: str, error: type[Exception], missing: str, bad: str) -> dict:
    """Parse a ``"toml"`` or ``"json"`` file, every failure raised as a one-line ``error``.

    Parameters
    ----------
    path : path-like
    fmt : {"toml", "json"}
    error : exception class
        Raised with ``missing`` when the file does not exist, and with ``bad`` followed by
        the parser's reason in parentheses when it cannot be read or parsed.
    missing, bad : str
    """
    try:
        text = Path(path).read_text(encoding="utf-8")
        return tomllib.loads(text) if fmt == "toml" else json.loads(text)
    except FileNotFoundError:
        raise error(missing) from None
    except (OSError, UnicodeDecodeError, ValueError) as exc:  # TOML and JSON decode errors are ValueErrors
        raise error(f"{bad} ({exc})") from None


def atomic_write_text(path: str | os.PathLike, text: str) -> Path:
    """Write ``text`` as UTF-8 to ``path`` atomically (see :func:`atomic_write`)."""
    return atomic_write(path, lambda handle: handle.write(text.encode("utf-8")))


def write_npz(path: str | os.PathLike, arrays: dict[str, np.ndarray]) -> Path:
    """Write ``arrays`` as a compressed ``.npz`` atomically, byte-identical for identical arrays.

    ``numpy.savez_compressed`` stamps each member with the current time; here every
    member carries a fixed timestamp, so the same arrays always give the same bytes.
    The file reads back with ``numpy.load(path, allow_pickle=False)``.
    """

    def write(handle: BinaryIO) -> None:
        with zipfile.ZipFile(handle, "w", compression=zipfile.ZIP_DEFLATED) as archive:
            for name, array in arrays.items():
                info = zipfile.ZipInfo(f"{name}.npy", date_time=(1980, 1, 1, 0, 0, 0))
                info.compress_type = zipfile.ZIP_DEFLATED
                info.external_attr = 0o644 << 16
                with archive.open(info, "w", force_zip64=True) as member:
                    np.lib.format.write_array(member, np.ascontiguousarray(array), allow_pickle=False)

    return atomic_write(path, write)
