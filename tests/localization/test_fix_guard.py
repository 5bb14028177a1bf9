"""FixGuard: a fix is used only where the robot's own motion puts it (docs/faults.md)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vinenav.core.geodesy import GeodeticPoint, enu_to_geodetic, geodetic_to_enu
from vinenav.core.geometry import Pose2D
from vinenav.core.messages import CovarianceType, Header, NavSatFix, NavSatStatus
from vinenav.localization.fix_guard import FixGuard

ORIGIN = GeodeticPoint(45.0, 7.66, 240.0)


def _fix(t: float, east: float, north: float, sigma: float = 0.02) -> NavSatFix:
    p = enu_to_geodetic(ORIGIN, east, north)
    return NavSatFix(
        Header(t, "gps"),
        p.latitude_deg,
        p.longitude_deg,
        240.0,
        status=NavSatStatus.GBAS_FIX,
        position_covariance=np.diag([sigma**2, sigma**2, 0.01]),
        position_covariance_type=CovarianceType.DIAGONAL_KNOWN,
    )


def _no_fix(t: float) -> NavSatFix:
    return NavSatFix(
        Header(t, "gps"),
        math.nan,
        math.nan,
        math.nan,
        status=NavSatStatus.NO_FIX,
        position_covariance=np.zeros((3, 3)),
        position_covariance_type=CovarianceType.UNKNOWN,
    )


def _enu(p: GeodeticPoint | None) -> tuple[float, float]:
    assert p is not None
    return geodetic_to_enu(ORIGIN, p)


@pytest.mark.parametrize("yaw", [0.0, 1.2])
def test_a_jump_is_replaced_by_dead_reckoning_and_an_outage_bridged(yaw: float) -> None:
    # The robot drives east at 0.5 m/s; its dead-reckoning frame is turned by ``yaw``
    # from ENU (odom started facing another way), so its poses are rotated by −yaw.
    guard = FixGuard()
    c, s = math.cos(-yaw), math.sin(-yaw)
    for k in range(40):
        t = 0.2 * k
        east = 0.1 * k
        pose = Pose2D(c * east, s * east, -yaw)
        if k < 10:
            fix = _fix(t, east, 0.0)
        elif k < 20:
            fix = _fix(t, east + 2.0, 0.0)  # multipath: 2 m, an RTK covariance
        elif k < 30:
            fix = _no_fix(t)
        else:
            fix = _fix(t, east, 0.0)
        got = _enu(guard.position(fix, pose, yaw))
        assert got == pytest.approx((east, 0.0), abs=1e-3), k
        assert guard.trusted is (k < 10 or k >= 30)
    assert guard.rejected == 10


def test_without_dead_reckoning_every_fix_is_used_and_a_noisy_one_by_its_sigma() -> None:
    guard = FixGuard()
    assert _enu(guard.position(_fix(0.0, 1.0, 2.0), None)) == pytest.approx((1.0, 2.0), abs=1e-3)
    assert guard.position(_no_fix(0.2), None) is None
    # σ 1 m (SBAS under canopy): a 2 m scatter is inside its 3σ gate
    guard = FixGuard()
    guard.position(_fix(0.0, 0.0, 0.0, sigma=1.0), Pose2D())
    assert _enu(guard.position(_fix(0.2, 2.0, 0.0, sigma=1.0), Pose2D())) == pytest.approx(
        (2.0, 0.0), abs=1e-3
    )
    assert guard.trusted
