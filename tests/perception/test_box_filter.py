"""LaserScanBoxFilter semantics (ROS laser_filters) and the four-box chain of Fig. 3.2b."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tests.perception.synthetic import point_scan, wall_scan
from vinenav.core.geometry import Pose2D
from vinenav.core.messages import Header, LaserScan
from vinenav.io.config import ConfigError, parse_config
from vinenav.perception import (
    BoxFilterConfig,
    BoxFrameError,
    PerceptionConfig,
    box_filter,
    box_filter_chain,
    scan_to_points,
)

BOX = BoxFilterConfig(min_x=1.0, max_x=2.0, min_y=-0.5, max_y=0.5)


@pytest.mark.parametrize(
    ("point", "invert", "removed"),
    [
        ((1.5, 0.0), False, True),  # inside: removed
        ((3.0, 0.0), False, False),  # outside: kept
        ((2.0, 0.0), False, False),  # on the boundary: not strictly inside, kept
        ((1.5, 0.0), True, False),  # invert: inside kept
        ((3.0, 0.0), True, True),  # invert: outside removed
    ],
)
def test_single_box_semantics(point: tuple[float, float], invert: bool, removed: bool) -> None:
    pts = np.array([point, (0.0, 5.0)])  # a far reference point to the left, outside
    scan = point_scan(pts)
    box = BOX.model_copy(update={"invert": invert})
    out = box_filter(scan, Pose2D(), box)
    hit = np.isclose(scan.ranges, math.hypot(*point))
    assert np.isnan(out.ranges[hit]).all() == removed
    assert np.isfinite(out.ranges[hit]).all() == (not removed)


def test_invalid_beams_untouched_and_input_not_mutated() -> None:
    scan = point_scan(np.array([(1.5, 0.0), (1.5, 0.2)]))
    before = scan.ranges.copy()
    out = box_filter(scan, Pose2D(), BOX.model_copy(update={"invert": True}))
    np.testing.assert_array_equal(scan.ranges, before)
    inf_beams = np.isinf(before)
    assert np.isinf(out.ranges[inf_beams]).all()  # no return is never turned into NaN


def test_box_frame_transform_is_applied() -> None:
    # A point at x = 1.5 m in the laser frame; the laser sits 1 m ahead of base_link.
    scan = point_scan(np.array([(1.5, 0.0), (0.0, 5.0)]))
    out = box_filter(scan, Pose2D(1.0, 0.0, 0.0), BOX)  # in base_link it is at x = 2.5
    assert np.count_nonzero(np.isnan(out.ranges)) == 0
    out = box_filter(scan, Pose2D(-0.5, 0.0, 0.0), BOX)  # at x = 1.0: on the boundary
    assert np.count_nonzero(np.isnan(out.ranges)) == 0
    out = box_filter(scan, Pose2D(-0.4, 0.0, 0.0), BOX)  # at x = 1.1: inside
    assert np.count_nonzero(np.isnan(out.ranges)) == 1


def test_default_chain_keeps_the_current_row_only() -> None:
    """Centred and 1 m off-centre in a 2.8 m row: both walls kept, adjacent rows dropped."""
    rng = np.random.default_rng(3)
    walls = [-7.0, -4.2, -1.4, 1.4, 4.2, 7.0]
    cfg = PerceptionConfig()
    for y_robot in (0.0, 1.0, -1.0):
        pose = Pose2D(8.0, y_robot, 0.0)
        scan = wall_scan(pose, walls, fill=0.5, rng=rng)
        out = box_filter_chain(scan, Pose2D(), cfg.boxes)
        pts = scan_to_points(out, pose)
        near = np.abs(np.abs(pts[:, 1]) - 1.4) < 0.1
        assert near.all(), "only the two walls of the current row survive"
        assert (pts[:, 1] > 0).sum() > 30
        assert (pts[:, 1] < 0).sum() > 30
        rel_x = pts[:, 0] - pose.x_m
        assert rel_x.min() > -2.0
        assert rel_x.max() < 6.0
        raw = scan_to_points(scan, pose)
        assert (np.abs(raw[:, 1]) > 4.0).any(), "the raw scan does see the adjacent rows"


def test_chain_rejects_mixed_frames_and_bad_config() -> None:
    scan = point_scan(np.array([(1.5, 0.0), (0.0, 5.0)]))
    boxes = (BOX, BOX.model_copy(update={"box_frame": "laser"}))
    with pytest.raises(BoxFrameError):
        box_filter_chain(scan, Pose2D(), boxes)
    with pytest.raises(ConfigError, match="min_x"):
        parse_config(BoxFilterConfig, {"min_x": 2.0, "max_x": 1.0})
    with pytest.raises(ConfigError, match="box_frame"):
        parse_config(
            PerceptionConfig, {"boxes": [{"box_frame": "laser"}, {"box_frame": "base_link"}]}
        )


def _reference_chain(scan: LaserScan, T: Pose2D, boxes: tuple[BoxFilterConfig, ...]) -> np.ndarray:
    """Beam-by-beam transcription of laser_filters' LaserScanBoxFilter, chained."""
    ranges = scan.ranges.copy()
    for box in boxes:
        out = ranges.copy()
        for i, r in enumerate(ranges):
            if not (np.isfinite(r) and scan.range_min_m <= r < scan.range_max_m):
                continue  # not projected by laser_geometry
            a = scan.angle_min_rad + i * scan.angle_increment_rad
            x, y = T.transform_point(r * math.cos(a), r * math.sin(a))
            inside = box.min_x < x < box.max_x and box.min_y < y < box.max_y
            inside = inside and box.min_z < 0.0 < box.max_z
            if inside != box.invert:
                out[i] = np.nan
        ranges = out
    return ranges


@settings(max_examples=40, deadline=None)
@given(
    st.lists(st.floats(0.0, 12.0) | st.just(math.inf), min_size=5, max_size=60),
    st.lists(
        st.tuples(
            st.floats(-5, 5), st.floats(0.1, 6), st.floats(-5, 5), st.floats(0.1, 6), st.booleans()
        ),
        min_size=1,
        max_size=4,
    ),
    st.floats(-1.0, 1.0),
    st.floats(-math.pi, math.pi),
)
def test_chain_matches_a_beam_by_beam_transcription(
    ranges: list[float],
    boxes: list[tuple[float, float, float, float, bool]],
    tx: float,
    yaw: float,
) -> None:
    scan = LaserScan(
        header=Header(0.0, "laser"),
        angle_min_rad=-2.0,
        angle_max_rad=-2.0 + 0.07 * (len(ranges) - 1),
        angle_increment_rad=0.07,
        time_increment_s=0.0,
        scan_time_s=0.1,
        range_min_m=0.05,
        range_max_m=10.0,
        ranges=np.array(ranges),
    )
    cfgs = tuple(
        BoxFilterConfig(min_x=x0, max_x=x0 + w, min_y=y0, max_y=y0 + h, invert=inv)
        for x0, w, y0, h, inv in boxes
    )
    T = Pose2D(tx, 0.3, yaw)
    got = box_filter_chain(scan, T, cfgs).ranges
    np.testing.assert_array_equal(np.isnan(got), np.isnan(_reference_chain(scan, T, cfgs)))
    kept = ~np.isnan(got)
    np.testing.assert_array_equal(got[kept], scan.ranges[kept])
