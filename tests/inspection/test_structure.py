"""The structure finder against the structure the generators placed, and its rule on hand-built worlds."""

import numpy as np
import pytest

from pierguard.inspection.structure import find_structure, full_columns
from pierguard.world import scenes
from pierguard.world.grid import OccupancyGrid

FAMILIES = [("demo", 0), ("map2", 1), ("map2", 3), ("pile_bents", 0), ("pile_bents", 2), ("sheet_wall", 0),
            ("fender_rows", 1), ("jetty", 0)]


def column_at(grid, x, y):
    i, j = (min(max(int(np.floor((c - o) / grid.resolution)), 0), n - 1)
            for c, o, n in zip((x, y), grid.origin[:2], grid.shape[:2]))
    return i, j


@pytest.mark.parametrize("family, seed", FAMILIES)
def test_every_pile_a_generator_placed_is_found(family, seed):
    grid = scenes.SCENES[family].make(seed)
    placed = grid.metadata["structure"]["piles"]
    structure = find_structure(grid)
    assert len(placed) >= 20
    owners = []
    for pile in placed:
        labels = structure.pile_label[column_at(grid, pile["x"], pile["y"])]
        assert labels.max() > 0, pile
        owners.append(int(labels.max()))
        found = structure.piles[owners[-1] - 1]
        # The shaft runs from the mudline to the deck underside the generator placed.
        assert found.top == pytest.approx(grid.metadata["structure"]["deck"]["underside"], abs=grid.resolution)
    # Piles the generator kept apart are found apart, except fender rows, whose piles nearly touch.
    if family == "jetty":  # every bent's piles and both berthing faces' fenders
        assert len(placed) == 30 * 5 + 2 * 60 and len(structure.piles) == len(placed)
    if family != "fender_rows":
        assert len(set(owners)) == len(placed)
    # What is found beyond them is structure too: columns from the seabed to the deck (clutter grown that tall, or
    # the remains of a pile the wall's slab cut).
    assert len(structure.piles) >= len(set(owners))


def test_braces_are_found_whole():
    grid = scenes.SCENES["pile_bents"].make(1)
    structure = find_structure(grid)
    centres = grid.index_to_world(np.argwhere(np.ones(grid.shape, bool))).reshape(*grid.shape, 3)
    placed = np.zeros(grid.shape, bool)
    for brace in grid.metadata["structure"]["braces"]:
        p0, p1 = np.array(brace["from"]), np.array(brace["to"])
        q, d = centres - p0, p1 - p0
        t = np.clip((q @ d) / (d @ d), 0, 1)
        placed |= np.linalg.norm(q - t[..., None] * d, axis=-1) <= brace["radius"]
    placed &= grid.occupancy & (structure.pile_label == 0)
    assert placed.sum() > 1000
    assert np.all(structure.brace[placed])


def hand_world():
    """20 x 20 x 10 voxels at 0.5 m: seabed layer k = 0, a deck over x < 10 from k = 8 up."""
    occupancy = np.zeros((20, 20, 10), bool)
    occupancy[:, :, 0] = True
    occupancy[:10, :, 8:] = True
    return occupancy


def test_the_rule_on_hand_built_structure():
    occupancy = hand_world()
    occupancy[2, 2, :] = True                       # a pile one voxel wide, under the deck
    occupancy[5, 4:7, :] = True                     # a plus-shaped pile
    occupancy[4:7, 5, :] = True
    occupancy[2, 12, :] = True                      # a pile under the deck with a one-voxel scan gap
    occupancy[2, 12, 4] = False
    occupancy[15, 15, :] = True                     # a mooring pile beyond the deck, to the surface
    occupancy[15, 5, :6] = True                     # seagrass: thin, free at its top
    occupancy[12:14, 10:12, :3] = True              # a boulder: thick, free at its top
    occupancy[2, 3:12, 4] = True                    # a brace joining the first pile and the gapped one
    occupancy[7:9, 5, 3] = True                     # a stub hanging from the plus-shaped pile
    grid = OccupancyGrid(occupancy, 0.5)
    structure = find_structure(grid)
    centres = [tuple(np.round(p.centre, 3)) for p in structure.piles]
    assert centres == [(1.25, 1.25), (1.25, 6.25), (2.75, 2.75), (7.75, 7.75)]
    assert [p.area for p in structure.piles] == [0.25, 0.25, 1.25, 0.25]
    assert [p.top for p in structure.piles] == [4.0, 4.0, 4.0, 5.0]
    assert all(p.bottom == 0.5 for p in structure.piles)
    assert structure.brace[2, 3:12, 4].all() and structure.brace[7:9, 5, 3].all()
    assert not structure.mask[15, 5].any() and not structure.mask[12:14, 10:12].any()
    assert structure.rejected == {"seagrass": 1, "clutter": 1, "land": 0}
    plus = structure.piles[2]
    assert plus.reach == pytest.approx(np.hypot(0.75, 0.25))
    assert plus.room == pytest.approx(0.0)  # its stub touches it
    # The boulder's nearest cube, (13, 11), lies 1 voxel of x and 3 of y clear of the mooring pile's, (15, 15).
    assert structure.piles[3].room == pytest.approx(0.5 * np.hypot(1, 3))


def test_a_wall_is_a_wall_and_land_is_no_pile():
    occupancy = hand_world()
    occupancy[4, 2:18, :] = True                    # a sheet wall one voxel thick
    occupancy[14:20, :, :] = True                   # a quay 1.5 m wide at 0.25 m voxels: thin enough for structure
    structure = find_structure(OccupancyGrid(occupancy, 0.25))
    assert [p.kind for p in structure.piles] == ["wall", "pile"]  # 6 x 20 voxels: not four times longer than wide
    assert structure.rejected["land"] == 0
    wider = occupancy.copy()
    wider[8:20, :, :] = True                        # land 6 m wide at 0.5 m voxels: wider than any pile
    structure = find_structure(OccupancyGrid(wider, 0.5))
    assert [p.kind for p in structure.piles] == ["wall"] and structure.rejected["land"] == 1


def test_full_columns_close_small_gaps_only():
    occupancy = np.ones((3, 1, 10), bool)
    occupancy[1, 0, 4:6] = False   # a two-voxel gap: closed
    occupancy[2, 0, 3:6] = False   # a three-voxel gap: open water
    assert full_columns(occupancy)[:, 0].tolist() == [True, True, False]
