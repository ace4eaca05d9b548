"""An inspection of a small pier end to end, scored again by the independent visibility test, and the two patterns."""

import numpy as np
import pytest
from inspection.independent_visibility import Cam, seen_by_any
from inspection.worlds import small_pier

from pierguard.collision.safemap import SafeMap
from pierguard.errors import PierGuardError
from pierguard.inspection import Camera, default_launch, default_targets, grid_join, plan_inspection
from pierguard.inspection.passes import SAMPLE_STEP
from pierguard.inspection.patterns import figure_eight, lawnmower
from pierguard.inspection.structure import find_structure

CLEARANCE = 0.5


@pytest.fixture(scope="module")
def pier():
    return small_pier()


@pytest.fixture(scope="module")
def safe(pier):
    return SafeMap(pier, CLEARANCE)


@pytest.fixture(scope="module")
def structure(pier):
    return find_structure(pier)


@pytest.fixture(scope="module")
def inspection(pier, safe, structure):
    return plan_inspection(safe, default_targets(pier, structure), camera=Camera(), launch=default_launch(safe),
                           join=grid_join, structure=structure, rng=3, jobs=1)


def poses(mission):
    """The mission's camera poses as an independent reader takes them: each still, and every SAMPLE_STEP metres
    along each video leg with the leg's first yaw and tilt."""
    points, yaw, tilt = [], [], []
    for i in np.flatnonzero(mission.capture):
        points.append(mission.waypoints[i])
        yaw.append(mission.yaw[i])
        tilt.append(mission.tilt[i])
    for i in np.flatnonzero(mission.video):
        a, b = mission.waypoints[i], mission.waypoints[i + 1]
        count = max(1, int(np.ceil(np.linalg.norm(b - a) / SAMPLE_STEP))) + 1
        for t in np.linspace(0, 1, count):
            points.append(a * (1 - t) + b * t)
            yaw.append(mission.yaw[i])
            tilt.append(mission.tilt[i])
    return np.array(points), np.array(yaw), np.array(tilt)


def test_the_mission_sees_what_an_independent_reading_of_its_poses_sees(pier, safe, inspection):
    surface = inspection.surface
    points, yaw, tilt = poses(inspection)
    again = seen_by_any(pier.occupancy, pier.resolution, pier.origin, Cam(face_incidence=90.0), points, yaw, tilt,
                        surface.voxels, surface.faces, fitted=surface.normals)
    # The independent test may see a few more (grazing sight lines, where the product is the stricter); never fewer.
    assert np.all(again[inspection.seen])
    assert np.count_nonzero(again & ~inspection.seen) <= 0.005 * len(surface)
    report = inspection.report["coverage"]
    assert report["all"]["seen"] == pytest.approx(inspection.seen.mean(), abs=1e-5)
    assert report["pile_surface"]["seen"] >= 0.98 and report["deck_underside"]["seen"] >= 0.98


def test_the_tour_starts_and_ends_at_launch_keeps_the_clearance_and_records_on_passes(safe, inspection):
    launch = default_launch(safe)
    np.testing.assert_allclose(inspection.waypoints[0], launch)
    np.testing.assert_allclose(inspection.waypoints[-1], launch)
    assert safe.path_free(inspection.waypoints)
    assert len(inspection.video) == len(inspection.waypoints) - 1
    report = inspection.report
    assert report["passes"] == sum(p.kind != "still" for p in inspection.passes) >= 8
    legs = np.linalg.norm(np.diff(inspection.waypoints, axis=0), axis=1)
    assert report["video_m"] == pytest.approx(legs[inspection.video].sum(), abs=1e-3)
    assert report["lower_bound_m"] <= report["length_m"] + 1e-6
    # Along a video leg the camera is held: the leg's two waypoints share their yaw and tilt.
    legs = np.flatnonzero(inspection.video)
    np.testing.assert_allclose(inspection.yaw[legs], inspection.yaw[legs + 1])
    np.testing.assert_allclose(inspection.tilt[legs], inspection.tilt[legs + 1])
    # Column passes are vertical, deck lanes horizontal with the camera looking up.
    for p in inspection.passes:
        if p.kind == "column":
            assert np.allclose(p.ends[0, :2], p.ends[1, :2]) and p.tilt == 0
        elif p.kind == "deck":
            assert p.ends[0, 2] == p.ends[1, 2] and p.tilt == pytest.approx(np.pi / 2)


def test_the_same_seed_gives_the_same_mission(pier, safe, structure, inspection):
    again = plan_inspection(safe, default_targets(pier, structure), camera=Camera(), launch=default_launch(safe),
                            join=grid_join, structure=structure, rng=3, jobs=1)
    np.testing.assert_array_equal(again.waypoints, inspection.waypoints)


def test_stills_mode_takes_pictures_only(pier, safe, structure):
    stills = plan_inspection(safe, default_targets(pier, structure), camera=Camera(), launch=default_launch(safe),
                             join=grid_join, structure=structure, mode="stills", rng=3, jobs=1)
    assert not stills.video.any() and stills.capture.sum() == stills.report["stills"] > 0
    assert stills.report["coverage"]["all"]["seen"] >= 0.95


def test_a_spec_plans_what_its_fields_given_one_by_one_plan(pier, safe, structure):
    from pierguard.inspection.spec import InspectionSpec

    common = dict(camera=Camera(), launch=default_launch(safe), join=grid_join, structure=structure, rng=3, jobs=1)
    by_spec = plan_inspection(safe, default_targets(pier, structure), spec=InspectionSpec(mode="stills"), **common)
    by_field = plan_inspection(safe, default_targets(pier, structure), mode="stills", **common)
    np.testing.assert_array_equal(by_spec.waypoints, by_field.waypoints)
    with pytest.raises(TypeError):
        plan_inspection(safe, default_targets(pier, structure), zoom=2.0, **common)
    with pytest.raises(PierGuardError, match="--mode 'photos': choose one of video, stills"):
        plan_inspection(safe, default_targets(pier, structure), mode="photos", **common)


def test_patterns_circle_and_sweep_the_piles_collision_free(pier, safe, structure):
    surface = default_targets(pier, structure)
    launch = default_launch(safe)
    p, q = structure.piles[0], structure.piles[1]
    eight = figure_eight(safe, surface, structure, (0, 1), camera=Camera(), launch=launch, join=grid_join,
                         standoff=1.0, depths=[4.0])
    assert safe.path_free(eight.waypoints)
    loop = eight.waypoints[np.r_[eight.video, False] | np.r_[False, eight.video]]
    assert np.allclose(loop[:, 2], pier.surface_z - 4.0)
    near_p = np.abs(np.linalg.norm(loop[:, :2] - p.centre, axis=1) - (p.reach + 1.0)) < 2e-6  # written to the micrometre
    near_q = np.abs(np.linalg.norm(loop[:, :2] - q.centre, axis=1) - (q.reach + 1.0)) < 2e-6
    assert np.all(near_p | near_q) and near_p.sum() > 12 and near_q.sum() > 12
    # One continuous eight: it crosses itself once, between the piles, where the two crossing legs meet.
    crossing = [i for i in range(len(loop) - 1) if near_p[i] != near_p[i + 1]]
    assert len(crossing) == 2
    mids = [0.5 * (loop[i] + loop[i + 1])[:2] for i in crossing]
    between = p.centre + (q.centre - p.centre) * (p.reach + 1.0) / (p.reach + q.reach + 2.0)
    np.testing.assert_allclose(mids, [between, between], atol=2e-6)
    sweep = lawnmower(safe, surface, structure, (0, 2), camera=Camera(), launch=launch, join=grid_join, standoff=1.0)
    assert safe.path_free(sweep.waypoints)
    ends = sweep.waypoints[np.r_[sweep.video, False]]
    assert len(np.unique(np.round(ends[:, 2], 6))) == 3 and eight.report["seen"] > 0


def test_bad_patterns_are_refused_in_one_line(pier, safe, structure):
    surface, launch = default_targets(pier, structure), default_launch(safe)
    with pytest.raises(PierGuardError, match="within the 0.5 m clearance|not collision-free|overlap"):
        figure_eight(safe, surface, structure, (0, 1), camera=Camera(), launch=launch, join=grid_join, standoff=0.2,
                     depths=[4.0])
    with pytest.raises(PierGuardError, match="pile numbers from 0 to 3"):
        figure_eight(safe, surface, structure, (0, 9), camera=Camera(), launch=launch, join=grid_join, standoff=1.0)
    with pytest.raises(PierGuardError, match="outside the water"):
        lawnmower(safe, surface, structure, (0, 2), camera=Camera(), launch=launch, join=grid_join, standoff=1.0,
                  depths=[0.2])
    with pytest.raises(PierGuardError, match="more than twice the camera's 1 m range"):
        lawnmower(safe, surface, structure, (0, 2), camera=Camera(min_range=0.5, max_range=1.0), launch=launch,
                  join=grid_join, standoff=0.8)


def test_anchored_candidates_look_at_their_anchor_from_the_close_standoffs(pier, safe):
    from pierguard.inspection.survey import CLOSE_SPREAD, CLOSE_STANDOFFS
    from pierguard.inspection.viewpoints import candidates, look_angles

    surface = default_targets(pier, find_structure(pier))
    reach = safe.component(default_launch(safe))
    anchor = int(np.argmax(surface.normals[:, 0]))  # a face looking along +x
    views = candidates(safe, surface, Camera(), reach, np.random.default_rng(1), CLOSE_STANDOFFS,
                       among=np.array([anchor]), spread=CLOSE_SPREAD, repeats=3)
    assert len(views.positions) > 0
    offset = views.positions - surface.centres[anchor]
    along = offset @ surface.normals[anchor]
    # Level candidates stand off along the normal at a close standoff; raised ones only add height.
    assert np.all(np.isclose(along[:, None], np.array(CLOSE_STANDOFFS)[None], atol=2e-6).any(axis=1)
                  | (offset[:, 2] > 0))
    sideways = np.linalg.norm(offset - np.outer(along, surface.normals[anchor]), axis=1)
    assert np.all(sideways <= CLOSE_SPREAD * np.sqrt(3) * max(CLOSE_STANDOFFS) * 1.5 + 1e-6)
    yaw, tilt = look_angles(surface.centres[anchor] - views.positions)
    np.testing.assert_allclose(np.cos(views.yaw - yaw), 1.0, atol=1e-9)  # positions are rounded to the micrometre
    np.testing.assert_allclose(views.tilt, tilt, atol=1e-5)


@pytest.mark.parametrize("options, message", [
    ({"mode": "sideways"}, "--mode 'sideways'"), ({"speed": 0.0}, "--speed must be a positive"),
    ({"speed": float("nan")}, "--speed must be a positive"), ({"coverage": 1.5}, "--coverage must lie in"),
    ({"overlap": 1.0}, "--overlap must lie in"), ({"standoff": 1e3}, "lies outside the camera's range"),
])
def test_an_inspection_spec_refuses_what_cannot_be_flown(options, message):
    from pierguard.inspection.spec import InspectionSpec

    with pytest.raises(PierGuardError, match=message):
        InspectionSpec(**options).check(Camera(), 0.5)
    InspectionSpec().check(Camera(), 0.5)  # the defaults fly
