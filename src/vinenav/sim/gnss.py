"""GNSS receiver: NavSatFix from the true position through the world origin (§3.3.3).

The fix is the true map position plus white noise of σ per axis (σ² + σ_canopy²
inside the vine block, where the canopy degrades reception), converted to WGS84
with pymap3d (``core.geodesy``). Status follows the noise level: σ ≤ 5 cm is an RTK
(GBAS) fix, σ ≤ 1 m SBAS, above that a plain fix (DESIGN.md §4).

Dense canopy also biases and interrupts the fix (DESIGN.md §4): inside the block a
constant multipath bias (σ ``canopy_bias_std_m`` per axis, drawn once per run) is
added, which the reported covariance does not show, and outages of
``canopy_outage_duration_s`` start after every 0.5–1.5 × ``canopy_outage_interval_s``
of time spent inside the block: the receiver then reports NO_FIX with a NaN
position. Leaving the block, the canopy σ and bias persist for
``canopy_recovery_s`` (RTK re-convergence). All are off by default and draw nothing
from the stream then.

pymap3d costs ~0.1 ms per scalar conversion, a third of the simulator's budget at
5 Hz. :class:`LocalGeodeticMap` fits, once per world, a bivariate cubic to exact
pymap3d conversions over the world's area; it is checked against off-grid exact
conversions at construction (to 1 µm, typically ~1 nm over 400 m) and falls back to
pymap3d outside the fitted box or if the check fails.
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


def no_fix_message(stamp_s: float) -> NavSatFix:
    """What a receiver without a position publishes: NO_FIX, NaN position (REP 145)."""
    return NavSatFix(
        header=Header(stamp_s, "gps"),
        latitude_deg=math.nan,
        longitude_deg=math.nan,
        altitude_m=math.nan,
        status=NavSatStatus.NO_FIX,
        position_covariance=np.zeros((3, 3)),
        position_covariance_type=CovarianceType.UNKNOWN,
    )


#: Tolerance (m) the fitted conversion must meet against pymap3d on its check points.
_FIT_TOLERANCE_M = 1e-6
_M_PER_DEG = 111_320.0


def _cubic_terms(u: float, v: float) -> tuple[float, ...]:
    return (1.0, u, v, u * u, u * v, v * v, u * u * u, u * u * v, u * v * v, v * v * v)


class LocalGeodeticMap:
    """Map (east, north) → WGS84 over a box, through a cubic fitted to pymap3d."""

    def __init__(
        self,
        origin: GeodeticPoint,
        bounds: tuple[float, float, float, float],
        *,
        margin_m: float = 50.0,
    ) -> None:
        self.origin = origin
        xmin, ymin, xmax, ymax = bounds
        self._cx = 0.5 * (xmin + xmax)
        self._cy = 0.5 * (ymin + ymax)
        self._hx = max(0.5 * (xmax - xmin) + margin_m, 1.0)
        self._hy = max(0.5 * (ymax - ymin) + margin_m, 1.0)
        grid = np.linspace(-1.0, 1.0, 9)
        uu, vv = (a.ravel() for a in np.meshgrid(grid, grid))
        self._coef = np.linalg.lstsq(self._design(uu, vv), self._exact(uu, vv), rcond=None)[0]
        self._rows = [tuple(float(x) for x in col) for col in self._coef.T]
        check = np.linspace(-0.95, 0.95, 6)
        cu, cv = (a.ravel() for a in np.meshgrid(check, check[::-1]))
        err = self._design(cu, cv) @ self._coef - self._exact(cu, cv)
        err_m = np.abs(err) * np.array([_M_PER_DEG, _M_PER_DEG, 1.0])
        self.max_error_m = float(err_m.max())
        self.fitted = self.max_error_m <= _FIT_TOLERANCE_M

    @staticmethod
    def _design(u: np.ndarray, v: np.ndarray) -> np.ndarray:
        return np.array([_cubic_terms(float(a), float(b)) for a, b in zip(u, v, strict=True)])

    def _exact(self, u: np.ndarray, v: np.ndarray) -> np.ndarray:
        o = self.origin
        out = []
        for a, b in zip(u, v, strict=True):
            p = enu_to_geodetic(o, self._cx + float(a) * self._hx, self._cy + float(b) * self._hy)
            out.append(
                (
                    p.latitude_deg - o.latitude_deg,
                    p.longitude_deg - o.longitude_deg,
                    p.altitude_m - o.altitude_m,
                )
            )
        return np.array(out)

    def to_geodetic(self, east_m: float, north_m: float) -> GeodeticPoint:
        """WGS84 position of map point (east_m, north_m) at the origin's altitude."""
        u = (east_m - self._cx) / self._hx
        v = (north_m - self._cy) / self._hy
        if not self.fitted or abs(u) > 1.0 or abs(v) > 1.0:
            return enu_to_geodetic(self.origin, east_m, north_m)
        terms = _cubic_terms(u, v)
        lat, lon, alt = (sum(c * t for c, t in zip(row, terms, strict=True)) for row in self._rows)
        o = self.origin
        return GeodeticPoint(o.latitude_deg + lat, o.longitude_deg + lon, o.altitude_m + alt)


class GnssModel:
    """Noisy fixes of the antenna (at base_link) position."""

    def __init__(
        self,
        config: GnssConfig,
        origin: GeodeticPoint,
        rng: np.random.Generator,
        *,
        bounds: tuple[float, float, float, float] | None = None,
    ) -> None:
        self.config = config
        self.origin = origin
        self._rng = rng
        self.geodetic = None if bounds is None else LocalGeodeticMap(origin, bounds)
        self.bias_m = (0.0, 0.0)
        if config.canopy_bias_std_m > 0.0:
            b = config.canopy_bias_std_m * rng.standard_normal(2)
            self.bias_m = (float(b[0]), float(b[1]))
        self._canopy_time_s = 0.0
        self._last_stamp_s: float | None = None
        self._outage_until_s = -math.inf
        self._last_canopy_s = -math.inf
        self._next_outage_s = self._outage_gap_s()
        #: (start_s, end_s) of every outage so far.
        self.outages: list[tuple[float, float]] = []

    def _outage_gap_s(self) -> float:
        interval = self.config.canopy_outage_interval_s
        if interval <= 0.0 or self.config.canopy_outage_duration_s <= 0.0:
            return math.inf
        return interval * float(self._rng.uniform(0.5, 1.5))

    def _in_outage(self, stamp_s: float, under_canopy: bool) -> bool:
        last, self._last_stamp_s = self._last_stamp_s, stamp_s
        if not under_canopy:
            return False
        if last is not None:
            self._canopy_time_s += stamp_s - last
        if stamp_s < self._outage_until_s:
            return True
        if self._canopy_time_s >= self._next_outage_s:
            self._outage_until_s = stamp_s + self.config.canopy_outage_duration_s
            self.outages.append((stamp_s, self._outage_until_s))
            self._next_outage_s = self._canopy_time_s + self._outage_gap_s()
            return True
        return False

    def measure(self, stamp_s: float, x_m: float, y_m: float, under_canopy: bool) -> NavSatFix:
        """One fix of the true map position (x_m, y_m)."""
        cfg = self.config
        std = cfg.noise_std_m
        if under_canopy:
            self._last_canopy_s = stamp_s
        degraded = stamp_s - self._last_canopy_s <= cfg.canopy_recovery_s
        if degraded:
            std = math.hypot(std, cfg.canopy_noise_std_m)
        n = self._rng.standard_normal(3)
        if self._in_outage(stamp_s, under_canopy):
            return no_fix_message(stamp_s)
        east, north = x_m + std * float(n[0]), y_m + std * float(n[1])
        if degraded:
            east, north = east + self.bias_m[0], north + self.bias_m[1]
        if self.geodetic is None:
            point = enu_to_geodetic(self.origin, east, north)
        else:
            point = self.geodetic.to_geodetic(east, north)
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
