import numpy as np
import pytest

from pierguard.planners.tree import Trees, add_node, attach, detach, near, nearest, rebuild_hash


def filled(count, seed=0, shape=(20, 20, 20), cell=2.5):
    rng = np.random.default_rng(seed)
    trees = Trees.empty(count + 1, shape, cell)
    points = rng.uniform(0, shape, size=(count, 3))
    T = trees
    add_node(T, 0, points[0], -1, 0.0, cell)
    for n in range(1, count):
        add_node(T, 0, points[n], int(rng.integers(0, n)), float(n), cell)
    return trees, points


def test_nearest_matches_brute_force_including_far_queries():
    trees, points = filled(300)
    rng = np.random.default_rng(1)
    for q in np.vstack([rng.uniform(0, 20, size=(300, 3)), rng.uniform(-30, 50, size=(50, 3))]):
        d = np.linalg.norm(points - q, axis=1)
        assert nearest(trees, 0, q, trees.cell, 300) == int(np.argmin(d))


@pytest.mark.parametrize("cell", [0.7, 2.5, 7.0])
def test_nearest_matches_brute_force_in_clusters_at_every_cell_size(cell):
    """Clustered nodes put the nearest one rings away or just across a cell face: the shell search must stop
    only when no unscanned cell can hold a nearer node."""
    rng = np.random.default_rng(8)
    centres = rng.uniform(0, 20, size=(6, 3))
    points = np.clip(centres[rng.integers(0, 6, 600)] + rng.normal(0, 0.8, size=(600, 3)), 0, 19.99)
    trees = Trees.empty(601, (20, 20, 20), cell)
    for n, p in enumerate(points):
        add_node(trees, 0, p, -1 if n == 0 else n - 1, 0.0, cell)
    for q in np.vstack([rng.uniform(0, 20, size=(400, 3)), centres + rng.normal(0, 2.0, size=(6, 3))]):
        assert nearest(trees, 0, q, cell, 600) == int(np.argmin(np.linalg.norm(points - q, axis=1)))


def test_nearest_ties_and_nodes_on_cell_faces_match_brute_force():
    """Nodes on the hash cells' faces and repeated nodes: a cell the search skips as farther than the best so far
    never held a node as near, and ties still go to the smaller index (``np.argmin``'s first)."""
    cell = 2.5
    lattice = np.stack(np.meshgrid(*[np.arange(0.0, 20.0, cell)] * 3, indexing="ij"), axis=-1).reshape(-1, 3)
    points = np.vstack([lattice[::3], lattice[::5], lattice[1::7] + [0.0, 1e-12, 0.0]])
    trees = Trees.empty(len(points) + 1, (20, 20, 20), cell)
    for n, q in enumerate(points):
        add_node(trees, 0, q, -1 if n == 0 else 0, 0.0, cell)
    rng = np.random.default_rng(3)
    queries = np.vstack([lattice, lattice + cell / 2, lattice + [cell / 2, 0.0, 0.0], rng.uniform(0, 20, (300, 3))])
    for q in queries:
        assert nearest(trees, 0, q, cell, len(points)) == int(np.argmin(np.sum((points - q) ** 2, axis=1)))


def test_nearest_in_a_tiny_tree_far_away():
    trees, points = filled(2)
    assert nearest(trees, 0, np.array([19.9, 19.9, 19.9]), trees.cell, 2) == int(np.argmin(np.linalg.norm(points - 19.9, axis=1)))


def test_near_matches_brute_force():
    trees, points = filled(400, seed=3)
    out = np.zeros(400, np.int64)
    rng = np.random.default_rng(2)
    for q, r in zip(rng.uniform(0, 20, size=(200, 3)), rng.uniform(0.5, 6, size=200)):
        m = near(trees, 0, q, r, trees.cell, out)
        assert sorted(out[:m].tolist()) == np.flatnonzero(np.linalg.norm(points - q, axis=1) <= r).tolist()


def test_dead_nodes_are_skipped_after_rebuild():
    trees, points = filled(200, seed=4)
    dead = np.arange(1, 200, 2)
    trees.alive[0, dead] = False
    rebuild_hash(trees, 0, trees.cell)
    live = np.setdiff1d(np.arange(200), dead)
    out = np.zeros(200, np.int64)
    for q in np.random.default_rng(5).uniform(0, 20, size=(100, 3)):
        d = np.linalg.norm(points[live] - q, axis=1)
        assert nearest(trees, 0, q, trees.cell, len(live)) == live[np.argmin(d)]
        m = near(trees, 0, q, 4.0, trees.cell, out)
        assert sorted(out[:m].tolist()) == live[d <= 4.0].tolist()


def children(trees, n):
    c, kids = trees.first_child[0, n], []
    while c >= 0:
        kids.append(int(c))
        c = trees.next_sibling[0, c]
    return sorted(kids)


def test_detach_and_attach_keep_child_lists_consistent():
    trees = Trees.empty(8, (4, 4, 4), 1.0)
    T = trees
    for n, parent in enumerate([-1, 0, 0, 0, 1, 1]):
        add_node(T, 0, np.full(3, 0.5 + n * 0.1), parent, 0.0, 1.0)
    assert children(trees, 0) == [1, 2, 3] and children(trees, 1) == [4, 5]
    detach(T, 0, 2)
    attach(T, 0, 2, 1)
    assert children(trees, 0) == [1, 3] and children(trees, 1) == [2, 4, 5] and trees.parent[0, 2] == 1
    detach(T, 0, 5)
    attach(T, 0, 5, 3)
    assert children(trees, 1) == [2, 4] and children(trees, 3) == [5]


def test_growing_keeps_nodes_and_queries():
    trees, points = filled(50, seed=6)
    bigger = trees.grown()
    assert bigger.capacity == 2 * trees.capacity
    q = np.array([10.0, 10.0, 10.0])
    assert nearest(bigger, 0, q, bigger.cell, 50) == int(np.argmin(np.linalg.norm(points - q, axis=1)))


def test_edges_join_each_live_child_to_its_parent():
    trees, points = filled(30, seed=6)
    trees.alive[0, [3, 7]] = False
    edges = trees.edges(0)
    live_children = [n for n in range(1, 30) if n not in (3, 7)]
    assert edges.shape == (27, 2, 3)
    np.testing.assert_array_equal(edges[:, 1], points[live_children])
    np.testing.assert_array_equal(edges[:, 0], points[trees.parent[0, live_children]])
    assert trees.edges(1).shape == (0, 2, 3)


@pytest.mark.parametrize("name", ["rrt_star", "rrt_star_connect", "rbi_rrt_star", "informed_rrt_star", "pierguard"])
@pytest.mark.parametrize("iterations", [50, 400, 3000])
def test_every_live_node_costs_its_parent_plus_the_edge(name, iterations, hard_problems):
    """After rewiring, pruning and swapping, every cost-to-come is exact (cost model: length in metres)."""
    from pierguard.heuristic.labels import corridor
    from pierguard.planners import strategies
    from pierguard.planners.registry import build
    from pierguard.planners.result import Budget
    from pierguard.sampling.rng import seed_state

    problem = hard_problems[1]
    planner = build(name, problem, corridor(problem, dilation=2) if name == "pierguard" else None)
    run = strategies._Run(planner, problem, Budget(max_iterations=iterations), seed_state(7))
    run.execute(7)
    trees, res = run.trees, problem.grid.resolution
    checked = 0
    for t in range(1 + planner.bidirectional):
        n = int(trees.count[t])
        live = np.flatnonzero(trees.alive[t, :n] & (trees.parent[t, :n] >= 0))
        parent = trees.parent[t, live]
        assert trees.alive[t, parent].all()
        edge = res * np.linalg.norm(trees.pos[t, live] - trees.pos[t, parent], axis=1)
        np.testing.assert_allclose(trees.cost[t, live], trees.cost[t, parent] + edge, rtol=1e-9, atol=1e-9)
        roots = np.flatnonzero(trees.alive[t, :n] & (trees.parent[t, :n] < 0))
        assert np.all(trees.cost[t, roots] == 0.0)
        checked += len(live)
    assert checked >= 10


def test_k_nearest_keeps_the_nearest_in_stable_order():
    """The near set's k-nearest cut equals a stable sort by distance, ties kept in near-set order."""
    from pierguard.planners.extend import _keep_nearest

    rng = np.random.default_rng(4)
    for _ in range(300):
        m = int(rng.integers(1, 300))
        k = int(rng.integers(1, m + 1))
        dist2 = np.concatenate([rng.integers(0, 8, m).astype(float), rng.uniform(size=5)])  # ties, and rows past m
        items = rng.permutation(1000)[:m]
        kept = items.copy()
        _keep_nearest(dist2, kept, m, k)
        assert np.array_equal(kept[:k], items[np.argsort(dist2[:m], kind="stable")[:k]])
        assert np.array_equal(kept[k:], items[k:])
