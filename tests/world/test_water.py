"""Water open to the surface, and the top of the water under a shell."""

import numpy as np

from pierguard.world.arrays import open_water, water_top


def test_open_water_is_free_all_the_way_up_to_the_surface_layer():
    free = np.ones((3, 1, 5), dtype=bool)
    free[1, 0, 3] = False  # a deck over the middle column
    free[:, :, 4] = False  # the shell on top
    column = open_water(free, 3)
    assert column[0, 0, :4].all() and column[2, 0, :4].all()
    assert not column[1, 0].any() and not column[:, :, 4].any()


def test_water_top_skips_the_shell_but_not_down_to_a_cave():
    heights = np.arange(6) + 0.5
    free = np.zeros((2, 2, 6), dtype=bool)
    free[:, :, 1:4] = True  # water up to layer 3 under a two-layer lid
    assert water_top(free, heights, 6.0, reach=3.0) == 3
    assert water_top(free, heights, 6.0, reach=2.0) == -1  # only layers 4 and 5 lie within 2 m: no water there
