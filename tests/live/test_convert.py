"""vinenav messages as Foxglove schemas: geometry and units, checked by hand."""

from __future__ import annotations

import base64
import math

import numpy as np
import pytest

from tests.live.client import decoded
from vinenav.core.geometry import Pose2D
from vinenav.core.messages import (
    Header,
    LaserScan,
    NavSatFix,
    NavSatStatus,
    PointCloud2,
    RowLine,
    RowLines,
    TransformStamped,
)
from vinenav.live import convert


def test_scan_end_angle_is_the_last_beams_angle() -> None:
    n = 1081
    inc = math.radians(0.25)
    scan = LaserScan(
        Header(1.5, "laser"),
        -3 * math.pi / 4,
        3 * math.pi / 4,
        inc,
        0.0,
        0.1,
        0.02,
        30.0,
        np.full(n, 2.0),
    )
    fg = decoded(convert.laser_scan(scan))
    assert fg["start_angle"] == pytest.approx(-3 * math.pi / 4)
    assert fg["end_angle"] == pytest.approx(-3 * math.pi / 4 + 1080 * inc)
    assert fg["end_angle"] == pytest.approx(3 * math.pi / 4)
    assert fg["ranges"] == [2.0] * n
    assert fg["frame_id"] == "laser"


def test_timestamps_are_exact_to_the_nanosecond() -> None:
    stamp = convert.timestamp(12.345678901)
    assert (stamp.sec, stamp.nsec) == (12, 345678901)
    stamp = convert.timestamp(0.1 + 0.2)  # 0.30000000000000004 s: the nearest ns
    assert (stamp.sec, stamp.nsec) == (0, 300_000_000)


@pytest.mark.parametrize(
    ("yaw", "z", "w"),
    [(0.0, 0.0, 1.0), (math.pi, 1.0, 0.0), (math.pi / 2, math.sqrt(0.5), math.sqrt(0.5))],
)
def test_quaternion_of_yaw(yaw: float, z: float, w: float) -> None:
    q = decoded(convert.quaternion(yaw))
    assert "x" not in q
    assert "y" not in q
    assert q.get("z", 0.0) == pytest.approx(z)
    assert q.get("w", 0.0) == pytest.approx(w, abs=1e-12)


def test_transform_parent_is_the_header_frame() -> None:
    msg = TransformStamped(Header(2.0, "odom"), "base_link", Pose2D(1, 2, 0))
    fg = decoded(convert.frame_transform(msg))
    assert (fg["parent_frame_id"], fg["child_frame_id"]) == ("odom", "base_link")
    assert fg["translation"] == {"x": 1.0, "y": 2.0}
    assert fg["timestamp"] == "1970-01-01T00:00:02Z"


def test_point_cloud_is_packed_float32_xyz() -> None:
    pts = np.array([[1.0, 2.0, 0.0], [3.5, -4.25, 0.5]])
    fg = decoded(convert.point_cloud(PointCloud2(Header(0.0, "local"), pts)))
    assert fg["point_stride"] == 12
    assert [(f["name"], f.get("offset", 0), f["type"]) for f in fg["fields"]] == [
        ("x", 0, "FLOAT32"),
        ("y", 4, "FLOAT32"),
        ("z", 8, "FLOAT32"),
    ]
    raw = base64.b64decode(fg["data"])
    assert np.array_equal(np.frombuffer(raw, dtype="<f4").reshape(-1, 3), pts)


def _lines(left_q: float | None, right_q: float | None) -> RowLines:
    def line(q: float | None) -> RowLine | None:
        return None if q is None else RowLine(0.0, q, 0.0, 10.0)

    return RowLines(Header(3.0, "local"), line(left_q), line(right_q))


@pytest.mark.parametrize(
    ("left_q", "right_q", "robot_y", "offset", "d_left", "d_right", "drift"),
    [
        (1.4, -1.4, 0.0, 0.0, 1.4, 1.4, 0.0),  # centred
        (1.4, -1.4, 0.4, 0.4, 1.0, 1.8, (1.0 - 1.8) / 2.8),  # 0.4 m left: eq. 3.4 < 0
        (1.0, -1.8, 0.0, 0.4, 1.0, 1.8, (1.0 - 1.8) / 2.8),  # middle at -0.4: robot left of it
    ],
)
def test_lateral_offset_between_the_walls(
    left_q: float,
    right_q: float,
    robot_y: float,
    offset: float,
    d_left: float,
    d_right: float,
    drift: float,
) -> None:
    out = convert.lateral_offset(_lines(left_q, right_q), Pose2D(5.0, robot_y, 0.0))
    assert out["lateral_offset_m"] == pytest.approx(offset)
    assert out["d_left_m"] == pytest.approx(d_left)
    assert out["d_right_m"] == pytest.approx(d_right)
    assert out["drift"] == pytest.approx(drift)


def test_a_missing_wall_leaves_the_offset_null() -> None:
    out = convert.lateral_offset(_lines(1.4, None), Pose2D(5.0, 0.0, 0.0))
    assert out["d_left_m"] == pytest.approx(1.4)
    assert out["d_right_m"] is None
    assert out["lateral_offset_m"] is None
    scene = decoded(convert.row_lines_scene(_lines(1.4, None)))
    (entity,) = scene["entities"]
    assert entity["frame_id"] == "local"
    (line,) = entity["lines"]  # the left wall only, from x_min to x_max at y = 1.4
    assert [(p.get("x", 0.0), p.get("y", 0.0)) for p in line["points"]] == [(0.0, 1.4), (10.0, 1.4)]


def test_fix_quality_names_the_status_and_the_horizontal_sigma() -> None:
    fix = NavSatFix(
        Header(1.0, "gps"),
        45.0,
        7.0,
        240.0,
        NavSatStatus.SBAS_FIX,
        np.diag([0.36, 0.36, 1.0]),
    )
    quality = convert.fix_quality(fix)
    assert quality["status"] == "SBAS_FIX"
    assert quality["status_code"] == 1
    assert quality["sigma_m"] == pytest.approx(0.6)
