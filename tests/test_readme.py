"""The README stays a short front page: its commands name real commands and options, its links resolve.

The README's walks are summaries of the tutorials under ``docs/``, whose every block
``tests/docs/test_tutorials.py`` runs; here each ``pierguard ...`` line of the README is
checked against the command line itself (:mod:`pierguard.cli.reference`), without running it.
"""

import re
import shlex
from pathlib import Path

import click
import pytest

from pierguard.cli.reference import cli

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
TEXT = README.read_text(encoding="utf-8")
SETUP = ['python3 -m venv .venv && .venv/bin/pip install . && .venv/bin/pierguard demo',
         'python3 -m venv .venv && .venv/bin/pip install -e ".[dev]" && .venv/bin/python -m pytest']


def command_lines(text: str) -> list[str]:
    """Every ``pierguard ...`` command of the README's shell blocks (chains split, comments dropped)."""
    found = []
    for block in re.findall(r"^```(?:bash|console|sh)\n(.*?)^```", text, re.S | re.M):
        for line in block.replace("\\\n", " ").splitlines():
            for part in re.split(r"&&|\|\||;|\|", line.split(" #")[0]):
                words = part.strip().removeprefix("$ ").strip()
                if words.startswith((".venv/bin/pierguard ", "pierguard ")) or words == ".venv/bin/pierguard":
                    found.append(words.removeprefix(".venv/bin/"))
    return found


def check(words: list[str]) -> None:
    """Raise AssertionError unless ``words`` (without the program) name a command and only its options."""
    command, ctx = cli, click.Context(cli, info_name="pierguard")
    while hasattr(command, "get_command") and words and not words[0].startswith("-"):
        sub = command.get_command(ctx, words[0])
        assert sub is not None, f"no command {words[0]!r}"
        command, ctx, words = sub, click.Context(sub, info_name=words[0], parent=ctx), words[1:]
    assert not hasattr(command, "get_command"), f"{ctx.command_path} needs a sub-command"
    names = {"--help"} | {name for p in command.params for name in [*p.opts, *getattr(p, "secondary_opts", [])]
                          if name.startswith("-")}
    for word in words:
        option = word.split("=")[0]
        if option.startswith("-") and not re.fullmatch(r"-[\d.]+", option):
            assert option in names, f"{ctx.command_path} has no option {option}"


def test_the_readme_is_short_and_keeps_the_setup_commands():
    assert len(TEXT.splitlines()) <= 150
    for command in SETUP:
        assert f"```bash\n{command}\n```" in TEXT, command


def test_every_readme_command_names_a_real_command_and_options():
    lines = command_lines(TEXT)
    assert len(lines) >= 15
    for line in lines:
        try:
            check(shlex.split(line)[1:])
        except AssertionError as exc:
            raise AssertionError(f"{line}: {exc}") from None


@pytest.mark.parametrize("line", ["pierguard plann map.npz", "pierguard plan map.npz --no-such-option 1",
                                  "pierguard dataset", "pierguard dataset build --sample 3"])
def test_the_check_refuses_what_is_not_there(line):
    with pytest.raises(AssertionError):
        check(shlex.split(line)[1:])


def test_the_readme_links_resolve():
    links = [target for target in re.findall(r"\]\(([^)\s]+)\)", TEXT) if not re.match(r"[a-z]+:", target)]
    assert any(target.startswith("docs/") for target in links)
    for target in links:
        assert (ROOT / target.split("#")[0]).exists(), target
    pages = {target for target in links if target.startswith("docs/") and target.endswith(".md")}
    assert {"docs/getting-started.md", "docs/cli.md", "docs/api/index.md"} <= pages
