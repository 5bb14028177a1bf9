"""GNSS receiver: NavSatFix from the true position through the world origin (§3.3.3).

The fix is the true map position plus white noise of σ per axis (σ² + σ_canopy²
inside the vine block, where the canopy degrades reception), converted to WGS84
with pymap3d (``core.geodesy``). Status follows the noise level: σ ≤ 5 cm is an RTK
(GBAS) fix, σ ≤ 1 m SBAS, above that a plain fix (DESIGN.md §4).
"""

from __future__ import annotations

import math

import numpy as np

from vinenav.core.geodesy import GeodeticPoint, enu_to_geodetic
from vinenav.core.messages import CovarianceType, Header, NavSatFix, NavSatStatus
from vinenav.sim.config import GnssConfig

#: σ (m) up to which a fix is reported as RTK (GBAS_FIX).
RTK_MAX_STD_M = 0.05
#: σ (m) up to which a fix is reported as SBAS_FIX.
SBAS_MAX_STD_M = 1.0


def fix_status(std_m: float) -> NavSatStatus:
    """The NavSatStatus a receiver with horizontal σ ``std_m`` reports."""
    if std_m <= RTK_MAX_STD_M:
        return NavSatStatus.GBAS_FIX
    if std_m <= SBAS_MAX_STD_M:
        return NavSatStatus.SBAS_FIX
    return NavSatStatus.FIX


class GnssModel:
    """Noisy fixes of the antenna (at base_link) position."""

    def __init__(self, config: GnssConfig, origin: GeodeticPoint, rng: np.random.Generator) -> None:
        self.config = config
        self.origin = origin
        self._rng = rng

    def measure(self, stamp_s: float, x_m: float, y_m: float, under_canopy: bool) -> NavSatFix:
        """One fix of the true map position (x_m, y_m)."""
        cfg = self.config
        std = cfg.noise_std_m
        if under_canopy:
            std = math.hypot(std, cfg.canopy_noise_std_m)
        n = self._rng.standard_normal(3)
        point = enu_to_geodetic(self.origin, x_m + std * float(n[0]), y_m + std * float(n[1]))
        cov = np.diag([std**2, std**2, cfg.altitude_noise_std_m**2])
        return NavSatFix(
            header=Header(stamp_s, "gps"),
            latitude_deg=point.latitude_deg,
            longitude_deg=point.longitude_deg,
            altitude_m=point.altitude_m + cfg.altitude_noise_std_m * float(n[2]),
            status=fix_status(std),
            position_covariance=cov,
            position_covariance_type=CovarianceType.DIAGONAL_KNOWN,
        )
