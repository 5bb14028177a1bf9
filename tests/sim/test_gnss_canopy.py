"""GNSS under canopy: the seeded multipath bias and the NO_FIX outages (DESIGN.md §4)."""

from __future__ import annotations

import math

import numpy as np

from vinenav.core.geodesy import GeodeticPoint, geodetic_to_enu
from vinenav.core.messages import NavSatFix, NavSatStatus
from vinenav.sim.config import GnssConfig
from vinenav.sim.gnss import GnssModel

ORIGIN = GeodeticPoint(45.0, 7.66, 240.0)


def _fixes(cfg: GnssConfig, seed: int, under: list[bool], rate_hz: float = 5.0) -> list[NavSatFix]:
    model = GnssModel(cfg, ORIGIN, np.random.default_rng(seed))
    return [model.measure(i / rate_hz, 3.0, 1.0, u) for i, u in enumerate(under)]


def test_defaults_draw_nothing_extra() -> None:
    plain = _fixes(GnssConfig(noise_std_m=0.3), 4, [True] * 50)
    off = _fixes(
        GnssConfig(noise_std_m=0.3, canopy_bias_std_m=0.0, canopy_outage_interval_s=0.0),
        4,
        [True] * 50,
    )
    assert [f.latitude_deg for f in plain] == [f.latitude_deg for f in off]
    assert all(f.status != NavSatStatus.NO_FIX for f in plain)


def test_bias_only_under_canopy_and_seeded() -> None:
    cfg = GnssConfig(noise_std_m=0.01, canopy_bias_std_m=1.0)
    a = GnssModel(cfg, ORIGIN, np.random.default_rng(7))
    b = GnssModel(cfg, ORIGIN, np.random.default_rng(7))
    c = GnssModel(cfg, ORIGIN, np.random.default_rng(8))
    assert a.bias_m == b.bias_m
    assert a.bias_m != c.bias_m
    assert math.hypot(*a.bias_m) > 0.01
    inside = geodetic_to_enu(ORIGIN, _point(a.measure(0.0, 3.0, 1.0, True)))
    outside = geodetic_to_enu(ORIGIN, _point(a.measure(0.2, 3.0, 1.0, False)))
    assert math.hypot(inside[0] - 3.0 - a.bias_m[0], inside[1] - 1.0 - a.bias_m[1]) < 0.05
    assert math.hypot(outside[0] - 3.0, outside[1] - 1.0) < 0.05


def _point(fix: NavSatFix) -> GeodeticPoint:
    return GeodeticPoint(fix.latitude_deg, fix.longitude_deg, fix.altitude_m)


def test_outages_recur_with_canopy_time_and_last_their_duration() -> None:
    cfg = GnssConfig(canopy_outage_interval_s=10.0, canopy_outage_duration_s=3.0)
    # 60 s under canopy, 20 s outside, 60 s under canopy again, at 5 Hz.
    under = [True] * 300 + [False] * 100 + [True] * 300
    fixes = _fixes(cfg, 3, under)
    lost = np.array([f.status == NavSatStatus.NO_FIX for f in fixes])
    assert not lost[300:400].any()  # never outside the block
    starts = np.flatnonzero(lost[1:] & ~lost[:-1]) + 1
    assert 6 <= len(starts) <= 16  # every 5–15 s of canopy time over 120 s
    gaps = np.diff(starts[starts < 300]) / 5.0
    assert np.all((gaps >= 5.0 - 0.2) & (gaps <= 15.0 + 0.2))
    runs = [int(np.argmin(lost[s:])) for s in starts[:-1]]
    assert all(abs(r / 5.0 - 3.0) <= 0.2 for r in runs)
    assert all(math.isnan(f.latitude_deg) for f, x in zip(fixes, lost, strict=True) if x)
    again = _fixes(cfg, 3, under)
    assert [f.status for f in again] == [f.status for f in fixes]


def test_degradation_persists_for_the_recovery_time_after_the_block() -> None:
    cfg = GnssConfig(noise_std_m=0.01, canopy_noise_std_m=1.0, canopy_recovery_s=2.0)
    # 5 s inside, then 5 s outside, at 5 Hz: degraded (σ > 1 m → FIX) for 2 s more.
    fixes = _fixes(cfg, 1, [True] * 25 + [False] * 25)
    status = [f.status for f in fixes]
    assert status[:35] == [NavSatStatus.FIX] * 35
    assert status[36:] == [NavSatStatus.GBAS_FIX] * 14
