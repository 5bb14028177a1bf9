"""End-of-row detection (§3.4.4): slope deviation and closeness to the averaged x_max."""

from __future__ import annotations

import math

import pytest

from vinenav.core.messages import Header, RowLine, RowLines
from vinenav.perception import (
    EndOfRowCause,
    EndOfRowConfig,
    EndOfRowDetector,
    PerceptionError,
)
from vinenav.perception.end_of_row import slope_deviates

AVG = RowLines(Header(0.0, "local"), RowLine(0.0, 1.2, 2.0, 18.0), RowLine(0.0, -1.2, 2.0, 18.0))
FULL = (10, 10)


def _raw(left_deg: float | None, right_deg: float | None, t: float = 0.0) -> RowLines:
    def line(deg: float | None, q: float) -> RowLine | None:
        return None if deg is None else RowLine(math.tan(math.radians(deg)), q, 2.0, 18.0)

    return RowLines(Header(t, "local"), line(left_deg, 1.2), line(right_deg, -1.2))


def test_slope_deviation_must_persist_on_both_walls() -> None:
    det = EndOfRowDetector(EndOfRowConfig(deviation_scans=3))
    # scan: 1     2     3     4     5     6     7
    # bad:  both  both  ok    both  both  both
    # out:  F     F     F     F     F     T (3rd in a row)
    seq = [(40, -40), (40, None), (0, 0), (None, None), (-30, 30), (25, 25)]
    out = [det.update(_raw(a, b, t=i), AVG, FULL, 5.0) for i, (a, b) in enumerate(seq)]
    assert out == [False, False, False, False, False, True]
    assert det.event is not None
    assert det.event.cause is EndOfRowCause.SLOPE_DEVIATION
    assert det.event.stamp_s == 5.0
    assert det.update(_raw(0, 0), AVG, FULL, 5.0), "stays detected until reset"
    det.reset()
    assert not det.detected


def test_one_deviating_wall_is_enough_when_configured() -> None:
    strict = EndOfRowDetector(EndOfRowConfig(deviation_scans=2))
    loose = EndOfRowDetector(EndOfRowConfig(deviation_scans=2, min_deviating_walls=1))
    for _ in range(3):
        strict.update(_raw(40, 0), AVG, FULL, 5.0)
        loose.update(_raw(40, 0), AVG, FULL, 5.0)
    assert not strict.detected
    assert loose.detected


def test_small_slope_changes_are_not_deviations() -> None:
    det = EndOfRowDetector()
    threshold_deg = math.degrees(det.config.slope_deviation_rad)
    for _ in range(20):
        assert not det.update(_raw(threshold_deg - 1, -(threshold_deg - 1)), AVG, FULL, 5.0)


@pytest.mark.parametrize(
    ("direction", "robot_x", "expected"),
    [(1, 17.3, False), (1, 17.5, True), (-1, 2.7, False), (-1, 2.5, True)],
)
def test_near_x_end_follows_the_travel_direction(
    direction: int, robot_x: float, expected: bool
) -> None:
    det = EndOfRowDetector(EndOfRowConfig(x_end_threshold_m=0.5))
    det.reset(direction)
    assert det.update(_raw(0, 0), AVG, FULL, robot_x) is expected
    if expected:
        assert det.event is not None
        assert det.event.cause is EndOfRowCause.NEAR_X_END


def test_not_armed_before_enough_samples_and_bad_direction() -> None:
    det = EndOfRowDetector(EndOfRowConfig(min_samples=5))
    for _ in range(10):
        assert not det.update(_raw(None, None), AVG, (4, 10), 17.9)
    with pytest.raises(PerceptionError):
        det.reset(0)


@pytest.mark.parametrize(
    ("new_deg", "avg_deg", "deviates"), [(89.0, -89.0, False), (10.0, -30.0, True)]
)
def test_slope_deviation_compares_undirected_headings(
    new_deg: float, avg_deg: float, deviates: bool
) -> None:
    # Lines at ±89° are 2° apart, not 178°: a steep wall flickering across the
    # vertical is no end of row.
    new = RowLine(math.tan(math.radians(new_deg)), 0.0, 0.0, 1.0)
    avg = RowLine(math.tan(math.radians(avg_deg)), 0.0, 0.0, 1.0)
    assert slope_deviates(new, avg, math.radians(20.0)) is deviates
