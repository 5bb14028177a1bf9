"""WGS84 ↔ map (ENU) conversion through the world's geodetic origin, and haversine.

``map`` is an ENU frame whose (0, 0) is the world file's ``origin`` (DESIGN.md §2).
The conversions use pymap3d (exact ellipsoidal geodesy); :func:`haversine_m` is the
great-circle distance of the thesis' ``GPSCheckerNodeAction`` (§3.3.3, eq. 3.5–3.8).

The sphere of eq. 3.8 has, by default, the WGS84 radius of curvature along the
segment (Euler: 1/R = cos²α/M + sin²α/N at the mid latitude, α the azimuth), not the
mean Earth radius: with the mean radius the formula is off by up to 0.3 % (28 cm per
100 m east–west at 45° N), with the local radius by < 1 mm per 100 m against the
ellipsoidal geodesic. Pass ``radius_m`` for the textbook fixed sphere.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pymap3d

#: Mean Earth radius (m), IUGG R1: the textbook sphere for ``haversine_m(radius_m=...)``.
EARTH_RADIUS_M = 6_371_008.8
#: WGS84 semi-major axis (m) and first eccentricity squared.
WGS84_A_M = 6_378_137.0
WGS84_E2 = (1.0 / 298.257223563) * (2.0 - 1.0 / 298.257223563)


def radius_of_curvature_m(latitude_deg: float, azimuth_rad: float) -> float:
    """WGS84 radius of curvature (m) at ``latitude_deg`` along ``azimuth_rad`` (Euler)."""
    s = math.sin(math.radians(latitude_deg))
    w = 1.0 - WGS84_E2 * s * s
    meridian = WGS84_A_M * (1.0 - WGS84_E2) / w**1.5
    normal = WGS84_A_M / math.sqrt(w)
    c_az, s_az = math.cos(azimuth_rad), math.sin(azimuth_rad)
    return float(1.0 / (c_az * c_az / meridian + s_az * s_az / normal))


def _segment_radius_m(phi1: float, phi2: float, dlam: float) -> float:
    """Euler radius along the segment, at its mid latitude (radians in)."""
    phi_m = 0.5 * (phi1 + phi2)
    s = math.sin(phi_m)
    w = 1.0 - WGS84_E2 * s * s
    meridian = WGS84_A_M * (1.0 - WGS84_E2) / w**1.5
    normal = WGS84_A_M / math.sqrt(w)
    azimuth = math.atan2(normal * math.cos(phi_m) * dlam, meridian * (phi2 - phi1))
    return radius_of_curvature_m(math.degrees(phi_m), azimuth)


@dataclass(frozen=True, slots=True)
class GeodeticPoint:
    """A WGS84 position: latitude and longitude (deg), ellipsoidal altitude (m)."""

    latitude_deg: float
    longitude_deg: float
    altitude_m: float = 0.0


def enu_to_geodetic(origin: GeodeticPoint, east_m: float, north_m: float) -> GeodeticPoint:
    """The WGS84 position of map point (east_m, north_m) at the origin's altitude."""
    lat, lon, alt = pymap3d.enu2geodetic(
        east_m, north_m, 0.0, origin.latitude_deg, origin.longitude_deg, origin.altitude_m
    )
    return GeodeticPoint(float(lat), float(lon), float(alt))


def enu_to_geodetic_many(
    origin: GeodeticPoint, east_m: np.ndarray, north_m: np.ndarray
) -> list[GeodeticPoint]:
    """:func:`enu_to_geodetic` of many map points at once (the same numbers, in one
    vectorised pymap3d call instead of one per point)."""
    east = np.asarray(east_m, dtype=np.float64)
    lat, lon, alt = pymap3d.enu2geodetic(
        east,
        np.asarray(north_m, dtype=np.float64),
        np.zeros_like(east),
        origin.latitude_deg,
        origin.longitude_deg,
        origin.altitude_m,
    )
    return [
        GeodeticPoint(float(a), float(b), float(c))
        for a, b, c in zip(np.atleast_1d(lat), np.atleast_1d(lon), np.atleast_1d(alt), strict=True)
    ]


def step_geodetic(point: GeodeticPoint, east_m: float, north_m: float) -> GeodeticPoint:
    """The WGS84 position ``east_m``, ``north_m`` from ``point``, for steps of metres.

    Δφ = north / M and Δλ = east / (N·cos φ), with M and N the ellipsoid's meridian and
    prime-vertical radii of curvature at ``point``: a first-order step, within 2 mm of
    the geodesic of that length and azimuth up to 100 m at latitudes up to 60°
    (:func:`enu_to_geodetic`'s tangent-plane point is 4 mm off it; tests/localization/
    test_gnss.py), and about 80× cheaper than it (pymap3d goes through ECEF and
    iterates back), which matters for the fix guards that predict a position on
    every tick.
    """
    phi = math.radians(point.latitude_deg)
    s = math.sin(phi)
    w = 1.0 - WGS84_E2 * s * s
    meridian = WGS84_A_M * (1.0 - WGS84_E2) / w**1.5
    normal = WGS84_A_M / math.sqrt(w)
    return GeodeticPoint(
        point.latitude_deg + math.degrees(north_m / meridian),
        point.longitude_deg + math.degrees(east_m / (normal * math.cos(phi))),
        point.altitude_m,
    )


def geodetic_to_enu(origin: GeodeticPoint, point: GeodeticPoint) -> tuple[float, float]:
    """The map (east_m, north_m) of a WGS84 position."""
    e, n, _u = pymap3d.geodetic2enu(
        point.latitude_deg,
        point.longitude_deg,
        point.altitude_m,
        origin.latitude_deg,
        origin.longitude_deg,
        origin.altitude_m,
    )
    return float(e), float(n)


def haversine_m(
    lat1_deg: float,
    lon1_deg: float,
    lat2_deg: float,
    lon2_deg: float,
    *,
    radius_m: float | None = None,
) -> float:
    """Great-circle distance (m), eq. 3.8.

    d = 2r·arcsin √((1 − cos Δφ + cos φ1 cos φ2 (1 − cos Δλ))/2).

    Written with sin² (the haversine) rather than 1 − cos, which is the same quantity
    and keeps millimetre resolution at metre distances in double precision. r is the
    WGS84 radius of curvature along the segment unless ``radius_m`` is given.
    """
    phi1, phi2 = math.radians(lat1_deg), math.radians(lat2_deg)
    dphi = phi2 - phi1
    dlam = math.radians(lon2_deg - lon1_deg)
    hav = math.sin(dphi / 2.0) ** 2 + math.cos(phi1) * math.cos(phi2) * math.sin(dlam / 2.0) ** 2
    hav = min(1.0, max(0.0, hav))
    r = _segment_radius_m(phi1, phi2, dlam) if radius_m is None else radius_m
    return 2.0 * r * math.asin(math.sqrt(hav))


def haversine_many_m(
    lat1_deg: np.ndarray, lon1_deg: np.ndarray, lat2_deg: float, lon2_deg: float
) -> np.ndarray:
    """Vectorised :func:`haversine_m` from many points to one (m)."""
    phi1 = np.radians(lat1_deg)
    phi2 = math.radians(lat2_deg)
    dphi = phi2 - phi1
    dlam = np.radians(lon2_deg - np.asarray(lon1_deg))
    hav = np.sin(dphi / 2.0) ** 2 + np.cos(phi1) * math.cos(phi2) * np.sin(dlam / 2.0) ** 2
    phi_m = 0.5 * (phi1 + phi2)
    w = 1.0 - WGS84_E2 * np.sin(phi_m) ** 2
    meridian = WGS84_A_M * (1.0 - WGS84_E2) / w**1.5
    normal = WGS84_A_M / np.sqrt(w)
    azimuth = np.arctan2(normal * np.cos(phi_m) * dlam, meridian * dphi)
    radius = 1.0 / (np.cos(azimuth) ** 2 / meridian + np.sin(azimuth) ** 2 / normal)
    return np.asarray(2.0 * radius * np.arcsin(np.sqrt(np.clip(hav, 0.0, 1.0))))
