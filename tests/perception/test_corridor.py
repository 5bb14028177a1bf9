"""The sensed corridor: the median of the last widths seen (perception/corridor.py)."""

from __future__ import annotations

import pytest

from vinenav.perception.corridor import CORRIDOR_SAMPLES, SensedCorridor


def test_the_median_is_the_middle_width_or_the_mean_of_the_middle_two() -> None:
    corridor = SensedCorridor()
    assert corridor.median_m is None
    for width in (2.0, 3.0, 2.5):
        corridor.add(width)
    assert corridor.median_m == 2.5
    corridor.add(2.7)  # 2.0 2.5 2.7 3.0
    assert corridor.median_m == pytest.approx(2.6, abs=1e-12)


def test_only_the_last_widths_count() -> None:
    corridor = SensedCorridor()
    for _ in range(CORRIDOR_SAMPLES):
        corridor.add(1.9)  # a narrow block first
    for _ in range(CORRIDOR_SAMPLES // 2 + 1):
        corridor.add(3.1)  # then a wide one: a majority of the window after half of it
    assert corridor.median_m == 3.1
    for _ in range(CORRIDOR_SAMPLES):
        corridor.add(2.4)
    assert corridor.median_m == 2.4  # the first two blocks have left the window
