import numpy as np
import pytest

from pierguard.mission.geo import GeoError, GeoOrigin, from_geodetic, to_geodetic

ORIGIN = GeoOrigin(43.2965, 5.3698, 12.0)


def test_origin_maps_to_itself_on_the_surface():
    np.testing.assert_allclose(to_geodetic(np.array([[0.0, 0.0, 12.0]]), ORIGIN), [[43.2965, 5.3698, 0.0]], rtol=0, atol=1e-12)


def test_one_degree_of_latitude_is_about_111_km():
    north = to_geodetic(np.array([[0.0, 111_000.0, 12.0]]), ORIGIN)[0]
    assert north[0] - 43.2965 == pytest.approx(111_000.0 / 111_132.0, rel=2e-3)
    assert north[1] == pytest.approx(5.3698, abs=1e-9)


def test_altitude_is_minus_depth_and_round_trip_is_exact():
    points = np.array([[0.0, 0.0, 12.0], [100.0, -50.0, 3.5], [25.0, 40.0, 0.25]])
    geo = to_geodetic(points, ORIGIN)
    assert geo[:, 2].tolist() == [0.0, -8.5, -11.75]
    np.testing.assert_allclose(from_geodetic(geo, ORIGIN), points, atol=1e-7)


@pytest.mark.parametrize("args", [(90.0, 0.0), (-91.0, 0.0), (0.0, 181.0), (float("nan"), 0.0), (0.0, 0.0, float("inf"))])
def test_bad_origins(args):
    with pytest.raises(GeoError):
        GeoOrigin(*args)


def test_dict_round_trip_and_errors():
    assert GeoOrigin.from_dict(ORIGIN.to_dict()) == ORIGIN
    with pytest.raises(GeoError, match="bad geo origin"):
        GeoOrigin.from_dict({"latitude": 1.0})
