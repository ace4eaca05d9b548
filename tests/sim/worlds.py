"""Small hand-built worlds for the simulator's tests."""

import numpy as np

from pierguard.world.grid import OccupancyGrid

RESOLUTION = 0.5


def pier(deck: bool = True) -> OccupancyGrid:
    """24 x 12 x 8 m at 0.5 m: seabed layer, two piles, and (optionally) a deck over x < 14 m; surface at the top."""
    occupancy = np.zeros((48, 24, 16), dtype=bool)
    occupancy[:, :, 0] = True
    occupancy[10:12, 4:6, :] = True
    occupancy[20:22, 17:19, :] = True
    if deck:
        occupancy[:28, :, 14:] = True
    return OccupancyGrid(occupancy, RESOLUTION, np.zeros(3), {"name": "test-pier"})


ROUTE = np.array([[1.25, 6.25, 4.25], [12.25, 6.25, 4.25], [12.25, 9.25, 4.75]])
"""A route under the deck, clear of both piles by more than 0.5 m."""
