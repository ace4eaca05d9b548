"""The ``pierguard`` command line: one module per area, each thin (it parses, calls the library, prints).

Every area module lists its commands in ``COMMANDS`` (name -> function) and, where it
has sub-commands, ``GROUPS`` (name -> Typer); this module registers them all the same
way. Area modules share only :mod:`pierguard.cli.common`, never each other's commands.

Exit status: 0 on success, 1 when no path exists, 2 for bad input (a bad file,
option or start/goal), 3 for an internal error, 130 when interrupted. Errors are one
line on standard error.
"""

from __future__ import annotations

import os
import sys

import typer

from pierguard.cli import bench, inspect, learn, maps, mission, plan, sim, view
from pierguard.cli.common import err, error, note_cache_state
from pierguard.errors import PierGuardError

AREAS = (maps, plan, learn, bench, inspect, mission, sim, view)
"""The command modules, in the order ``--help`` lists them."""

app = typer.Typer(
    help="PierGuard: plan fast, safe, collision-free 3D paths under coastal piers.",
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,
    add_completion=False,
)
for area in AREAS:
    for name, command in area.COMMANDS.items():
        app.command(name)(command)
    for name, group in getattr(area, "GROUPS", {}).items():
        app.add_typer(group, name=name)

EXTRAS = {"torch": "train", "onnx": "train", "pymap3d": "io", "pymavlink": "io", "rosbags": "io", "trimesh": "io", "pyoctomap": "io",
          "matplotlib": "viz", "ompl": "bench"}
"""Optional dependencies and the extra that installs each."""

CRASH = 3
"""Exit status of an internal error (0 success, 1 no path, 2 bad input, 130 interrupted)."""


def main() -> None:
    """Entry point: run the app and turn library errors into one-line messages."""
    note_cache_state()
    try:
        app()
    except ModuleNotFoundError as exc:
        extra = EXTRAS.get((exc.name or "").split(".")[0])
        if extra is None:
            raise
        error(f"this command needs {exc.name}: pip install 'pierguard[{extra}]'")
        sys.exit(2)
    except (PierGuardError, ValueError, OSError) as exc:
        error(str(exc).splitlines()[0] if str(exc) else type(exc).__name__)
        sys.exit(2)
    except KeyboardInterrupt:
        err.print("interrupted")
        sys.exit(130)
    except MemoryError:
        error("out of memory; lower PIERGUARD_MAX_MEMORY_MB so such work is refused before it starts")
        sys.exit(CRASH)
    except Exception as exc:  # a bug, not bad input: one line, its own exit code
        if os.environ.get("PIERGUARD_DEBUG"):
            raise
        error(f"internal error ({type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else 'no message'}); "
               "rerun with PIERGUARD_DEBUG=1 for the traceback and please report it")
        sys.exit(CRASH)
