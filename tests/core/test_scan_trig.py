"""A scan's beam trigonometry: the cos and sin of its angles, computed once per geometry."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vinenav.core.messages import Header, LaserScan


def _scan(n: int, angle_min_rad: float = -math.radians(135.0), step_deg: float = 0.25) -> LaserScan:
    inc = math.radians(step_deg)
    return LaserScan(
        Header(0.0, "laser"),
        angle_min_rad,
        angle_min_rad + inc * (n - 1),
        inc,
        0.0,
        0.1,
        0.02,
        30.0,
        np.ones(n),
    )


def test_beam_trig_is_the_cos_and_sin_of_the_beam_angles() -> None:
    scan = _scan(1081)
    cos_a, sin_a = scan.beam_trig()
    # The first beam at −135°, the middle one straight ahead, the last at +135°.
    assert cos_a[0] == pytest.approx(-math.sqrt(0.5))
    assert sin_a[0] == pytest.approx(-math.sqrt(0.5))
    assert (cos_a[540], sin_a[540]) == pytest.approx((1.0, 0.0), abs=1e-12)
    assert sin_a[-1] == pytest.approx(math.sqrt(0.5))
    assert np.array_equal(cos_a, np.cos(scan.angles_rad()))
    assert np.array_equal(sin_a, np.sin(scan.angles_rad()))


def test_scans_of_one_geometry_share_read_only_values() -> None:
    first, second = _scan(361), _scan(361)
    assert first.beam_trig()[0] is second.beam_trig()[0]
    with pytest.raises(ValueError, match="read-only"):
        first.beam_trig()[0][0] = 2.0
    other = _scan(361, angle_min_rad=0.0)
    assert other.beam_trig()[0][0] == 1.0  # another geometry, its own values
    assert len(_scan(11).beam_trig()[1]) == 11
