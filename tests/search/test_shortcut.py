import numpy as np

from pierguard.collision.traversal import segments_free
from pierguard.search.astar import astar
from pierguard.search.shortcut import path_length, point_shortcuts, shortcut, sight_indices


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


def random_astar_paths(seed, maps):
    """(blocked, A* path through voxel centres) on those of ``maps`` random 12^3 maps at 25 % where one exists."""
    rng = np.random.default_rng(seed)
    for _ in range(maps):
        blocked = rng.random((12, 12, 12)) < 0.25
        blocked[0, 0, 0] = blocked[-1, -1, -1] = False
        result = astar(blocked, (0, 0, 0), (11, 11, 11))
        if result.found:
            yield blocked, result.path + 0.5


def test_shortcut_never_lengthens_and_stays_free_on_random_maps():
    for blocked, path in random_astar_paths(8, 100):
        short = shortcut(blocked, path)
        assert path_length(short) <= path_length(path) + 1e-12
        assert segments_free(blocked, short[:-1], short[1:]).all()
        assert len(short) == len({tuple(p) for p in short.tolist()})


def test_path_length():
    assert path_length(np.array([[0, 0, 0], [3, 4, 0], [3, 4, 12]])) == 17.0
    assert path_length(np.zeros((1, 3))) == 0.0


def closed_cube_hits(blocked, points):
    """Brute force: whether any point (n, 3) lies in the closed cube of a blocked voxel."""
    cells = np.argwhere(blocked)
    inside = ((points[:, None, :] >= cells[None] - 1e-9) & (points[:, None, :] <= cells[None] + 1 + 1e-9)).all(axis=2)
    return bool(inside.any())


def dense(points, step=0.005):
    """Points every ``step`` voxels along a polyline, shape (m, 3)."""
    parts = [np.linspace(a, b, max(2, int(np.ceil(np.linalg.norm(b - a) / step)) + 1)) for a, b in zip(points[:-1], points[1:])]
    return np.concatenate(parts)


def wall_world():
    """A wall x in [8, 12], y in [0, 14] through the whole depth; start and goal on either side of it."""
    blocked = np.zeros((20, 20, 3), bool)
    blocked[8:12, :14, :] = True
    start, goal = np.array([2.0, 2.0, 1.5]), np.array([18.0, 2.0, 1.5])
    taut = 2 * np.hypot(6.0, 12.0) + 4.0  # over the wall's end, touching its two corners
    return blocked, start, goal, taut


def test_point_shortcuts_pull_a_detour_to_the_taut_path():
    blocked, start, goal, taut = wall_world()
    detour = np.array([start, [2.0, 18.0, 1.5], [18.0, 18.0, 1.5], goal])
    buffer = np.zeros((64, 3))
    buffer[:4] = detour
    n, checks = point_shortcuts(blocked, buffer, 4, 2000, 0)
    path = buffer[:n].copy()
    assert path[0].tolist() == start.tolist() and path[-1].tolist() == goal.tolist()
    assert 0 < checks <= 2000 + n * n  # at most one per trial, then the vertex shortcut of the result
    assert taut < path_length(path) <= 1.005 * taut  # contact is blocked: the taut length itself is never reached
    assert segments_free(blocked, path[:-1], path[1:]).all()
    assert not closed_cube_hits(blocked, dense(path))
    again = np.zeros((64, 3))
    again[:4] = detour
    assert point_shortcuts(blocked, again, 4, 2000, 0)[0] == n and np.array_equal(again[:n], path)  # fixed by its inputs


def test_point_shortcuts_never_lengthen_and_stay_free_on_random_maps():
    tight_total = vertex_total = 0.0
    for trial, (blocked, path) in enumerate(random_astar_paths(3, 60)):
        buffer = np.zeros((len(path) + 40, 3))
        buffer[: len(path)] = path
        n, _ = point_shortcuts(blocked, buffer, len(path), 200, trial)
        tight = buffer[:n]
        assert path_length(tight) <= path_length(path) + 1e-9
        assert tight[0].tolist() == path[0].tolist() and tight[-1].tolist() == path[-1].tolist()
        assert segments_free(blocked, tight[:-1], tight[1:]).all()
        assert not closed_cube_hits(blocked, dense(tight, 0.02))
        tight_total += path_length(tight)
        vertex_total += path_length(shortcut(blocked, path))
    assert tight_total < 0.99 * vertex_total  # shorter than shortcutting at vertices only


def test_point_shortcuts_with_no_room_leave_the_path_to_the_vertex_shortcut():
    blocked, start, goal, _ = wall_world()
    detour = np.array([start, [2.0, 18.0, 1.5], [18.0, 18.0, 1.5], goal])
    full = detour.copy()  # no spare row: every trial would overflow
    n, checks = point_shortcuts(blocked, full, 4, 100, 0)
    assert checks == sight_indices(blocked, detour.copy(), 4)[1]
    assert np.array_equal(full[:n], detour[sight_indices(blocked, detour.copy(), 4)[0]])
