"""Targets told apart from voxels: piles and the deck underside, not the seabed, seagrass or boulders."""

import numpy as np
import pytest
from inspection.worlds import small_pier

from pierguard.inspection.targets import (
    TargetError,
    box_targets,
    default_targets,
    mask_targets,
    pile_targets,
    structure_mask,
)


def test_piles_and_deck_underside_are_targets_and_the_seabed_is_not():
    grid = small_pier()
    occupancy = grid.occupancy.copy()
    occupancy[28, 20, 1:4] = True   # seagrass: one voxel thick
    occupancy[2:4, 18:20, 1:3] = True  # a boulder: 1 m tall, free-standing
    from pierguard.world.grid import OccupancyGrid

    grid = OccupancyGrid(occupancy, grid.resolution)
    structures, deck = structure_mask(grid)
    assert structures[6:8, 6:8, 1:14].all() and structures[14:16, 16:18, 1:12].all()
    assert not structures[28, 20].any() and not structures[2:4, 18:20].any() and not structures[:, :, 0].any()
    surface = default_targets(grid)
    down = surface.faces[:, 2] == -1
    # The deck underside: 32 x 16 voxels at z = 7 m, less the three pile tops that touch it.
    assert np.count_nonzero(down) == 32 * 16 - 3 * 4
    np.testing.assert_allclose(surface.centres[down, 2], 7.0)
    sides = surface.faces[:, 2] == 0
    # Deck piles: 4 sides x 2 voxels x 13 layers each; the free one: 4 x 2 x 11; its top face is a target too.
    assert np.count_nonzero(sides) == 3 * 8 * 13 + 8 * 11
    assert np.count_nonzero(surface.faces[:, 2] == 1) == 4
    assert np.all(np.sum(surface.normals * surface.faces, axis=1) > 0.19)  # smoothed normals face outwards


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
    assert len(boxed) == 8 * 11 + 4 + 6 * 2  # the free pile's sides and top, and the deck's north edge at y = 8 m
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
