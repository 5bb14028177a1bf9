"""The headland test on synthetic wall points with known ends (issue 12, item 3).

Walls are lines of points in the row's frame (s along, v across; the robot at s = 0,
v = 0): our two walls at v = ±1.4 m and the next ones at ±4.2 m, every 0.1 m along
the row. The row ends at ``end_m``; the expected wall end is the first 0.25 m bin
boundary past the last point.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from vinenav.core.geometry import Pose2D
from vinenav.core.messages import Header, RowLine, RowLines
from vinenav.perception.config import HeadlandConfig
from vinenav.perception.headland import (
    HeadlandView,
    WallAxes,
    WallsEnd,
    headland_view,
    standing_beyond_m,
    wall_axes,
    walls_end,
)

CFG = HeadlandConfig()
REACH_M = 0.6
WALLS_M = (1.4, -1.4, 4.2, -4.2)


def _walls(
    end_m: float,
    *,
    start_m: float = -6.0,
    resume_m: float | None = None,
    gap: tuple[float, float] | None = None,
    gap_walls: tuple[float, ...] = (1.4, -1.4),
    curvature_1pm: float = 0.0,
) -> tuple[np.ndarray, np.ndarray]:
    """(s, v) of wall points: walls end at ``end_m``, an aligned block resumes at ``resume_m``."""
    s = np.arange(start_m, end_m + 1e-9, 0.1)
    if resume_m is not None:
        s = np.concatenate([s, np.arange(resume_m, resume_m + 6.0, 0.1)])
    ss, vv = [], []
    for v in WALLS_M:
        keep = np.ones(len(s), dtype=bool)
        if gap is not None and v in gap_walls:
            keep = (s < gap[0]) | (s > gap[1])
        ss.append(s[keep])
        vv.append(np.full(keep.sum(), v) + 0.5 * curvature_1pm * s[keep] ** 2)
    return np.concatenate(ss), np.concatenate(vv)


def _in_robot(
    s: np.ndarray, v: np.ndarray, row_heading_rad: float
) -> tuple[np.ndarray, np.ndarray]:
    """The points in the robot's frame when the row runs at ``row_heading_rad`` to it."""
    c, si = math.cos(row_heading_rad), math.sin(row_heading_rad)
    return s * c - v * si, s * si + v * c


def _view(s: np.ndarray, v: np.ndarray, heading_rad: float = 0.0):  # type: ignore[no-untyped-def]
    x, y = _in_robot(s, v, heading_rad)
    return headland_view(x, y, WallAxes(heading_rad, 1.4, 1.4), CFG, reach_m=REACH_M)


@pytest.mark.parametrize("heading_deg", [0.0, 20.0, -35.0])
def test_walls_ending_just_ahead_are_a_headland_at_any_robot_heading(heading_deg: float) -> None:
    view = _view(*_walls(0.3), math.radians(heading_deg))
    # last points at 0.3 m: bins of 0.25 m from −1 m, the first free bin starts at 0.5 m
    assert view.left_end_m == pytest.approx(0.5)
    assert view.right_end_m == pytest.approx(0.5)
    assert view.end_m <= REACH_M


def test_walls_running_on_are_no_headland() -> None:
    view = _view(*_walls(2.0))
    assert math.isinf(view.left_end_m)
    assert math.isinf(view.right_end_m)


def test_a_robot_already_in_the_headland_sees_it_at_once() -> None:
    view = _view(*_walls(-3.0))  # the walls ended 3 m behind
    assert view.end_m == pytest.approx(-CFG.behind_m)


def test_an_aligned_block_beyond_the_headland_does_not_hide_it() -> None:
    view = _view(*_walls(0.3, resume_m=0.3 + 2.5))
    assert view.end_m == pytest.approx(0.5)


def test_a_neighbour_closer_than_headland_min_is_no_headland() -> None:
    view = _view(*_walls(0.3, resume_m=0.3 + 1.5))
    assert math.isinf(view.end_m)


def test_missing_plants_in_both_walls_show_the_walls_behind_them() -> None:
    # 3 m without plants in our two walls: the next walls stand behind the gap
    view = _view(*_walls(6.0, gap=(0.2, 3.2)))
    assert math.isinf(view.end_m)
    # the same gap in all four walls is free ground, as a headland
    view = _view(*_walls(6.0, gap=(0.2, 3.2), gap_walls=WALLS_M))
    assert view.end_m == pytest.approx(0.25)


def test_missing_plants_on_one_side_are_no_headland() -> None:
    view = _view(*_walls(6.0, gap=(0.2, 3.2), gap_walls=(1.4, 4.2)))
    assert view.left_end_m == pytest.approx(0.25)
    assert math.isinf(view.right_end_m)


@pytest.mark.parametrize("curvature_1pm", [0.05, -0.05])
def test_curvature_alone_never_empties_the_bands(curvature_1pm: float) -> None:
    view = _view(*_walls(10.0, curvature_1pm=curvature_1pm))
    assert math.isinf(view.end_m)


def test_wall_axes_from_lines_at_an_angle_to_the_robot() -> None:
    # walls along 30° in the frame, at 1.0 m left and 1.8 m right of a robot at 40°
    m = math.tan(math.radians(30.0))
    q_left = 1.0 / math.cos(math.radians(30.0))
    q_right = -1.8 / math.cos(math.radians(30.0))
    lines = RowLines(
        Header(0.0, "local"), RowLine(m, q_left, 0.0, 5.0), RowLine(m, q_right, 0.0, 5.0)
    )
    axes = wall_axes(lines, Pose2D(0.0, 0.0, math.radians(40.0)))
    assert axes is not None
    assert axes.heading_rad == pytest.approx(math.radians(-10.0))
    assert axes.left_m == pytest.approx(1.0)
    assert axes.right_m == pytest.approx(1.8)
    # driven the other way the row still runs ahead and the sides swap
    back = wall_axes(lines, Pose2D(0.0, 0.0, math.radians(200.0)))
    assert back is not None
    assert back.heading_rad == pytest.approx(math.radians(10.0))
    assert (back.left_m, back.right_m) == pytest.approx((1.8, 1.0))
    # a line on the wrong side is no wall
    same_side = RowLines(lines.header, lines.left, RowLine(m, 0.5 * q_left, 0.0, 5.0))
    assert wall_axes(same_side, Pose2D(0.0, 0.0, math.radians(40.0))) is None


def test_a_short_headland_before_an_aligned_block_needs_the_near_end_length() -> None:
    # 2.0 m between canopies (a 2.5 m headland before an aligned block): short of the
    # 2.0 m everywhere-test once binned, long enough for the near-end 1.25 m
    s, v = _walls(0.3, resume_m=0.3 + 2.0)
    x, y = _in_robot(s, v, 0.0)
    axes = WallAxes(0.0, 1.4, 1.4)
    assert math.isinf(headland_view(x, y, axes, CFG, reach_m=REACH_M).end_m)
    near = headland_view(x, y, axes, CFG, reach_m=REACH_M, min_free_m=CFG.near_end_min_m)
    assert near.end_m == pytest.approx(0.5)


def test_a_view_within_a_reach_keeps_only_the_nearer_ends() -> None:
    view = HeadlandView(0.5, 3.0)
    assert view.within(0.6) == HeadlandView(0.5, math.inf)
    assert view.within(3.0) == view


@pytest.mark.parametrize("axis_deg", [0.0, 80.0, -150.0])
def test_a_row_line_reaching_across_the_free_ground_crosses_the_headland(axis_deg: float) -> None:
    # The robot at (2, 1) of the navigation frame, the row running at axis_deg; its right
    # wall ends 0.5 m ahead, free ground 1.25 m long beyond it, the left wall runs on.
    a = math.radians(axis_deg)
    ends = WallsEnd(Pose2D(2.0, 1.0, a), HeadlandView(math.inf, 0.5), free_m=1.25)

    def line(from_m: float, to_m: float, across_m: float) -> RowLine:
        """A line from ``from_m`` to ``to_m`` along the row, ``across_m`` to its left;
        not vertical in the frame at these angles (y = m·x + q)."""
        p = [
            (
                2.0 + s * math.cos(a) - across_m * math.sin(a),
                1.0 + s * math.sin(a) + across_m * math.cos(a),
            )
            for s in (from_m, to_m)
        ]
        m = (p[1][1] - p[0][1]) / (p[1][0] - p[0][0])
        xs = sorted((p[0][0], p[1][0]))
        return RowLine(m, p[0][1] - m * p[0][0], xs[0], xs[1])

    # hand-computed: 0.5 + 1.25 = 1.75 m ahead is where the free ground is known to end
    assert not ends.crosses(line(-3.0, 1.7, -1.0), left=False)
    assert ends.crosses(line(-3.0, 1.8, -1.0), left=False)
    assert ends.crosses(line(-1.0, 6.0, -1.0), left=False)
    # the left side does not end: its lines run on as far as they like
    assert not ends.crosses(line(-1.0, 6.0, 1.0), left=True)
    assert not ends.crosses(None, left=False)


def test_walls_end_needs_both_sides_ending_ahead_and_both_walls() -> None:
    lines = RowLines(
        Header(0.0, "local"), RowLine(0.0, 1.4, -2.0, 4.0), RowLine(0.0, -1.4, -2.0, 4.0)
    )
    robot = Pose2D(0.0, 0.0, 0.1)
    one_wall = RowLines(lines.header, lines.left, None)
    assert walls_end(one_wall, robot, HeadlandView(0.5, 0.5), 1.25) is None
    # one side's free stretch, or one from behind the robot, is a shadow, not a headland
    # (a person in the row, 1 m ahead, hides the left walls from 1 m behind the robot)
    for view in (HeadlandView(math.inf, math.inf), HeadlandView(0.5, math.inf)):
        assert walls_end(lines, robot, view, 1.25) is None
    assert walls_end(lines, robot, HeadlandView(-1.0, 1.25), 1.25) is None
    ends = walls_end(lines, robot, HeadlandView(0.5, 0.75), 1.25)
    assert ends is not None
    # the axis runs along the walls (heading 0), not along the robot (0.1 rad)
    assert ends.axis.yaw_rad == pytest.approx(0.0, abs=1e-12)


def _standing(s: np.ndarray, v: np.ndarray, *, from_m: float = 0.5) -> float:
    # a left turn's way: from the row centre to the next row's (2 × 1.4 m), ± 0.25 m
    return standing_beyond_m(
        s, v, CFG, from_m=from_m, reach_m=from_m + 4.0, band_m=(-0.25, 3.05), free_m=0.5
    )


def test_what_stands_beyond_the_headland_is_its_nearest_return() -> None:
    # walls end at 0.3 m; the aligned block's first plants 2.5 m on, at s = 2.8 m
    assert _standing(*_walls(0.3, resume_m=2.8)) == pytest.approx(2.8)


def test_an_open_headland_has_nothing_standing_beyond() -> None:
    assert math.isinf(_standing(*_walls(0.3)))


def test_the_rows_last_plants_before_the_free_ground_are_not_beyond_it() -> None:
    # the walls run on 0.3 m past where the search starts: still the row's own plants
    s, v = _walls(0.8, resume_m=3.3)
    assert _standing(s, v) == pytest.approx(3.3)


def test_a_block_outside_the_turns_way_does_not_stand_in_it() -> None:
    # only the right-hand walls (−1.4, −4.2 m) run on: a left turn never goes there
    s, v = _walls(0.3, resume_m=2.8)
    keep = (v < 0.0) | (s < 1.0)
    assert math.isinf(_standing(s[keep], v[keep]))
