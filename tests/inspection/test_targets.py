"""Targets told apart from voxels: piles and the deck underside, not the seabed, seagrass or boulders."""

import numpy as np
import pytest
from inspection.worlds import small_pier

from pierguard.inspection.targets import DECK, TargetError, box_targets, default_targets, mask_targets, pile_targets


def test_piles_and_deck_underside_are_targets_and_the_seabed_seagrass_and_boulders_are_not():
    grid = small_pier()
    occupancy = grid.occupancy.copy()
    occupancy[28, 20, 1:4] = True   # seagrass: one voxel thick
    occupancy[2:4, 18:20, 1:3] = True  # a boulder: 1 m tall, free-standing
    from pierguard.world.grid import OccupancyGrid

    grid = OccupancyGrid(occupancy, grid.resolution)
    surface = default_targets(grid)
    down = surface.faces[:, 2] == -1
    # The deck underside: 32 x 16 voxels at z = 7 m, less the three pile heads that meet it.
    assert np.count_nonzero(down) == 32 * 16 - 3 * 4
    np.testing.assert_allclose(surface.centres[down, 2], 7.0)
    assert np.all(surface.owner[down] == DECK)
    np.testing.assert_array_equal(surface.normals[down], np.tile([0.0, 0.0, -1.0], (np.count_nonzero(down), 1)))
    sides = surface.faces[:, 2] == 0
    # Deck piles: 4 sides x 2 voxels x 13 layers each; the mooring pile: 4 x 2 x 15, less the 4 faces its head
    # presses against the deck's edge; no tops, no seagrass, no boulder.
    assert np.count_nonzero(sides) == len(surface) - np.count_nonzero(down) == 3 * 8 * 13 + 8 * 15 - 4
    assert np.bincount(surface.owner[sides]).tolist() == [104, 104, 116, 104]  # numbered by x, then y
    assert not np.any(np.all(surface.voxels[:, :2] == [28, 20], axis=1))
    # Fitted to each pile alone: horizontal, outwards, within 60 degrees of the face.
    assert np.all(surface.normals[sides, 2] == 0)
    assert np.all(np.sum(surface.normals[sides] * surface.faces[sides], axis=1) > 0.5)


def test_user_targets_and_their_errors():
    grid = small_pier()
    surface = pile_targets(grid, np.array([[3.5, 3.5, 0.5]]))
    assert np.all(np.abs(surface.centres[:, 0] - 3.5) <= 1.0 + 1e-9)
    with pytest.raises(TargetError, match="outside the map"):
        pile_targets(grid, np.array([[99.0, 1.0, 0.5]]))
    with pytest.raises(TargetError, match="no obstacle stands"):
        pile_targets(grid, np.array([[1.0, 10.0, 0.3]]))
    with pytest.raises(TargetError, match="free voxels"):
        mask_targets(grid, ~grid.occupancy)
    with pytest.raises(TargetError, match="no exposed surface"):
        mask_targets(grid, np.zeros(grid.shape, dtype=bool))
    boxed = box_targets(grid, np.array([6.0, 8.0, 0.0, 9.0, 10.0, 8.0]))
    # The mooring pile's sides (8 x 15, less 4 pressed against the deck) and the deck's north edge at y = 8 m beside
    # it (x 6-9 m: 6 voxels less the pile's 2, 2 layers).
    assert len(boxed) == 8 * 15 - 4 + 4 * 2
    with pytest.raises(TargetError, match="outside the map"):
        box_targets(grid, np.array([50.0, 50, 0, 60, 60, 1]))


def test_an_import_shell_is_not_a_target_and_the_deck_below_it_is():
    from pierguard.world.grid import OccupancyGrid

    occupancy = np.pad(small_pier().occupancy, 1, constant_values=True)  # a one-voxel shell all round
    grid = OccupancyGrid(occupancy, 0.5)
    surface = default_targets(grid)
    inner = np.all((surface.voxels >= 1) & (surface.voxels <= np.array(grid.shape) - 2), axis=1)
    assert inner.all()
    # As in the shell-less pier: the deck underside and the pile faces.
    assert np.count_nonzero(surface.faces[:, 2] == -1) == 32 * 16 - 3 * 4
    assert len(surface) == len(default_targets(small_pier()))


def test_a_box_takes_every_exposed_face_above_the_seabed():
    from pierguard.world.grid import OccupancyGrid

    occupancy = np.zeros((10, 10, 10), dtype=bool)
    occupancy[4:6, 4:6, 4:6] = True  # a floating 1 m cube: no structure by the default rule
    grid = OccupancyGrid(occupancy, 0.5)
    with pytest.raises(TargetError, match="no structure"):
        default_targets(grid)
    assert len(box_targets(grid, np.array([0.0, 0, 0, 5, 5, 5]))) == 6 * 4
