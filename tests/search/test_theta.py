import numpy as np
import pytest
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from pierguard.collision.traversal import segment_free, segments_free
from pierguard.search.astar import astar
from pierguard.search.theta import lazy_theta

from random_maps import random_problems


def visibility_optimum(blocked, start, goal):
    """Shortest path between voxel centres over every pair of free voxels that see each
    other, by Dijkstra: a lower bound on any path whose corners are voxel centres."""
    free = np.argwhere(~blocked)
    centres = free + 0.5
    i, j = np.triu_indices(len(free), 1)
    sees = segments_free(blocked, centres[i], centres[j])
    i, j = i[sees], j[sees]
    lengths = np.linalg.norm(centres[i] - centres[j], axis=1)
    graph = csr_matrix((np.concatenate([lengths, lengths]), (np.concatenate([i, j]), np.concatenate([j, i]))),
                       shape=(len(free), len(free)))
    index = {tuple(v): k for k, v in enumerate(free)}
    return dijkstra(graph, indices=index[tuple(start)])[index[tuple(goal)]]


def test_paths_are_valid_and_bounded_by_the_visibility_optimum_on_random_maps():
    checked = 0
    for blocked, start, goal in random_problems(3, 120, (3, 8), 0.4):
        result = lazy_theta(blocked, start, goal)
        assert result.found == astar(blocked, start, goal).found
        if not result.found:
            assert result.cost == np.inf and result.vertices.shape == (0, 3)
            continue
        vertices = result.vertices
        assert vertices[0].tolist() == list(start) and vertices[-1].tolist() == list(goal)
        centres = vertices + 0.5
        assert all(segment_free(blocked, a, b) for a, b in zip(centres[:-1], centres[1:]))
        assert result.cost == pytest.approx(np.linalg.norm(np.diff(centres, axis=0), axis=1).sum(), abs=1e-9)
        assert visibility_optimum(blocked, start, goal) <= result.cost + 1e-9
        touched = result.voxels(blocked)
        assert touched[0].tolist() == list(start) and touched[-1].tolist() == list(goal)
        assert len(np.unique(touched, axis=0)) == len(touched)
        assert not blocked[tuple(touched.T)].any()
        dense = np.concatenate([a + (b - a) * np.linspace(0, 1, 400)[:, None] for a, b in zip(centres[:-1], centres[1:])])
        assert set(map(tuple, np.floor(dense).astype(int))) <= set(map(tuple, touched))
        checked += 1
    assert checked > 60


def test_open_grid_path_is_the_straight_line():
    result = lazy_theta(np.zeros((12, 9, 7), bool), (0, 0, 0), (11, 5, 6))
    assert result.vertices.tolist() == [[0, 0, 0], [11, 5, 6]]
    assert result.cost == pytest.approx(np.sqrt(11**2 + 5**2 + 6**2), abs=1e-12)


def test_a_wall_with_a_gap_is_passed_through_the_gap_in_straight_legs():
    blocked = np.zeros((9, 9, 1), bool)
    blocked[4, :, 0] = True
    blocked[4, 6, 0] = False
    result = lazy_theta(blocked, (0, 0, 0), (8, 0, 0))
    assert [4, 6, 0] in result.voxels(blocked).tolist()
    assert visibility_optimum(blocked, (0, 0, 0), (8, 0, 0)) <= result.cost
    assert result.cost < astar(blocked, (0, 0, 0), (8, 0, 0)).cost
    assert len(result.vertices) < len(astar(blocked, (0, 0, 0), (8, 0, 0)).path)


def test_unreachable_goal_and_bad_end_points():
    blocked = np.zeros((5, 5, 5), bool)
    blocked[2] = True
    assert not lazy_theta(blocked, (0, 0, 0), (4, 4, 4)).found
    with pytest.raises(ValueError, match="goal"):
        lazy_theta(blocked, (0, 0, 0), (2, 0, 0))
    with pytest.raises(ValueError, match="start"):
        lazy_theta(blocked, (0, 0, 5), (4, 4, 4))
