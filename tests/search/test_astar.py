import heapq
import importlib
import threading

import numpy as np
import pytest
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from pierguard.search.astar import MOVE_COSTS, MOVE_MASKS, MOVES, astar

from random_maps import random_problems

SQRT2, SQRT3 = np.sqrt(2), np.sqrt(3)


def move_graph(blocked):
    """The A* graph built independently: a move is an edge iff its bounding box is free."""
    free = ~blocked
    shape = np.array(blocked.shape)
    rows, cols, weights = [], [], []
    for delta, cost in zip(MOVES, MOVE_COSTS):
        ok = np.ones(blocked.shape, bool)
        for corner in np.ndindex(*(abs(d) + 1 for d in delta)):
            offset = np.sign(delta) * np.array(corner)
            shifted = np.zeros(blocked.shape, bool)
            dst = tuple(slice(max(0, -o), n - max(0, o)) for o, n in zip(offset, shape))
            src = tuple(slice(max(0, o), n - max(0, -o)) for o, n in zip(offset, shape))
            shifted[dst] = free[src]
            ok &= shifted
        source = np.flatnonzero(ok)
        target = np.ravel_multi_index((np.array(np.unravel_index(source, blocked.shape)).T + delta).T, blocked.shape)
        rows.append(source)
        cols.append(target)
        weights.append(np.full(len(source), cost))
    n = blocked.size
    return csr_matrix((np.concatenate(weights), (np.concatenate(rows), np.concatenate(cols))), shape=(n, n))


def move_counts_of(path):
    kinds = np.abs(np.diff(path, axis=0)).sum(axis=1)
    return tuple(int(np.count_nonzero(kinds == n)) for n in (1, 2, 3))


def test_costs_equal_dijkstra_exactly_on_random_maps():
    checked = 0
    for blocked, start, goal in random_problems(2024, 300, (2, 10), 0.45):
        shape = blocked.shape
        result = astar(blocked, start, goal)
        graph = move_graph(blocked)
        dist, pred = dijkstra(graph, indices=np.ravel_multi_index(start, shape), return_predecessors=True)
        target = np.ravel_multi_index(goal, shape)
        assert result.found == np.isfinite(dist[target])
        if result.found:
            node, chain = target, [target]
            while node != np.ravel_multi_index(start, shape):
                node = pred[node]
                chain.append(node)
            reference = np.array(np.unravel_index(np.array(chain[::-1]), shape)).T
            # 1, sqrt2 and sqrt3 are independent over the rationals: equal costs mean equal move counts.
            assert result.move_counts == move_counts_of(reference)
            a, b, c = result.move_counts
            assert result.cost == pytest.approx(a + b * SQRT2 + c * SQRT3, abs=1e-12)
            assert abs(result.cost - dist[target]) < 1e-9
            assert result.path[0].tolist() == list(start) and result.path[-1].tolist() == list(goal)
            steps = np.abs(np.diff(result.path, axis=0))
            assert steps.max() <= 1 and steps.sum(axis=1).min() >= 1
            assert not blocked[tuple(result.path.T)].any()
            checked += 1
        else:
            assert result.path.shape == (0, 3) and result.cost == np.inf
    assert checked > 150


def reference_astar(blocked, start, goal):
    """Textbook A* with one heap of ``(f, h, flat index)`` and lazy deletion: the
    module's documented order (ties in f to the smaller h, then the smaller index),
    written without buckets, bit packing or kept arrays. Returns (path, expansions)."""
    shape = blocked.shape
    boxes = [
        [(a - 1, b - 1, c - 1) for a in range(3) for b in range(3) for c in range(3) if mask >> (a * 9 + b * 3 + c) & 1]
        for mask in MOVE_MASKS
    ]

    def h(p):
        lo, mid, hi = sorted(abs(int(p[i]) - int(goal[i])) for i in range(3))
        return SQRT3 * lo + SQRT2 * (mid - lo) + (hi - mid)

    def free(p):
        return all(0 <= p[i] < shape[i] for i in range(3)) and not blocked[p]

    start, goal = tuple(int(v) for v in start), tuple(int(v) for v in goal)
    g, parent, closed = {start: 0.0}, {start: None}, set()
    heap = [(h(start), h(start), np.ravel_multi_index(start, shape), start)]
    expansions = 0
    while heap:
        _, _, _, node = heapq.heappop(heap)
        if node in closed:
            continue
        closed.add(node)
        expansions += 1
        if node == goal:
            path = [node]
            while parent[path[-1]] is not None:
                path.append(parent[path[-1]])
            return np.array(path[::-1]), expansions
        for move, box, cost in zip(MOVES, boxes, MOVE_COSTS):
            if not all(free((node[0] + a, node[1] + b, node[2] + c)) for a, b, c in box):
                continue
            nb = (node[0] + int(move[0]), node[1] + int(move[1]), node[2] + int(move[2]))
            cand = g[node] + cost
            if nb in closed or cand >= g.get(nb, np.inf):
                continue
            g[nb], parent[nb] = cand, node
            heapq.heappush(heap, (cand + h(nb), h(nb), np.ravel_multi_index(nb, shape), nb))
    return np.empty((0, 3), np.int64), expansions


def test_path_and_expansions_equal_a_textbook_astar_exactly():
    for blocked, start, goal in random_problems(77, 60, (4, 18), 0.4):
        path, expansions = reference_astar(blocked, start, goal)
        result = astar(blocked, start, goal)
        assert result.expansions == expansions
        assert np.array_equal(result.path, path)


def test_kept_arrays_do_not_carry_one_search_into_the_next():
    """A thread's second search on a grid of the same shape equals a first search."""
    rng = np.random.default_rng(5)
    maps = [rng.random((20, 20, 20)) < d for d in (0.35, 0.1, 0.3)]
    for blocked in maps:
        blocked[0, 0, 0] = blocked[-1, -1, -1] = False
    in_turn = [astar(blocked, (0, 0, 0), (19, 19, 19)) for blocked in maps]
    for blocked, second in zip(maps, in_turn):
        first = []
        thread = threading.Thread(target=lambda: first.append(astar(blocked, (0, 0, 0), (19, 19, 19))))
        thread.start()
        thread.join()
        assert first[0].expansions == second.expansions and first[0].cost == second.cost
        assert np.array_equal(first[0].path, second.path)


def test_no_corner_cutting_in_a_plane():
    blocked = np.zeros((2, 2, 1), bool)
    blocked[1, 0, 0] = True
    result = astar(blocked, (0, 0, 0), (1, 1, 0))
    assert result.path.tolist() == [[0, 0, 0], [0, 1, 0], [1, 1, 0]]
    assert result.cost == 2.0


def test_no_corner_cutting_through_a_cube_corner():
    blocked = np.zeros((2, 2, 2), bool)
    blocked[1, 1, 0] = True
    result = astar(blocked, (0, 0, 0), (1, 1, 1))
    assert result.cost == pytest.approx(1 + SQRT2)
    open_cube = astar(np.zeros((2, 2, 2), bool), (0, 0, 0), (1, 1, 1))
    assert open_cube.cost == pytest.approx(SQRT3) and len(open_cube.path) == 2


def test_open_grid_cost_is_the_octile_distance():
    result = astar(np.zeros((10, 8, 6), bool), (0, 0, 0), (9, 7, 3))
    assert result.cost == pytest.approx(3 * SQRT3 + 4 * SQRT2 + 2)
    assert result.move_counts == (2, 4, 3)


def test_wall_with_a_gap_forces_the_detour():
    blocked = np.zeros((5, 5, 1), bool)
    blocked[2, :4, 0] = True
    result = astar(blocked, (0, 0, 0), (4, 0, 0))
    assert [2, 4, 0] in result.path.tolist()
    assert result.cost == pytest.approx(8 + 2 * SQRT2)


def test_unreachable_goal_reports_not_found():
    blocked = np.zeros((5, 5, 5), bool)
    blocked[2, :, :] = True
    result = astar(blocked, (0, 0, 0), (4, 4, 4))
    assert not result.found and result.expansions == 50


def test_start_equals_goal():
    result = astar(np.zeros((3, 3, 3), bool), (1, 1, 1), (1, 1, 1))
    assert result.found and result.cost == 0.0 and result.path.tolist() == [[1, 1, 1]]


@pytest.mark.parametrize("start", [(0, 0, 5), (-1, 0, 0), (1, 1, 1)])
def test_bad_start_is_rejected(start):
    blocked = np.zeros((3, 3, 3), bool)
    blocked[1, 1, 1] = True
    with pytest.raises(ValueError, match="start"):
        astar(blocked, start, (0, 0, 0))


def test_open_list_growth_resumes_exactly():
    rng = np.random.default_rng(1)
    blocked = rng.random((24, 24, 24)) < 0.3
    blocked[0, 0, 0] = blocked[-1, -1, -1] = False
    roomy = astar(blocked, (0, 0, 0), (23, 23, 23))
    tight = astar(blocked, (0, 0, 0), (23, 23, 23), heap_capacity=32)
    assert roomy.found
    assert tight.cost == roomy.cost and tight.expansions == roomy.expansions
    assert np.array_equal(tight.path, roomy.path)


def test_deterministic_paths():
    rng = np.random.default_rng(4)
    blocked = rng.random((16, 16, 16)) < 0.2
    blocked[0, 0, 0] = blocked[-1, -1, -1] = False
    first = astar(blocked, (0, 0, 0), (15, 15, 15))
    second = astar(blocked.copy(), (0, 0, 0), (15, 15, 15))
    assert np.array_equal(first.path, second.path) and first.expansions == second.expansions


def test_move_rule_equals_segment_rule_between_centres():
    """A move is allowed iff the straight segment between the voxel centres is free."""
    from pierguard.collision.traversal import segment_free

    rng = np.random.default_rng(0)
    centre = np.array([1.5, 1.5, 1.5])
    for _ in range(400):
        blocked = rng.random((3, 3, 3)) < 0.25
        blocked[1, 1, 1] = False
        for delta in MOVES:
            box = blocked[tuple(slice(min(1, 1 + d), max(1, 1 + d) + 1) for d in delta)]
            assert segment_free(blocked, centre, centre + delta) == (not box.any())


def test_an_interrupted_search_leaves_the_next_one_exact(monkeypatch):
    """Ctrl-C between two resumptions of a search still clears what it touched."""
    module = importlib.import_module("pierguard.search.astar")
    rng = np.random.default_rng(8)
    blocked = rng.random((24, 24, 24)) < 0.3
    blocked[0, 0, 0] = blocked[-1, -1, -1] = False
    before = astar(blocked, (0, 0, 0), (23, 23, 23))
    search, calls = module._search, []

    def interrupted(*args):
        calls.append(1)
        if len(calls) == 2:
            raise KeyboardInterrupt
        return search(*args)

    monkeypatch.setattr(module, "_search", interrupted)
    with pytest.raises(KeyboardInterrupt):
        astar(blocked, (0, 0, 0), (23, 23, 23), heap_capacity=32)
    monkeypatch.setattr(module, "_search", search)
    after = astar(blocked, (0, 0, 0), (23, 23, 23))
    assert after.expansions == before.expansions and np.array_equal(after.path, before.path)


def test_a_strided_map_is_searched_as_its_copy():
    rng = np.random.default_rng(9)
    wide = rng.random((20, 18, 30)) < 0.25
    view = wide[:, :, ::2].transpose(1, 0, 2)
    view_copy = np.ascontiguousarray(view)
    view_copy[0, 0, 0] = view_copy[-1, -1, -1] = False
    wide[:, :, ::2] = view_copy.transpose(1, 0, 2)
    strided = astar(view, (0, 0, 0), (17, 19, 14))
    copied = astar(view_copy, (0, 0, 0), (17, 19, 14))
    assert strided.found and strided.expansions == copied.expansions
    assert np.array_equal(strided.path, copied.path)


def test_the_counters_are_a_named_record_the_search_resumes_from():
    from pierguard.search.astar import COUNTERS

    assert COUNTERS.names == ("open", "expansions", "pool_used", "bucket", "touched")
    blocked = np.zeros((24, 24, 24), bool)
    blocked[12, 1:, :] = True
    tight = astar(blocked, (0, 0, 0), (23, 23, 23), heap_capacity=32)
    roomy = astar(blocked, (0, 0, 0), (23, 23, 23), heap_capacity=1 << 16)
    assert tight.expansions == roomy.expansions and np.array_equal(tight.path, roomy.path)
