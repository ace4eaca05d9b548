"""The product's visibility test against the independent one (sampled sight lines, written apart from the product)."""

import numpy as np
import pytest
from inspection.independent_visibility import Cam, exposed_faces, grazing, seen_from
from inspection.worlds import small_pier

from pierguard.collision.safemap import SafeMap
from pierguard.inspection.camera import Camera, seen
from pierguard.inspection.targets import default_targets
from pierguard.world import scenes
from pierguard.world.grid import OccupancyGrid


def random_pier(seed: int) -> OccupancyGrid:
    """A small random pier: seabed, piles of random cross-section to a deck, boulders, seagrass, braces."""
    rng = np.random.default_rng(seed)
    occupancy = np.zeros((28, 24, 12), bool)
    occupancy[:, :, 0] = True
    occupancy[2:26, 2:22, 10:] = True
    for _ in range(6):
        i, j = rng.integers(3, 22, size=2)
        w, h = rng.integers(1, 4, size=2)
        occupancy[i:i + w, j:j + h, :] = True
    for _ in range(5):
        i, j, k = rng.integers(1, 24), rng.integers(1, 20), rng.integers(1, 4)
        occupancy[i:i + 2, j:j + 2, 1:k + 1] = True
    for _ in range(4):
        i, j = rng.integers(1, 27), rng.integers(1, 23)
        occupancy[i, j, 1:int(rng.integers(2, 7))] = True
    return OccupancyGrid(occupancy, float(rng.choice([0.25, 0.5])), rng.uniform(-3, 3, size=3))


@pytest.mark.parametrize("world", [0, 1, 2, "small", "demo"])
def test_the_product_and_the_independent_test_agree_on_every_face_but_grazing_ones(world):
    grid = (small_pier() if world == "small" else scenes.demo_pier() if world == "demo" else random_pier(world))
    surface = default_targets(grid)
    # The product's faces are exposed faces of the structure, as the independent reading finds them.
    voxels, normals = exposed_faces(grid.occupancy)
    known = {(*v, *d) for v, d in zip(voxels.tolist(), normals.tolist())}
    assert {(*v, *d) for v, d in zip(surface.voxels.tolist(), surface.faces.tolist())} <= known
    rng = np.random.default_rng(7)
    sight = SafeMap(grid, 0.0)
    free = np.argwhere(~SafeMap(grid, 0.3).blocked)
    camera = Camera()
    agree = disagree = seen_count = 0
    for trial in range(40):
        if trial % 2:  # anywhere, looking anywhere
            position = grid.index_to_world(free[rng.integers(len(free))]) + rng.uniform(-0.2, 0.2, 3) * grid.resolution
            yaw, tilt = rng.uniform(-np.pi, np.pi), rng.uniform(-1.2, 1.2)
        else:  # off a target face, looking back at it roughly
            index = rng.integers(len(surface))
            position = surface.centres[index] + surface.normals[index] * rng.uniform(0.6, 2.5)
            look = -surface.normals[index] + rng.normal(0, 0.3, 3)
            yaw, tilt = np.arctan2(look[1], look[0]), np.arctan2(look[2], np.hypot(look[0], look[1]))
        product = seen(camera, sight, position, yaw, tilt, surface.centres, surface.normals, surface.faces,
                       grid.resolution)
        # The rule: within the incidence limit of the surface normal, never from behind the voxel face.
        other = seen_from(grid.occupancy, grid.resolution, grid.origin, Cam(face_incidence=90.0), position, yaw, tilt,
                          surface.voxels, surface.faces, fitted=surface.normals)
        seen_count += int(product.sum())
        differ = np.flatnonzero(product != other)
        agree += len(product) - len(differ)
        disagree += len(differ)
        for index in differ:
            end = surface.centres[index] + 0.25 * grid.resolution * surface.faces[index]
            # Within one sample step of a blocked cube: where sampling cannot tell a touch from a miss.
            assert grazing(grid.occupancy, grid.resolution, grid.origin, position, end, grid.resolution / 16), index
            assert product[index] == 0  # the product's contact rule is the stricter one
    assert seen_count > 100
    assert disagree <= 0.002 * (agree + disagree)
