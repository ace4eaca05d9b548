import numpy as np
import pytest

from pierguard.collision.safemap import SafeMap
from pierguard.errors import PierGuardError
from pierguard.planners.postprocess import POSTPROCESS, dwa_refine, shortcut_path, smooth_path
from pierguard.world.grid import OccupancyGrid


def pillar_world():
    occ = np.zeros((40, 40, 8), bool)
    occ[18:22, 18:22, :] = True
    return SafeMap(OccupancyGrid(occ, 0.5), clearance=0.5)


def test_shortcut_path_keeps_ends_and_never_lengthens():
    checker = pillar_world()
    path = np.array([[2.0, 2.0, 2.0], [2.0, 18.0, 2.0], [18.0, 18.0, 2.0], [18.0, 2.0, 2.0]])
    short = shortcut_path(checker, path)
    assert np.array_equal(short[0], path[0]) and np.array_equal(short[-1], path[-1])
    assert np.array_equal(short, path[[0, -1]])


def test_smoothing_gives_a_free_curve_with_the_same_ends():
    checker = pillar_world()
    path = np.array([[2.0, 2.0, 2.0], [2.0, 15.0, 2.0], [15.0, 15.0, 2.0], [17.0, 2.0, 2.0]])
    assert checker.path_free(path)
    curve = smooth_path(checker, path)
    assert len(curve) > len(path) and checker.path_free(curve)
    assert np.array_equal(curve[0], path[0]) and np.array_equal(curve[-1], path[-1])
    turns = np.diff(curve, axis=0)
    cos = (turns[:-1] * turns[1:]).sum(1) / np.linalg.norm(turns[:-1], axis=1) / np.linalg.norm(turns[1:], axis=1)
    assert np.degrees(np.arccos(np.clip(cos, -1, 1))).max() < 30


def test_smoothing_densifies_until_free_or_returns_the_path():
    """A one-voxel L corridor: the first curve cuts the corner, later ones hug it."""
    occ = np.ones((12, 12, 3), bool)
    occ[1:10, 1, 1] = False
    occ[9, 1:10, 1] = False
    checker = SafeMap(OccupancyGrid(occ, 1.0), clearance=0.0)
    path = np.array([[1.5, 1.5, 1.5], [9.5, 1.5, 1.5], [9.5, 9.5, 1.5]])
    assert checker.path_free(path)
    assert smooth_path(checker, path, attempts=1) is path
    hugging = smooth_path(checker, path)
    assert hugging is not path and checker.path_free(hugging)


def test_dwa_flies_an_open_path_to_the_goal():
    checker = pillar_world()
    path = np.array([[2.0, 2.0, 2.0], [2.0, 17.0, 2.0], [17.0, 17.0, 3.0]])
    track = dwa_refine(checker, path)
    assert track is not path and checker.path_free(track)
    assert np.array_equal(track[0], path[0]) and np.array_equal(track[-1], path[-1])
    assert len(track) > 10


def test_dwa_gives_up_when_boxed_in():
    occ = np.zeros((20, 20, 20), bool)
    occ[4:7, 4:7, 4:7] = True
    occ[5, 5, 5] = False
    checker = SafeMap(OccupancyGrid(occ, 1.0), clearance=0.0)
    path = np.array([[5.5, 5.5, 5.5], [5.6, 5.5, 5.5], [15.5, 15.5, 15.5]])
    assert dwa_refine(checker, path) is path


@pytest.mark.parametrize("name", list(POSTPROCESS))
def test_every_post_processing_step_returns_a_free_path_with_the_same_ends(name):
    checker = pillar_world()
    path = np.array([[2.0, 2.0, 2.0], [2.0, 15.0, 2.0], [15.0, 15.0, 2.0], [17.0, 2.0, 2.0]])
    done = POSTPROCESS[name].apply(checker, path)
    assert checker.path_free(done) and POSTPROCESS[name].description
    assert np.array_equal(done[0], path[0]) and np.array_equal(done[-1], path[-1])


def test_plan_refuses_an_unknown_post_processing_step_naming_the_steps():
    from pierguard.planners.api import plan
    from pierguard.problems.problem import Problem

    problem = Problem(pillar_world().grid, (1.0, 1.0, 1.0), (18.0, 18.0, 1.0), clearance=0.5)
    with pytest.raises(PierGuardError, match="unknown post-processing 'polish': one of none, shortcut, smooth"):
        plan(problem, "rrt_star", postprocess="polish")
