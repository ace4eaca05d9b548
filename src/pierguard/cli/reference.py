"""The ``pierguard`` command line as one Click command, for its reference pages and the README's test.

The documentation renders :data:`cli` with mkdocs-click (``docs/cli.md``). Typer builds
Click commands underneath; the top level lists its commands from
:data:`pierguard.cli.INDEX` and imports each command's module when the command is
asked for, so walking :data:`cli` imports every area module.
"""

from __future__ import annotations

import click
import typer

from pierguard.cli import app


def command() -> click.Command:
    """The ``pierguard`` command as Click runs it: its commands, groups and options.

    Returns
    -------
    click.Command
        A :class:`click.Group` whose ``get_command`` builds each command from its area module.
    """
    return typer.main.get_command(app)


cli = command()
"""The ``pierguard`` Click command (mkdocs-click's ``:command:``)."""
