"""The registry convention: a read-only mapping that refuses duplicates and names what it knows."""

from dataclasses import dataclass

import pytest

from pierguard.errors import PierGuardError
from pierguard.registry import ChainedRegistry, Registry, UnknownNameError


@dataclass(frozen=True)
class Toy:
    name: str
    description: str
    run: object = None


def test_a_registry_is_a_read_only_mapping_in_registration_order():
    toys = Registry("toy", [Toy("b", "second"), Toy("a", "first")])
    assert list(toys) == ["b", "a"] and len(toys) == 2 and "a" in toys and "c" not in toys
    assert toys["a"].description == "first" and toys.get("b") is toys["b"]
    assert toys.family == "toy" and toys.describe() == [("b", "second"), ("a", "first")]
    with pytest.raises(TypeError):
        toys["c"] = Toy("c", "third")


def test_register_returns_the_spec_and_refuses_a_duplicate_name():
    toys = Registry("toy")
    spec = Toy("a", "one")
    assert toys.register(spec) is spec
    with pytest.raises(PierGuardError, match="toy 'a' is already registered"):
        toys.register(Toy("a", "again"))
    with pytest.raises(PierGuardError, match="non-empty string name"):
        toys.register(Toy("", "nameless"))


def test_an_unknown_name_is_a_one_line_error_listing_the_known_ones():
    toys = Registry("toy", [Toy("a", ""), Toy("b", "")])
    with pytest.raises(UnknownNameError) as caught:
        toys.get("x")
    assert str(caught.value) == "unknown toy 'x': one of a, b"
    assert isinstance(caught.value, PierGuardError) and isinstance(caught.value, KeyError)
    with pytest.raises(KeyError):
        toys["x"]
    assert toys.get("x", None) is None


def test_temporarily_removes_the_entry_on_exit_even_after_an_error():
    toys = Registry("toy", [Toy("a", "")])
    with pytest.raises(RuntimeError):
        with toys.temporarily(Toy("t", "")) as spec:
            assert toys["t"] is spec
            raise RuntimeError
    assert list(toys) == ["a"]


def test_a_chained_registry_sees_its_parts_live_and_registers_into_the_last():
    first, second = Registry("toy", [Toy("a", "")]), Registry("toy", [Toy("b", "")])
    both = ChainedRegistry("toy", first, second)
    first.register(Toy("c", ""))
    assert list(both) == ["a", "c", "b"]
    with both.temporarily(Toy("d", "")):
        assert "d" in second and list(both) == ["a", "c", "b", "d"]
    assert "d" not in both
    with pytest.raises(PierGuardError, match="already registered"):
        both.register(Toy("a", ""))
    with pytest.raises(UnknownNameError, match="unknown toy 'z': one of a, c, b"):
        both["z"]


def test_the_catalogue_gives_a_markdown_table_of_every_registry():
    from pierguard.catalogue import FAMILIES, markdown

    text = markdown()
    for family in FAMILIES.values():
        registry = family.load()
        assert isinstance(registry, Registry) and len(registry) > 0
        assert f"## {family.name.capitalize()}\n" in text
        for name, spec in registry.items():
            assert f"| `{name}` | {spec.description.replace('|', chr(92) + '|')} |" in text
    assert markdown(("faults",), level=3).startswith("### Faults\n")


def test_a_family_whose_extra_is_missing_is_named_not_fatal():
    from pierguard.catalogue import FAMILIES, Family, markdown

    with FAMILIES.temporarily(Family("ghosts", "nothing installed", "pierguard_missing_module:GHOSTS", extra="ghosts")):
        text = markdown(("ghosts",))
    assert "pip install 'pierguard[ghosts]'" in text and "ghosts" not in FAMILIES
