"""A small pier for the inspection tests."""

import numpy as np

from pierguard.world.grid import OccupancyGrid


def small_pier() -> OccupancyGrid:
    """16 x 12 x 8 m at 0.5 m: seabed layer, three 1 m square piles from the seabed to a deck over y < 8 m and a
    mooring pile beyond the deck, from the seabed to the surface."""
    occupancy = np.zeros((32, 24, 16), dtype=bool)
    occupancy[:, :, 0] = True
    for i in (6, 14, 22):
        occupancy[i:i + 2, 6:8, :] = True
    occupancy[14:16, 16:18, :] = True  # a mooring pile beyond the deck, up to the surface
    occupancy[:, :16, 14:] = True
    return OccupancyGrid(occupancy, 0.5, np.zeros(3), {"name": "small-pier"})
