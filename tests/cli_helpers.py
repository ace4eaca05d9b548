"""Running the command line in-process for the CLI tests."""

import sys

import pytest

from pierguard.cli import main
from pierguard.cli.common import COMPILING_NOTICE


def run(monkeypatch, capsys, *args):
    """Run the CLI in-process through its real entry point; return (code, stdout, stderr)."""
    monkeypatch.setattr(sys, "argv", ["pierguard", *map(str, args)])
    with pytest.raises(SystemExit) as stop:
        main()
    captured = capsys.readouterr()
    # the first-run compile notice (tested on its own in tests/cli/test_cli_progress.py) depends on test order
    notice = COMPILING_NOTICE + "\n"
    return stop.value.code or 0, captured.out, captured.err.replace(notice, "")


def one_line_error(code, err, expected=2):
    """The single ``error:`` line of a refused command, checked to be one line with the expected exit status."""
    lines = err.strip().splitlines()
    assert code == expected and len(lines) == 1 and lines[0].startswith("error: "), err
    assert "Traceback" not in err and ".tmp" not in err and ".partial" not in err
    return lines[0]
