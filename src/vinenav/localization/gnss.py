"""GNSS fixes: quality, map ENU coordinates, and the haversine distance (§3.3.3).

``map`` is ENU with (0, 0) at the world's geodetic origin (DESIGN.md §2); a fix maps
into it through pymap3d (:func:`vinenav.core.geodesy.geodetic_to_enu`). The
``GPSCheckerNodeAction`` distance is the haversine formula (eq. 3.5–3.8), re-exported
here from :mod:`vinenav.core.geodesy`.

Fix quality: a fix is usable when its status is not NO_FIX and its latitude and
longitude are finite; its horizontal σ is the square root of the larger eigenvalue
of the ENU east/north covariance block (the worst direction), infinite when the
covariance is unknown.
"""

from __future__ import annotations

import math

import numpy as np

from vinenav.core.geodesy import GeodeticPoint, geodetic_to_enu, haversine_m
from vinenav.core.messages import CovarianceType, NavSatFix, NavSatStatus

__all__ = [
    "fix_distance_m",
    "fix_to_map",
    "has_fix",
    "haversine_m",
    "horizontal_covariance_m2",
    "horizontal_sigma_m",
    "is_trustworthy",
]


def has_fix(fix: NavSatFix) -> bool:
    """True when the fix has a position: status ≥ FIX and finite latitude/longitude."""
    return (
        fix.status != NavSatStatus.NO_FIX
        and math.isfinite(fix.latitude_deg)
        and math.isfinite(fix.longitude_deg)
    )


def horizontal_covariance_m2(fix: NavSatFix) -> np.ndarray | None:
    """East/north 2×2 covariance (m²), or None when the fix reports none."""
    if fix.position_covariance_type == CovarianceType.UNKNOWN:
        return None
    rows: list[list[float]] = np.asarray(fix.position_covariance, dtype=np.float64)[:2, :2].tolist()
    (a, b), (c, d) = rows
    finite = math.isfinite(a) and math.isfinite(b) and math.isfinite(c) and math.isfinite(d)
    if not finite or a <= 0.0 or d <= 0.0:
        return None
    # 0.5 (cov + covᵀ), element by element in Python floats (the same IEEE operations).
    return np.array([[0.5 * (a + a), 0.5 * (b + c)], [0.5 * (c + b), 0.5 * (d + d)]])


def horizontal_sigma_m(fix: NavSatFix) -> float:
    """σ (m) along the fix's worst horizontal direction; inf without a covariance."""
    cov = horizontal_covariance_m2(fix)
    if cov is None:
        return math.inf
    a, b, c = float(cov[0, 0]), float(cov[0, 1]), float(cov[1, 1])
    major = 0.5 * (a + c) + math.hypot(0.5 * (a - c), b)
    return math.sqrt(major)


def is_trustworthy(fix: NavSatFix | None, max_sigma_m: float) -> bool:
    """True when a fix exists, has a position, and its horizontal σ is ≤ ``max_sigma_m``."""
    return fix is not None and has_fix(fix) and horizontal_sigma_m(fix) <= max_sigma_m


def fix_to_map(fix: NavSatFix, origin: GeodeticPoint) -> tuple[float, float]:
    """The fix's (east_m, north_m) in ``map``."""
    point = GeodeticPoint(fix.latitude_deg, fix.longitude_deg, fix.altitude_m)
    return geodetic_to_enu(origin, point)


def fix_distance_m(fix: NavSatFix, target: GeodeticPoint) -> float:
    """Haversine distance (m, eq. 3.8) from the fix to ``target``."""
    return haversine_m(
        fix.latitude_deg, fix.longitude_deg, target.latitude_deg, target.longitude_deg
    )
