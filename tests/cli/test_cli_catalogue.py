"""``pierguard list``: every family's entries from its registry, as text or Markdown."""

import pytest

from pierguard.catalogue import FAMILIES

from cli_helpers import one_line_error, run


@pytest.mark.parametrize("family", list(FAMILIES))
def test_list_prints_every_entry_of_a_family_with_its_description(monkeypatch, capsys, family):
    code, stdout, _ = run(monkeypatch, capsys, "list", family)
    registry = FAMILIES[family].load()
    lines = stdout.splitlines()
    assert code == 0 and lines[0].startswith(f"{family} (") and len(lines) == 1 + len(registry)
    for line, spec in zip(lines[1:], registry.values()):
        assert line.split()[0] == spec.name and spec.description in line


def test_list_without_a_family_prints_them_all_and_markdown_gives_the_docs_tables(monkeypatch, capsys):
    code, stdout, _ = run(monkeypatch, capsys, "list")
    assert code == 0 and [line.split(" (")[0] for line in stdout.splitlines() if not line.startswith(" ")] == list(FAMILIES)
    code, stdout, _ = run(monkeypatch, capsys, "list", "scenes", "--markdown")
    assert code == 0 and stdout.startswith("## Scenes\n") and "| `jetty` |" in stdout


def test_an_unknown_family_is_one_line_naming_the_families(monkeypatch, capsys):
    code, _, err = run(monkeypatch, capsys, "list", "nope")
    assert one_line_error(code, err) == f"error: unknown family 'nope': one of {', '.join(FAMILIES)}"
