"""WGS84 ↔ map (ENU) conversion through the world's geodetic origin, and haversine.

``map`` is an ENU frame whose (0, 0) is the world file's ``origin`` (DESIGN.md §2).
The conversions use pymap3d (exact ellipsoidal geodesy); :func:`haversine_m` is the
spherical great-circle distance of the thesis' ``GPSCheckerNodeAction``
(§3.3.3, eq. 3.5–3.8).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pymap3d

#: Mean Earth radius (m) used by the haversine formula (IUGG mean radius R1).
EARTH_RADIUS_M = 6_371_008.8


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
    radius_m: float = EARTH_RADIUS_M,
) -> float:
    """Great-circle distance (m), eq. 3.8.

    d = 2r·arcsin √((1 − cos Δφ + cos φ1 cos φ2 (1 − cos Δλ))/2).

    Written with sin² (the haversine) rather than 1 − cos, which is the same quantity
    and keeps millimetre resolution at metre distances in double precision.
    """
    phi1, phi2 = math.radians(lat1_deg), math.radians(lat2_deg)
    dphi = phi2 - phi1
    dlam = math.radians(lon2_deg - lon1_deg)
    hav = math.sin(dphi / 2.0) ** 2 + math.cos(phi1) * math.cos(phi2) * math.sin(dlam / 2.0) ** 2
    hav = min(1.0, max(0.0, hav))
    return 2.0 * radius_m * math.asin(math.sqrt(hav))


def haversine_many_m(
    lat1_deg: np.ndarray, lon1_deg: np.ndarray, lat2_deg: float, lon2_deg: float
) -> np.ndarray:
    """Vectorised :func:`haversine_m` from many points to one (m)."""
    phi1 = np.radians(lat1_deg)
    phi2 = math.radians(lat2_deg)
    dphi = phi2 - phi1
    dlam = np.radians(lon2_deg - np.asarray(lon1_deg))
    hav = np.sin(dphi / 2.0) ** 2 + np.cos(phi1) * math.cos(phi2) * np.sin(dlam / 2.0) ** 2
    return np.asarray(2.0 * EARTH_RADIUS_M * np.arcsin(np.sqrt(np.clip(hav, 0.0, 1.0))))
