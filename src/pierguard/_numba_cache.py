"""Where numba keeps PierGuard's compiled kernels: a folder named by a hash of the sources.

numba's on-disk cache checks only the source file of each compiled function, so a
cached loop that calls a kernel from another module keeps running the old kernel
after that module changes. Keying the whole cache on every source file of the
package rules that out, and keeps the cache out of the installed package, which
may be read-only. A ``NUMBA_CACHE_DIR`` already set is left alone.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path


def source_digest(package: Path) -> str:
    """SHA-256 (first 16 hex digits) of every ``.py`` file below ``package``, in path order."""
    digest = hashlib.sha256()
    for path in sorted(package.rglob("*.py")):
        digest.update(path.relative_to(package).as_posix().encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


def configure() -> None:
    """Point ``NUMBA_CACHE_DIR`` at ``<user cache>/pierguard/numba/<digest>`` unless it is set."""
    if "NUMBA_CACHE_DIR" in os.environ:
        return
    base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    os.environ["NUMBA_CACHE_DIR"] = str(base / "pierguard" / "numba" / source_digest(Path(__file__).parent))


def kernels_cached() -> bool:
    """Whether this source version's kernels are already compiled in the cache folder."""
    folder = os.environ.get("NUMBA_CACHE_DIR")
    return folder is not None and any(Path(folder).rglob("*.nbi"))
