"""Goal computation (§3.2.3 eq. 3.3–3.4, Fig. 3.7; §3.4.3) on parametrised geometry."""

from __future__ import annotations

import math

import pytest

from vinenav.behaviors.goals import (
    GoalComputationError,
    drift_m,
    endrow_goals,
    inrow_goal,
    row_axes,
    travel_sign,
    turn_is_left,
)
from vinenav.core.geometry import Pose2D
from vinenav.core.messages import Header, RowLine, RowLines


def _lines(y_left: float, y_right: float, m: float = 0.0) -> RowLines:
    return RowLines(
        Header(0.0, "local"), RowLine(m, y_left, 0.0, 10.0), RowLine(m, y_right, 0.0, 10.0)
    )


@pytest.mark.parametrize(
    ("d0", "d1", "expected"),
    [(1.0, 1.0, 0.0), (1.5, 0.5, 0.5), (0.5, 1.5, -0.5), (2.0, 0.0, 1.0), (1.2, 0.8, 0.2)],
)
def test_drift_is_eq_3_4(d0: float, d1: float, expected: float) -> None:
    assert drift_m(d0, d1) == pytest.approx(expected)


@pytest.mark.parametrize(
    ("robot", "y_left", "y_right", "goal"),
    [
        # Thesis case (Fig. 3.6): along +x, robot nearer the right wall → goal shifts to +y.
        (Pose2D(2.0, -0.3, 0.0), 1.4, -1.4, (4.0, -0.3 + (1.7 - 1.1) / 2.8)),
        (Pose2D(2.0, 0.0, 0.0), 1.4, -1.4, (4.0, 0.0)),
        # Travelling −x (baseline, row 2 in map): Δx < 0; the robot's left line is at −y.
        (Pose2D(10.0, 2.5, math.pi), 1.4, 4.2, (8.0, 2.5 + (1.7 - 1.1) / 2.8)),
    ],
)
def test_inrow_goal_is_eq_3_3(
    robot: Pose2D, y_left: float, y_right: float, goal: tuple[float, float]
) -> None:
    axes = row_axes(_lines(y_left, y_right), robot)
    g = inrow_goal(robot, axes, 2.0)
    assert (g.x_m, g.y_m) == pytest.approx(goal)
    assert math.cos(g.yaw_rad) == pytest.approx(travel_sign(robot.yaw_rad))


def test_inrow_goal_follows_a_slanted_row() -> None:
    m = math.tan(math.radians(30.0))
    robot = Pose2D(0.0, 0.0, math.radians(30.0))
    # Centred between lines at ±1.4 m perpendicular distance.
    off = 1.4 * math.hypot(1.0, m)
    g = inrow_goal(robot, row_axes(_lines(off, -off, m), robot), 2.0)
    assert (g.x_m, g.y_m) == pytest.approx(
        (2.0 * math.cos(math.radians(30)), 2.0 * math.sin(math.radians(30)))
    )
    assert g.yaw_rad == pytest.approx(math.radians(30.0))


@pytest.mark.parametrize("n_goals", [1, 2, 4, 8])
def test_endrow_goals_lie_on_the_circle_of_fig_3_7(n_goals: int) -> None:
    robot = Pose2D(20.0, 0.0, 0.0)
    axes = row_axes(_lines(1.2, -1.6), robot)  # d0 = 1.2 (left), d1 = 1.6
    goals = endrow_goals(robot, axes, goals_number=n_goals, theta_tot_rad=math.pi, turn_left=True)
    assert len(goals) == n_goals
    a, b, r = 20.0, 1.2, 1.2  # centre (x_odom, y_odom + d0), r = d0
    for i, g in enumerate(goals, start=1):
        theta = i * math.pi / n_goals
        assert math.hypot(g.x_m - a, g.y_m - b) == pytest.approx(r)
        assert (g.x_m, g.y_m) == pytest.approx((a + r * math.sin(theta), b - r * math.cos(theta)))
        assert math.cos(g.yaw_rad) == pytest.approx(math.cos(theta))
        assert math.sin(g.yaw_rad) == pytest.approx(math.sin(theta))
    # Last goal: back along −x, 2·d0 to the left.
    assert (goals[-1].x_m, goals[-1].y_m) == pytest.approx((20.0, 2.4))


def test_right_turn_mirrors_the_left_turn_with_d1() -> None:
    robot = Pose2D(0.0, 2.8, math.pi)  # row 2 of the baseline, driving −x, next row at +y
    axes = row_axes(_lines(1.4, 4.2), robot)  # left line at y=1.4 (robot's left), right at 4.2
    goals = endrow_goals(robot, axes, goals_number=4, theta_tot_rad=math.pi, turn_left=False)
    last = goals[-1]
    assert (last.x_m, last.y_m) == pytest.approx((0.0, 2.8 + 2 * 1.4))
    assert math.cos(last.yaw_rad) == pytest.approx(1.0)
    # Every goal stays beyond the row end (x ≤ 0) while turning.
    assert all(g.x_m <= 1e-9 for g in goals)


def test_extra_goals_exit_then_enter() -> None:
    robot = Pose2D(19.0, 0.0, 0.0)
    axes = row_axes(_lines(1.2, -1.2), robot)
    goals = endrow_goals(
        robot, axes, goals_number=4, theta_tot_rad=math.pi, turn_left=True, exit_m=1.0, entry_m=1.5
    )
    assert len(goals) == 6
    assert (goals[0].x_m, goals[0].y_m, goals[0].yaw_rad) == pytest.approx((20.0, 0.0, 0.0))
    assert (goals[-2].x_m, goals[-2].y_m) == pytest.approx((20.0, 2.4))
    assert (goals[-1].x_m, goals[-1].y_m) == pytest.approx((18.5, 2.4))
    assert abs(goals[-1].yaw_rad) == pytest.approx(math.pi)


@pytest.mark.parametrize(("count", "left"), [(1, True), (2, False), (3, True), (4, False)])
def test_serpentine_turns_alternate(count: int, left: bool) -> None:
    assert turn_is_left(count) is left
    assert turn_is_left(count, first_turn_left=False) is (not left)


@pytest.mark.parametrize(
    "kwargs",
    [{"goals_number": 0, "theta_tot_rad": math.pi}, {"goals_number": 3, "theta_tot_rad": 0.0}],
)
def test_bad_parameters_raise(kwargs: dict[str, float]) -> None:
    robot = Pose2D()
    axes = row_axes(_lines(1.0, -1.0), robot)
    with pytest.raises(GoalComputationError):
        endrow_goals(robot, axes, turn_left=True, **kwargs)  # type: ignore[arg-type]


def test_missing_line_raises() -> None:
    lines = RowLines(Header(0.0, "map"), RowLine(0.0, 1.0, 0.0, 1.0), None)
    with pytest.raises(GoalComputationError, match="both row lines"):
        row_axes(lines, Pose2D())


def test_latched_travel_direction_survives_a_spun_robot() -> None:
    # The robot was spun 120° by a recovery but the row is still driven toward +x.
    robot = Pose2D(5.0, -0.3, math.radians(120.0))
    lines = _lines(-1.4, 1.4)  # RowLines from the spun robot: its left is the −y line
    g = inrow_goal(robot, row_axes(lines, robot, toward_rad=0.0), 2.0)
    assert g.x_m == pytest.approx(7.0)
    assert g.y_m == pytest.approx(-0.3 + (1.7 - 1.1) / 2.8)


def test_walls_either_side_of_the_y_axis_average_to_the_row_between_them() -> None:
    # A row bent to -88° in `local` (a long curved row): its walls fitted as y = m·x + q
    # read -72° (m = -3.08) and, tilted the other way through the vertical, +77°
    # (m = 4.33). As axes they are 31° apart around -87.5°, the row; their mean slope
    # (+0.63, 32°) is not. The robot drives along -88° between them.
    robot = Pose2D(0.0, 0.0, math.radians(-88.0))
    m_left, m_right = math.tan(math.radians(77.0)), math.tan(math.radians(-72.0))
    left = RowLine(m_left, -m_left, 0.8, 1.2)  # through (1, 0): the robot's left, east
    right = RowLine(m_right, m_right, -1.2, -0.8)  # through (-1, 0)
    axes = row_axes(RowLines(Header(0.0, "local"), left, right), robot)
    # axial mean of 77° and -72° (= 108° as an axis): (77 + 108) / 2 = 92.5°, i.e. -87.5°
    assert math.degrees(axes.heading_rad) == pytest.approx(-87.5, abs=1e-6)
    # 1 m to each line through (±1, 0), measured perpendicular to each line
    assert axes.d0_m == pytest.approx(abs(math.sin(math.radians(77.0))), abs=1e-9)
    assert axes.d1_m == pytest.approx(abs(math.sin(math.radians(72.0))), abs=1e-9)
    goal = inrow_goal(robot, axes, 2.0)
    assert goal.y_m < -1.9  # ahead along the row, not off to the side


def test_a_row_near_the_frames_y_axis_is_driven_the_way_the_robot_heads() -> None:
    # The far end of a long bent row in `local`: the walls run at 82°, the robot heads
    # 92°. The x component's sign (eq. 3.4) is -1 for the robot and +1 for the walls,
    # which reversed the turn; the travel is the axis direction nearer the heading: 82°.
    m = math.tan(math.radians(82.0))
    robot = Pose2D(0.0, 0.0, math.radians(92.0))
    off = 1.1 * math.hypot(1.0, m)  # lines 1.1 m either side of the robot
    axes = row_axes(_lines(off, -off, m), robot)
    assert math.degrees(axes.heading_rad) == pytest.approx(82.0)
    goal = inrow_goal(robot, axes, 2.0)
    assert goal.y_m == pytest.approx(2.0 * math.sin(math.radians(82.0)), abs=0.05)
