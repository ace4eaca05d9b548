import numpy as np

from pierguard.collision.traversal import segments_free
from pierguard.search.astar import astar
from pierguard.search.shortcut import path_length, shortcut


def test_straight_grid_path_collapses_to_its_end_points():
    points = np.array([[0.5, 0.5, 0.5], [1.5, 1.5, 0.5], [2.5, 2.5, 0.5], [3.5, 3.5, 0.5]])
    assert shortcut(np.zeros((4, 4, 1), bool), points).tolist() == [[0.5, 0.5, 0.5], [3.5, 3.5, 0.5]]


def test_detour_keeps_the_corner_that_is_needed():
    blocked = np.zeros((5, 5, 1), bool)
    blocked[2, :4, 0] = True
    path = astar(blocked, (0, 0, 0), (4, 0, 0)).path + 0.5
    short = shortcut(blocked, path)
    assert short[0].tolist() == path[0].tolist() and short[-1].tolist() == path[-1].tolist()
    assert len(short) < len(path)
    assert path_length(short) < path_length(path)
    assert segments_free(blocked, short[:-1], short[1:]).all()


def test_shortcut_never_lengthens_and_stays_free_on_random_maps():
    rng = np.random.default_rng(8)
    for _ in range(100):
        blocked = rng.random((12, 12, 12)) < 0.25
        blocked[0, 0, 0] = blocked[-1, -1, -1] = False
        result = astar(blocked, (0, 0, 0), (11, 11, 11))
        if not result.found:
            continue
        path = result.path + 0.5
        short = shortcut(blocked, path)
        assert path_length(short) <= path_length(path) + 1e-12
        assert segments_free(blocked, short[:-1], short[1:]).all()
        assert len(short) == len({tuple(p) for p in short.tolist()})


def test_path_length():
    assert path_length(np.array([[0, 0, 0], [3, 4, 0], [3, 4, 12]])) == 17.0
    assert path_length(np.zeros((1, 3))) == 0.0
