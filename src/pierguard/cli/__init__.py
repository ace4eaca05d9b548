"""The ``pierguard`` command line: one module per area, each thin (it parses, calls the library, prints).

Every area module lists its commands in ``COMMANDS`` (name -> function) and, where it
has sub-commands, ``GROUPS`` (name -> Typer); this module registers them all the same
way. Area modules share only :mod:`pierguard.cli.common`, never each other's commands.

Exit status: 0 on success, 1 when no path exists, 2 for bad input (a bad file,
option or start/goal: :class:`~pierguard.errors.PierGuardError`, or a file that cannot be
read or written), 3 for an internal error (any other exception, a ``ValueError`` included),
130 when interrupted. Errors are one line on standard error.
"""

from __future__ import annotations

import importlib
import os
import sys

import typer
from typer.core import TyperGroup

from pierguard.cli import help_cache
from pierguard.errors import PierGuardError

AREAS = ("maps", "plan", "learn", "bench", "inspect", "mission", "sim", "view", "catalogue")
"""The command modules (``pierguard.cli.<area>``), in the order ``--help`` lists them."""
INDEX = {
    "generate": ("maps", "Generate a seeded scene and save it."),
    "info": ("maps", "Print a map's size, resolution, occupancy and free volume."),
    "import": ("maps", "Import a scan of a pier (mesh, point cloud, OctoMap or .3dmap) into a voxel map of its water."),
    "crop": ("maps", "Cut a box of voxels out of a map (a region of a survey, a crop of a Moving AI map) and save it."),
    "georef": ("maps", "Attach a WGS84 origin and a surface datum to a map; plans on it carry them into missions."),
    "astar": ("plan", "Grid A* (26-connected, no corner cutting): the voxel path, exact to the grid."),
    "plan": ("plan", "Plan a collision-free path with a sampling planner."),
    "planners": ("plan", "List the planners with a one-line description and citation each, and the default."),
    "problems": ("plan", "Sample start/goal pairs in free space with clearance."),
    "demo": ("plan", "The main job: build the demo pier, plan across it, write the path, a summary and a 3D view."),
    "train": ("learn", "Train the heuristic network, evaluating and exporting ONNX after every epoch."),
    "calibrate": ("learn", "Choose the region threshold on validation problems, write it into the model, measure the "
                           "test split."),
    "dataset": ("learn", "Build and check labelled datasets."),
    "bench": ("bench", "Run problems x planners x seeds of a suite (resumable); write its tables, boxplots and "
                       "convergence curves."),
    "ablation": ("bench", "Train the BCE, path-weighted, Hausdorff and total-loss variants, plan with each and with no "
                          "region, and print"),
    "inspect": ("inspect", "Plan an inspection mission: video passes that see every pile and the deck underside, in a "
                           "short safe tour."),
    "export": ("mission", "Export a planned path or inspection as a mission for ArduSub, QGroundControl or ROS, "
                          "re-checked on its map."),
    "simulate": ("sim", "Fly a plan or mission on a 6-DOF BlueROV2 Heavy with its navigation and ArduSub's failsafes; write logs."),
    "plot-imu": ("sim", "Plot accelerometer and gyroscope time series (three axes each) of a run or a vehicle log."),
    "view": ("view", "Write an interactive 3D view of a map, its heuristic region, the trees, the path and a "
                     "simulated run."),
    "list": ("catalogue", "List every registry's entries (planners, samplers, scenes, importers, ...) with their "
                          "descriptions."),
}
"""Command -> (its area module, the first line of its help): ``--help`` lists commands from here, and a command's
module is imported only when that command runs (a test keeps this table equal to the modules' own)."""
HELP = "PierGuard: plan fast, safe, collision-free 3D paths under coastal piers."


def area_command(name: str):
    """The command (or group) ``name`` as Typer builds it from its area module's ``COMMANDS`` or ``GROUPS``."""
    module = importlib.import_module(f"pierguard.cli.{INDEX[name][0]}")
    if name in getattr(module, "GROUPS", {}):
        command = typer.main.get_group(module.GROUPS[name])
    else:
        single = typer.Typer(pretty_exceptions_enable=False, rich_markup_mode=None, add_completion=False)
        single.command(name)(module.COMMANDS[name])
        command = typer.main.get_command(single)
    command.name = name
    return command


def short_help(text: str, width: int) -> str:
    """The first sentence of ``text``, cut at a word to ``width`` characters with '...' (as ``--help`` lists them)."""
    sentence = text.split(". ")[0].rstrip(".")
    if len(sentence) <= width:
        return sentence
    return sentence[:width - 3].rsplit(" ", 1)[0] + "..."


class LazyCommands(TyperGroup):
    """The command line's top level: every command listed from :data:`INDEX`, each module imported when used."""

    def list_commands(self, ctx) -> list[str]:
        return list(INDEX)

    def get_command(self, ctx, name: str):
        return area_command(name) if name in INDEX else None

    def format_commands(self, ctx, formatter) -> None:
        width = max(formatter.width - 6 - max(len(name) for name in INDEX), 20)
        with formatter.section("Commands"):
            formatter.write_dl([(name, short_help(text, width)) for name, (_, text) in INDEX.items()])


app = typer.Typer(cls=LazyCommands, help=HELP, no_args_is_help=True, pretty_exceptions_enable=False,
                  rich_markup_mode=None, add_completion=False)
"""The ``pierguard`` command: its commands come from :data:`INDEX`."""


def _version(show: bool) -> None:
    if show:
        from importlib import metadata

        try:
            version = metadata.version("pierguard")
        except metadata.PackageNotFoundError:  # a source tree that was never installed
            import pierguard

            version = pierguard.__version__
        print(f"pierguard {version}")
        raise typer.Exit()


@app.callback()
def _top(version: bool = typer.Option(False, "--version", "-V", callback=_version, is_eager=True,
                                      help="Print the version and exit.")) -> None:
    """PierGuard: plan fast, safe, collision-free 3D paths under coastal piers."""


EXTRAS = {"torch": "train", "onnx": "train", "pymap3d": "io", "pymavlink": "io", "rosbags": "io", "trimesh": "io", "pyoctomap": "io",
          "ruamel": "io", "matplotlib": "viz", "ompl": "bench", "ray": "ray"}
"""Optional dependencies and the extra that installs each."""

CRASH = 3
"""Exit status of an internal error (0 success, 1 no path, 2 bad input, 130 interrupted)."""


def _help(argv: list[str]) -> None:
    """Print a command's help, from the help cache when it holds it (:mod:`pierguard.cli.help_cache`), and exit."""
    import contextlib
    import io

    text = help_cache.read(argv)
    if text is None:
        buffer = io.StringIO()
        code = 0
        with contextlib.redirect_stdout(buffer):
            try:
                app(prog_name="pierguard")
            except SystemExit as exc:
                code = exc.code or 0
        text = buffer.getvalue()
        if code == 0:
            help_cache.keep(argv, text)
    sys.stdout.write(text)
    sys.exit(0)


def main() -> None:
    """Entry point: run the app and turn library errors into one-line messages."""
    from pierguard.cli.common import err, error, note_cache_state  # here, so that --help imports no planning code

    note_cache_state()
    if help_cache.is_help(sys.argv[1:], INDEX):
        _help(sys.argv[1:])
    try:
        app(prog_name="pierguard")
    except ModuleNotFoundError as exc:
        extra = EXTRAS.get((exc.name or "").split(".")[0])
        if extra is None:
            raise
        error(f"this command needs {exc.name}: pip install 'pierguard[{extra}]'")
        sys.exit(2)
    except (PierGuardError, OSError) as exc:  # bad input; a ValueError is a bug (exit 3)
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
