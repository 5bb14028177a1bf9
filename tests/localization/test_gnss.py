"""GNSS helpers and the haversine distance of §3.3.3 (eq. 3.5–3.8) against geodesics."""

from __future__ import annotations

import math

import numpy as np
import pymap3d
import pytest
from geographiclib.geodesic import Geodesic

from vinenav.core.geodesy import (
    EARTH_RADIUS_M,
    GeodeticPoint,
    enu_to_geodetic,
    enu_to_geodetic_many,
    haversine_many_m,
    step_geodetic,
)
from vinenav.core.messages import CovarianceType, Header, NavSatFix, NavSatStatus
from vinenav.localization import (
    fix_to_map,
    has_fix,
    haversine_m,
    horizontal_sigma_m,
    is_trustworthy,
)

ORIGIN = GeodeticPoint(45.0628, 7.6616, 240.0)


@pytest.mark.parametrize("latitude_deg", [45.0628, 0.0, -33.9, 60.0, 80.0])
def test_haversine_within_1mm_of_the_geodesic_over_100m(latitude_deg: float) -> None:
    origin = GeodeticPoint(latitude_deg, 7.6616, 240.0)
    worst = 0.0
    for azimuth_deg in range(0, 360, 15):
        a = math.radians(azimuth_deg)
        p = enu_to_geodetic(origin, 100.0 * math.sin(a), 100.0 * math.cos(a))
        ref = Geodesic.WGS84.Inverse(
            origin.latitude_deg, origin.longitude_deg, p.latitude_deg, p.longitude_deg
        )["s12"]
        d = haversine_m(origin.latitude_deg, origin.longitude_deg, p.latitude_deg, p.longitude_deg)
        worst = max(worst, abs(d - ref))
    assert worst <= 1e-3


@pytest.mark.parametrize("latitude_deg", [0.0, 45.0628, -33.9, 60.0])
def test_a_small_step_lands_within_2mm_of_the_geodesic(latitude_deg: float) -> None:
    origin = GeodeticPoint(latitude_deg, 7.6616, 240.0)
    for distance_m in (1.0, 10.0, 100.0):
        for azimuth_deg in range(0, 360, 15):
            a = math.radians(azimuth_deg)
            p = step_geodetic(origin, distance_m * math.sin(a), distance_m * math.cos(a))
            ref = Geodesic.WGS84.Direct(
                origin.latitude_deg, origin.longitude_deg, azimuth_deg, distance_m
            )
            miss = haversine_m(p.latitude_deg, p.longitude_deg, ref["lat2"], ref["lon2"])
            assert miss <= 2e-3 * distance_m / 100.0 + 1e-6, (distance_m, azimuth_deg)
            assert p.altitude_m == origin.altitude_m


def test_many_points_convert_as_one_at_a_time() -> None:
    origin = GeodeticPoint(45.0628, 7.6616, 240.0)
    east = np.array([0.0, 12.5, -300.25, 1e-3])
    north = np.array([0.0, -7.0, 180.0, 2500.0])
    many = enu_to_geodetic_many(origin, east, north)
    assert many == [
        enu_to_geodetic(origin, float(e), float(n)) for e, n in zip(east, north, strict=True)
    ]
    # 100 m north is about 0.0009 degrees of latitude (1 degree ≈ 111.1 km here)
    assert enu_to_geodetic_many(origin, np.array([0.0]), np.array([100.0]))[0].latitude_deg == (
        pytest.approx(45.0628 + 100.0 / 111_143.0, abs=2e-6)
    )
    assert enu_to_geodetic_many(origin, np.zeros(0), np.zeros(0)) == []


def test_haversine_agrees_with_pymap3d_and_vectorised_form() -> None:
    rng = np.random.default_rng(5)
    east, north = rng.uniform(-60.0, 60.0, (2, 50))
    lat, lon, _ = pymap3d.enu2geodetic(
        east, north, 0.0, ORIGIN.latitude_deg, ORIGIN.longitude_deg, 0.0
    )
    many = haversine_many_m(lat, lon, ORIGIN.latitude_deg, ORIGIN.longitude_deg)
    for k in range(50):
        one = haversine_m(lat[k], lon[k], ORIGIN.latitude_deg, ORIGIN.longitude_deg)
        assert many[k] == pytest.approx(one, abs=1e-9)
        # pymap3d's ENU is a tangent plane: it matches the arc to well under a mm at 85 m
        assert one == pytest.approx(math.hypot(east[k], north[k]), abs=1e-3)


def test_fixed_sphere_is_the_textbook_formula() -> None:
    # 1° of latitude on a sphere of radius r is r·π/180.
    d = haversine_m(10.0, 0.0, 11.0, 0.0, radius_m=EARTH_RADIUS_M)
    assert d == pytest.approx(EARTH_RADIUS_M * math.pi / 180.0, rel=1e-12)


def _fix(
    status: NavSatStatus,
    sigma_m: float,
    *,
    cov_type: CovarianceType = CovarianceType.DIAGONAL_KNOWN,
) -> NavSatFix:
    point = enu_to_geodetic(ORIGIN, 3.0, -4.0)
    return NavSatFix(
        header=Header(0.0, "gps"),
        latitude_deg=point.latitude_deg,
        longitude_deg=point.longitude_deg,
        altitude_m=point.altitude_m,
        status=status,
        position_covariance=np.diag([sigma_m**2, (0.5 * sigma_m) ** 2, 1.0]),
        position_covariance_type=cov_type,
    )


def test_fix_quality_helpers() -> None:
    rtk = _fix(NavSatStatus.GBAS_FIX, 0.02)
    assert has_fix(rtk)
    assert horizontal_sigma_m(rtk) == pytest.approx(0.02)
    assert is_trustworthy(rtk, 0.05)
    assert not is_trustworthy(_fix(NavSatStatus.FIX, 1.5), 0.5)
    assert not is_trustworthy(_fix(NavSatStatus.NO_FIX, 0.02), 0.5)
    assert not is_trustworthy(None, 0.5)
    unknown = _fix(NavSatStatus.FIX, 0.02, cov_type=CovarianceType.UNKNOWN)
    assert horizontal_sigma_m(unknown) == math.inf
    assert not is_trustworthy(unknown, 100.0)
    east, north = fix_to_map(rtk, ORIGIN)
    assert (east, north) == pytest.approx((3.0, -4.0), abs=1e-6)
