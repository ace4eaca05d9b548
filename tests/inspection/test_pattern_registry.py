"""Every registered inspection pattern builds a checked, scored mission through the one calling convention."""

import pytest
from inspection.worlds import small_pier

from pierguard.collision.safemap import SafeMap
from pierguard.errors import PierGuardError
from pierguard.inspection import Camera, default_launch, default_targets, grid_join
from pierguard.inspection.patterns import PATTERNS
from pierguard.inspection.structure import find_structure


@pytest.fixture(scope="module")
def world():
    pier = small_pier()
    safe = SafeMap(pier, 0.5)
    structure = find_structure(pier)
    return safe, default_targets(pier, structure), structure


@pytest.mark.parametrize("name", list(PATTERNS))
def test_every_pattern_builds_a_collision_free_scored_mission(world, name):
    safe, surface, structure = world
    spec = PATTERNS[name]
    inspection = spec.build(safe, surface, structure, piles=(0, 1), camera=Camera(), launch=default_launch(safe),
                            join=grid_join, standoff=1.0, depths=None, coverage=0.5, rng=0, jobs=1)
    assert safe.path_free(inspection.waypoints) and inspection.report["seen"] > 0
    assert inspection.video.any() or inspection.capture.any()
    assert len(inspection.yaw) == len(inspection.waypoints) == len(inspection.capture)
    assert spec.description and inspection.report["mode"] == ("video" if name == "coverage" else name)  # its default mode


@pytest.mark.parametrize("name", [n for n, s in PATTERNS.items() if s.needs_piles])
def test_a_pattern_between_piles_refuses_bad_pile_numbers(world, name):
    safe, surface, structure = world
    with pytest.raises(PierGuardError, match="pile numbers"):
        PATTERNS[name].build(safe, surface, structure, piles=(0, 0), camera=Camera(), launch=default_launch(safe),
                             join=grid_join, standoff=1.0)
