"""EMA with sliding window (eq. 3.1–3.2), outlier gate, d0/d1 (eq. 3.4), wall cloud."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vinenav.core.geometry import Pose2D
from vinenav.core.messages import Header, RowLine, RowLines
from vinenav.perception import (
    RowLinesFilter,
    RowLinesFilterConfig,
    RowLinesUnavailableError,
    ema_weights,
)


def _lines(
    q_left: float = 1.4, q_right: float = -1.4, m: float = 0.0, x_max: float = 6.0
) -> RowLines:
    return RowLines(
        Header(0.0, "local"),
        RowLine(m, q_left, -2.0, x_max),
        RowLine(m, q_right, -2.0, x_max),
    )


def test_weights_follow_eq_3_1_and_sum_to_one() -> None:
    lam, n = 0.5, 4
    w = ema_weights(n, lam)
    raw = np.array([math.exp(-lam * (n - i)) for i in range(n)])
    np.testing.assert_allclose(w, raw / raw.sum())
    assert w.sum() == pytest.approx(1.0)
    assert np.all(np.diff(w) > 0), "newest sample weighs most"


def test_average_is_eq_3_2_over_the_sliding_window() -> None:
    cfg = RowLinesFilterConfig(window_size=3, decay_lambda=1.0, gate_offset_m=10.0)
    flt = RowLinesFilter(cfg)
    qs = [1.0, 1.2, 1.4, 1.6]
    for q in qs:
        flt.update(_lines(q_left=q), Pose2D())
    w = ema_weights(3, 1.0)
    avg = flt.average().left
    assert avg is not None
    assert avg.q_m == pytest.approx(float(w @ np.array(qs[-3:])))  # the oldest one left
    assert flt.samples == (3, 3)


def test_outlier_is_rejected_then_window_restarts_after_persistent_change() -> None:
    cfg = RowLinesFilterConfig(max_consecutive_rejections=4)
    flt = RowLinesFilter(cfg)
    for _ in range(5):
        assert flt.update(_lines(), Pose2D()).left_accepted
    jump = flt.update(_lines(q_left=2.5), Pose2D())  # 1.1 m off: rejected
    assert not jump.left_accepted
    assert jump.right_accepted
    tilt = flt.update(_lines(m=0.5), Pose2D())  # 27° off: both rejected
    assert not tilt.left_accepted
    assert not tilt.right_accepted
    left = flt.average().left
    assert left is not None
    assert left.q_m == pytest.approx(1.4)
    assert not flt.update(_lines(q_left=2.5), Pose2D()).left_accepted  # 3rd in a row
    # 4th rejection in a row, but the streak holds the tilted line: no wall yet
    assert not flt.update(_lines(q_left=2.5), Pose2D()).left_accepted
    assert not flt.update(_lines(q_left=2.5), Pose2D()).left_accepted  # still in the streak
    restart = flt.update(_lines(q_left=2.5), Pose2D())  # the last 4 agree: restart
    assert restart.left_accepted
    assert restart.left_restarted
    left = flt.average().left
    assert left is not None
    assert left.q_m == pytest.approx(2.5)
    assert flt.samples[0] == 1


def _settled() -> RowLinesFilter:
    """A filter that restarts after 4 rejections, its walls at ±1.4 m for 5 scans."""
    flt = RowLinesFilter(RowLinesFilterConfig(max_consecutive_rejections=4))
    for _ in range(5):
        flt.update(_lines(), Pose2D())
    return flt


def _left_q_m(flt: RowLinesFilter) -> float:
    left = flt.average().left
    assert left is not None
    return left.q_m


def test_scattered_lines_never_restart_a_window() -> None:
    # A row's end: the fit runs across gaps into whatever stands beyond, and its lines
    # scatter; however long that lasts, the wall the robot followed stays.
    flt = _settled()
    for i in range(20):
        q = 2.5 if i % 2 == 0 else 3.2  # 0.7 m apart: never within gate_offset_m 0.3
        assert not flt.update(_lines(q_left=q), Pose2D()).left_accepted, i
    assert _left_q_m(flt) == pytest.approx(1.4)


def test_the_wall_beyond_a_gap_never_restarts_a_window() -> None:
    # Walls at ±1.4 m: a 2.8 m corridor. Through a gap of missing plants the fit finds
    # the wall beyond, 3.3 m out, line after line: parallel and consistent, but
    # farther from the robot than the corridor is wide.
    flt = _settled()
    assert flt.corridor_m == pytest.approx(2.8)
    for i in range(12):
        assert not flt.update(_lines(q_left=3.3), Pose2D()).left_accepted, i
    assert _left_q_m(flt) == pytest.approx(1.4)
    flt.reset()  # a new row: its corridor is sensed again
    assert flt.corridor_m is None


def test_a_line_across_the_robot_never_restarts_a_window() -> None:
    # 40° off the robot's heading (beyond max_heading_to_robot_rad 0.5 rad): no wall
    # beside the robot runs there, however many such lines come in a row.
    flt = _settled()
    for i in range(12):
        assert not flt.update(_lines(m=0.84), Pose2D()).left_accepted, i
    assert flt.samples[0] == 5


def _left_at(heading_rad: float, q_m: float = 1.4) -> RowLines:
    """The right wall as settled, the left one at ``heading_rad`` through (0, q_m)."""
    return RowLines(
        Header(0.0, "local"),
        RowLine(math.tan(heading_rad), q_m, -2.0, 6.0),
        RowLine(0.0, -1.4, -2.0, 6.0),
    )


def test_a_streak_that_spreads_over_more_than_a_gate_never_restarts() -> None:
    # A row's end before a block beyond: the fit swings between the wall's last plants
    # and the block's, 13°–23° off the wall. Each line lies within a gate (0.15 rad)
    # of the newest, but the streak spans 0.18 rad: its lines would not gate each
    # other, so no wall stands there.
    flt = _settled()
    for i in range(12):
        heading = 0.22 if i % 2 == 0 else 0.40
        assert not flt.update(_left_at(heading), Pose2D()).left_accepted, i
    assert not flt.update(_left_at(0.31), Pose2D()).left_accepted
    left = flt.average().left
    assert left is not None
    assert left.m == pytest.approx(0.0)


def test_a_streak_within_one_gate_restarts() -> None:
    # The wall 0.45 m farther out than the window holds (a window gone stale), read
    # within ±0.1 m and ±0.05 rad.
    flt = _settled()
    outcomes = [
        flt.update(_left_at(0.05 * (-1) ** i, 1.85 + 0.1 * (-1) ** i), Pose2D()) for i in range(4)
    ]
    assert [u.left_accepted for u in outcomes] == [False, False, False, True]
    assert outcomes[-1].left_restarted


def test_a_restarted_window_gates_from_its_first_sample() -> None:
    # A fresh window (a row's entry) takes min_samples_for_gating lines ungated; a
    # restarted one already has a consistent streak behind it, so the next line
    # 0.4 m off it is rejected rather than averaged in (lines creeping away).
    flt = _settled()
    for _ in range(4):
        update = flt.update(_left_at(0.0, 1.85), Pose2D())
    assert update.left_restarted
    assert not flt.update(_left_at(0.0, 2.25), Pose2D()).left_accepted
    assert flt.update(_left_at(0.0, 1.9), Pose2D()).left_accepted
    fresh = RowLinesFilter(RowLinesFilterConfig(max_consecutive_rejections=4))
    fresh.update(_left_at(0.0, 1.85), Pose2D())
    assert fresh.update(_left_at(0.0, 2.25), Pose2D()).left_accepted  # no gate yet


def _new_row_left_at(q_m: float) -> RowLines:
    """A new row's scan: the left wall straight at ``q_m``, the right one 11° across it
    (a fit into a staggered row start), so that the row's corridor is not sensed."""
    return RowLines(
        Header(0.0, "local"),
        RowLine(0.0, q_m, -2.0, 6.0),
        RowLine(0.2, -1.4, -2.0, 6.0),
    )


@pytest.mark.parametrize(("q_m", "restarts"), [(3.0, False), (2.0, True)])
def test_a_restart_stands_within_one_and_a_half_typical_corridors_of_the_other_wall(
    q_m: float, restarts: bool
) -> None:
    # The rows before showed a 2.8 m corridor. In this row the walls are not parallel
    # yet (its own corridor is unknown), and the left window goes stale. A streak at
    # 3.0 m stands 4.4 m from the right wall: more than 1.5 corridors (4.2 m), the
    # wall beyond. One at 2.0 m (3.4 m from it) is a wall of this corridor.
    flt = _settled()
    flt.reset()
    assert flt.typical_corridor_m == pytest.approx(2.8)  # a block's rows share it
    for _ in range(5):
        flt.update(_new_row_left_at(1.4), Pose2D())
    assert flt.corridor_m is None
    outcomes = [flt.update(_new_row_left_at(q_m), Pose2D()) for _ in range(8)]
    assert any(u.left_restarted for u in outcomes) is restarts
    assert _left_q_m(flt) == pytest.approx(q_m if restarts else 1.4)


@pytest.mark.parametrize(
    ("y_robot", "d0", "d1"), [(0.0, 1.4, 1.4), (1.0, 0.4, 2.4), (-0.5, 1.9, 0.9)]
)
def test_distances_and_drift_sign(y_robot: float, d0: float, d1: float) -> None:
    flt = RowLinesFilter()
    flt.update(_lines(), Pose2D())
    got0, got1 = flt.distances(Pose2D(2.0, y_robot, 0.0))
    assert (got0, got1) == pytest.approx((d0, d1))
    drift = (got0 - got1) / (got0 + got1)  # eq. 3.4
    assert drift * (0.0 - y_robot) >= 0.0, "Δy moves the goal toward the centre"


def test_distances_before_lines_raise() -> None:
    flt = RowLinesFilter()
    flt.update(RowLines(Header(0.0, "map"), RowLine(0.0, 1.4, 0.0, 1.0), None), Pose2D())
    assert not flt.ready
    with pytest.raises(RowLinesUnavailableError):
        flt.distances(Pose2D())


def test_wall_cloud_is_equidistant_on_each_line() -> None:
    flt = RowLinesFilter()
    flt.update(_lines(m=0.1), Pose2D())
    cloud = flt.wall_cloud(11)
    assert cloud.shape == (22, 3)
    left = cloud[:11]
    steps = np.linalg.norm(np.diff(left[:, :2], axis=0), axis=1)
    np.testing.assert_allclose(steps, steps[0])
    assert left[0, 0] == pytest.approx(-2.0)
    assert left[-1, 0] == pytest.approx(6.0)
    np.testing.assert_allclose(left[:, 1], 0.1 * left[:, 0] + 1.4)
    np.testing.assert_allclose(cloud[:, 2], 0.0)
    flt.reset()
    assert flt.wall_cloud(11).shape == (0, 3)


def _walls(x_min: float, x_max: float) -> RowLines:
    """Walls at ±1.4 m along x, seen from x_min to x_max."""
    return RowLines(
        Header(0.0, "row"), RowLine(0.0, 1.4, x_min, x_max), RowLine(0.0, -1.4, x_min, x_max)
    )


def test_a_gap_beside_the_robot_stays_walled_in_the_cloud() -> None:
    # Driven beside from x = −2 to 6, then the plants beside the robot (x = 5) are
    # missing: the fit starts at the first plants ahead, x = 8. The artificial wall
    # still runs from wall_flank_m (0.5 m) behind the robot, so the planner sees no
    # way out through the gap.
    flt = RowLinesFilter()
    for _ in range(5):
        flt.update(_walls(-2.0, 6.0), Pose2D(0.0, 0.0, 0.0))
    robot = Pose2D(5.0, 0.2, 0.0)
    for _ in range(20):
        flt.update(_walls(8.0, 14.0), robot)
    assert flt.wall_cloud(11)[0, 0] == pytest.approx(8.0)  # the lines' own extent
    cloud = flt.wall_cloud(11, robot)
    left, right = cloud[:11], cloud[11:]
    for wall, y in ((left, 1.4), (right, -1.4)):
        assert wall[0, 0] == pytest.approx(4.5)
        assert wall[-1, 0] == pytest.approx(14.0)
        np.testing.assert_allclose(wall[:, 1], y)


def test_a_wall_nearer_than_a_quarter_corridor_is_not_drawn_back() -> None:
    # Corridor 2.8 m: a robot in it is nearer no wall than 0.7 m. A line 0.4 m away
    # cuts across the corridor (or the robot is about to touch it); drawn back, it
    # would land on the robot.
    flt = RowLinesFilter()
    for _ in range(5):
        flt.update(_walls(-2.0, 6.0), Pose2D(0.0, 0.0, 0.0))
    robot = Pose2D(5.0, 1.0, 0.0)  # 0.4 m from the left line, 2.4 m from the right
    for _ in range(20):
        flt.update(_walls(8.0, 14.0), robot)
    cloud = flt.wall_cloud(11, robot)
    assert cloud[0, 0] == pytest.approx(8.0)  # left: the line's own extent
    assert cloud[11, 0] == pytest.approx(4.5)  # right: drawn back past the robot


def test_driving_towards_minus_x_the_flank_is_on_the_other_end() -> None:
    flt = RowLinesFilter()
    for _ in range(5):
        flt.update(_walls(-6.0, 2.0), Pose2D(0.0, 0.0, math.pi))
    robot = Pose2D(-5.0, 0.0, math.pi)
    for _ in range(20):
        flt.update(_walls(-14.0, -8.0), robot)
    left = flt.wall_cloud(11, robot)[:11]
    assert (left[0, 0], left[-1, 0]) == pytest.approx((-14.0, -4.5))


def test_walls_ahead_at_row_entry_are_not_drawn_back_to_the_robot() -> None:
    # Entering the row from the headland: the robot has never stood beside these
    # walls, so they start where the plants do.
    flt = RowLinesFilter()
    robot = Pose2D(-3.0, 0.5, 0.3)
    for _ in range(5):
        flt.update(_walls(0.0, 10.0), robot)
    cloud = flt.wall_cloud(11, robot)
    assert cloud[0, 0] == pytest.approx(0.0)
    assert cloud[11, 0] == pytest.approx(0.0)
    flt.update(_walls(0.0, 10.0), Pose2D(1.0, 0.0, 0.0))  # now beside them
    flt.reset()  # the next row
    assert flt.wall_cloud(11, robot).shape == (0, 3)
    for _ in range(5):
        flt.update(_walls(0.0, 10.0), robot)
    assert flt.wall_cloud(11, robot)[0, 0] == pytest.approx(0.0)


def _steep(heading_deg: float, offset_m: float, robot: Pose2D) -> RowLine:
    """A line of the given heading passing ``offset_m`` left of the robot."""
    psi = math.radians(heading_deg)
    n = (-math.sin(robot.yaw_rad), math.cos(robot.yaw_rad))
    px, py = robot.x_m + offset_m * n[0], robot.y_m + offset_m * n[1]
    m = math.tan(psi)
    return RowLine(m, py - m * px, px - 1.0, px + 1.0)


def test_gates_work_in_the_robots_axes_for_a_row_across_the_frame() -> None:
    # The row runs at 60° to the frame, and so does the robot: headings of 58°–62°
    # pass the 0.15 rad gate, a wall 0.5 m farther from the robot (measured across
    # the row) fails the 0.3 m one, and one 0.2 m farther passes.
    robot = Pose2D(2.0, 1.0, math.radians(60.0))
    flt = RowLinesFilter()
    for k, heading in enumerate((58.0, 62.0, 59.0, 61.0, 60.0)):
        lines = RowLines(
            Header(float(k), "map"), _steep(heading, 1.2, robot), _steep(heading, -1.2, robot)
        )
        update = flt.update(lines, robot)
        assert (update.left_accepted, update.right_accepted) == (True, True)
    for offset_m, accepted in ((1.7, False), (1.4, True)):
        lines = RowLines(Header(9.0, "map"), _steep(60.0, offset_m, robot), None)
        assert flt.update(lines, robot).left_accepted is accepted


def test_reframe_keeps_the_window_and_moves_its_lines_into_the_new_frame() -> None:
    # Walls y = ±1.4 for x ∈ [-2, 6] in the old frame; the new frame sits at (4, 0)
    # turned 30°, so an old point (x, y) is R(−30°)·((x, y) − (4, 0)) in it, and the
    # walls run at −30° there.
    flt = RowLinesFilter(RowLinesFilterConfig(window_size=4))
    for _ in range(3):
        flt.update(_lines(), Pose2D())
    turn = math.radians(30.0)
    flt.reframe(Pose2D(4.0, 0.0, turn))
    assert flt.samples == (3, 3)
    left = flt.average().left
    assert left is not None
    c, s = math.cos(turn), math.sin(turn)

    def new(x: float, y: float) -> tuple[float, float]:
        return (c * (x - 4.0) + s * y, -s * (x - 4.0) + c * y)

    (x0, y0), (x1, y1) = new(-2.0, 1.4), new(6.0, 1.4)
    assert left.m == pytest.approx((y1 - y0) / (x1 - x0))
    assert left.y_at(x0) == pytest.approx(y0)
    assert (left.x_min_m, left.x_max_m) == pytest.approx((x0, x1))
    assert left.m == pytest.approx(-math.tan(turn))  # the wall at −30° to the new x axis
