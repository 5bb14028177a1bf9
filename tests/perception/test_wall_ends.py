"""A row's walls end together along the row's axis (hand-computed geometry)."""

from __future__ import annotations

import math

import pytest

from vinenav.core.geometry import Pose2D
from vinenav.core.messages import Header, RowLine, RowLines
from vinenav.perception import RowLinesFilter
from vinenav.perception.wall_ends import walls_end_together


def _wall(theta_rad: float, offset_m: float) -> RowLine:
    """The line along (cos θ, sin θ) through ``offset_m`` along the normal (−sin θ, cos θ)."""
    m = math.tan(theta_rad)
    q = offset_m * math.cos(theta_rad) + m * offset_m * math.sin(theta_rad)
    return RowLine(m, q, 0.0, 0.0)


def _x_at(theta_rad: float, offset_m: float, s_m: float) -> float:
    """x of the point ``s_m`` along the axis, ``offset_m`` to its left."""
    return s_m * math.cos(theta_rad) - offset_m * math.sin(theta_rad)


def test_the_shorter_wall_reaches_the_farther_ones_end_along_the_axis() -> None:
    # A row turned 46° in the frame, walls 1.4 m each side; the left wall's plants
    # run to s = 10 m, the right one's last plants are missing after s = 7 m.
    th = math.radians(46.0)
    left, right = _wall(th, 1.4), _wall(th, -1.4)
    ext_left = (_x_at(th, 1.4, 0.0), _x_at(th, 1.4, 10.0))
    ext_right = (_x_at(th, -1.4, 0.0), _x_at(th, -1.4, 7.0))
    new_left, new_right = walls_end_together((left, right), (ext_left, ext_right), forward=True)
    assert new_left == ext_left  # the farther end is never moved
    assert new_right[0] == ext_right[0]
    # The right wall now ends at s = 10 m too: x = 10 cos θ + 1.4 sin θ, which is
    # 2 m beyond the left wall's end in x (2.8 sin 46°), not at the same x.
    assert new_right[1] == pytest.approx(_x_at(th, -1.4, 10.0))
    assert new_right[1] - ext_left[1] == pytest.approx(2.8 * math.sin(th))


def test_walls_that_already_end_together_are_unchanged() -> None:
    th = math.radians(-30.0)
    left, right = _wall(th, 1.0), _wall(th, -1.2)
    ext = ((_x_at(th, 1.0, 2.0), _x_at(th, 1.0, 9.0)), (_x_at(th, -1.2, 3.0), _x_at(th, -1.2, 9.0)))
    out = walls_end_together((left, right), ext, forward=True)
    assert out[0] == pytest.approx(ext[0])
    assert out[1] == pytest.approx(ext[1])


def test_driving_towards_minus_x_the_ahead_end_is_x_min() -> None:
    left, right = RowLine(0.0, -1.4, 0.0, 0.0), RowLine(0.0, 1.4, 0.0, 0.0)
    out = walls_end_together((left, right), ((-12.0, -2.0), (-9.0, -1.0)), forward=False)
    assert out == [(-12.0, -2.0), (-12.0, -1.0)]  # x_max (behind) untouched


def _two_walls(left_x_max: float, right_x_max: float) -> RowLines:
    return RowLines(
        Header(0.0, "local"),
        RowLine(0.0, 1.4, -2.0, left_x_max),
        RowLine(0.0, -1.4, -2.0, right_x_max),
    )


def test_the_filters_cloud_walls_a_row_whose_last_plants_are_missing() -> None:
    # The right wall's last 2 m of plants are missing: without the common end the
    # planner's path bends into that opening at the row's end.
    flt = RowLinesFilter()
    robot = Pose2D(0.0, 0.0, 0.0)
    for _ in range(10):
        flt.update(_two_walls(20.0, 18.0), robot)
    assert flt.corridor_m is not None
    cloud = flt.wall_cloud(11, robot, ends_together=True)
    left, right = cloud[:11], cloud[11:]
    assert left[-1, 0] == pytest.approx(20.0)
    assert right[-1, 0] == pytest.approx(20.0)
    assert right[:, 1] == pytest.approx([-1.4] * 11)


def test_without_the_robots_pose_each_wall_keeps_its_own_end() -> None:
    flt = RowLinesFilter()
    for _ in range(10):
        flt.update(_two_walls(20.0, 18.0), Pose2D(0.0, 0.0, 0.0))
    cloud = flt.wall_cloud(11)  # the lines' own extents (§3.2.2)
    assert cloud[10, 0] == pytest.approx(20.0)
    assert cloud[21, 0] == pytest.approx(18.0)


def test_a_shortfall_within_a_bends_scatter_is_left_alone() -> None:
    # On a bend the fits' ends differ by w·sin θ without a plant missing: 0.5 m of
    # shortfall against a 1.4 m threshold (half a 2.8 m corridor) is not drawn on,
    # 2 m are.
    left, right = RowLine(0.0, 1.4, 0.0, 0.0), RowLine(0.0, -1.4, 0.0, 0.0)
    ext = ((0.0, 10.0), (0.0, 9.5))
    assert walls_end_together((left, right), ext, forward=True, min_shortfall_m=1.4) == list(ext)
    ext = ((0.0, 10.0), (0.0, 8.0))
    out = walls_end_together((left, right), ext, forward=True, min_shortfall_m=1.4)
    assert out == [(0.0, 10.0), (0.0, 10.0)]
