"""Least-squares wall lines, undirected headings and the left/right side (§3.2.2)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vinenav.core.geometry import Pose2D
from vinenav.core.messages import RowLine
from vinenav.perception import assign_sides, fit_line, perpendicular_distance_m
from vinenav.perception.line_fit import (
    line_angle_difference_rad,
    signed_lateral_offset_m,
    signed_line_angle_rad,
)


@pytest.mark.parametrize(("m", "q"), [(0.0, 1.4), (0.2, -1.4), (-1.5, 3.0), (0.01, 0.0)])
def test_fit_recovers_exact_line(m: float, q: float) -> None:
    x = np.linspace(-2.0, 6.0, 50)
    line = fit_line(np.column_stack([x, m * x + q]))
    assert line is not None
    assert line.m == pytest.approx(m, abs=1e-12)
    assert line.q_m == pytest.approx(q, abs=1e-12)
    assert (line.x_min_m, line.x_max_m) == (-2.0, 6.0)


def test_fit_noisy_line_within_tolerance() -> None:
    rng = np.random.default_rng(1)
    x = rng.uniform(0.0, 8.0, 300)
    y = 0.05 * x - 1.4 + rng.normal(0.0, 0.05, 300)
    line = fit_line(np.column_stack([x, y]))
    assert line is not None
    assert line.m == pytest.approx(0.05, abs=0.005)
    assert line.q_m == pytest.approx(-1.4, abs=0.02)


@pytest.mark.parametrize(
    "points",
    [np.zeros((0, 2)), np.array([[1.0, 2.0]]), np.array([[1.0, 0.0], [1.0, 5.0], [1.0, 3.0]])],
)
def test_fit_degenerate_gives_none(points: np.ndarray) -> None:
    assert fit_line(points) is None


@pytest.mark.parametrize(
    ("pose", "left_q"),
    [
        (Pose2D(0.0, 0.0, 0.0), 1.4),  # facing +x: +y wall is left
        (Pose2D(3.0, 0.0, math.pi), -1.4),  # facing −x: −y wall is left
        (Pose2D(0.0, 1.0, 0.1), 1.4),  # off-centre, still between the walls
    ],
)
def test_left_is_plus_y_of_the_robot(pose: Pose2D, left_q: float) -> None:
    a = RowLine(0.0, 1.4, 0.0, 5.0)
    b = RowLine(0.0, -1.4, 0.0, 5.0)
    left, right = assign_sides([a, b], pose)
    assert left is not None
    assert right is not None
    assert left.q_m == left_q
    assert right.q_m == -left_q


def test_two_lines_on_one_side_keep_the_nearer() -> None:
    near = RowLine(0.0, 1.4, 0.0, 5.0)
    far = RowLine(0.0, 4.2, 0.0, 5.0)
    left, right = assign_sides([far, near], Pose2D())
    assert left == near
    assert right is None


def test_perpendicular_distance_of_a_sloped_line() -> None:
    line = RowLine(1.0, 0.0, 0.0, 1.0)  # y = x
    assert perpendicular_distance_m(line, 1.0, 0.0) == pytest.approx(math.sqrt(0.5))


@pytest.mark.parametrize(
    ("a_deg", "b_deg", "diff_deg"),
    [
        (0.0, 10.0, 10.0),
        (89.0, -89.0, 2.0),
        (170.0, -5.0, 5.0),
        (45.0, 135.0, 90.0),
        (0.0, 180.0, 0.0),
    ],
)
def test_line_angles_are_undirected(a_deg: float, b_deg: float, diff_deg: float) -> None:
    got = line_angle_difference_rad(math.radians(a_deg), math.radians(b_deg))
    assert got == pytest.approx(math.radians(diff_deg), abs=1e-12)


@pytest.mark.parametrize("heading_deg", [0.0, 30.0, 75.0, 100.0, 135.0, 180.0, 215.0, 250.0, 300.0])
@pytest.mark.parametrize("tilt_deg", [0.0, 12.0, -12.0])
def test_left_is_the_robots_left_at_any_heading(heading_deg: float, tilt_deg: float) -> None:
    # Two walls crossing the robot's left axis 1.2 m to its left and 1.6 m to its
    # right, tilted against its heading: the sides come from the robot's own axes
    # (a wall at 88° beside a robot heading 100°, on the other side of the frame's
    # y axis: reading the side from the wall's y at the robot's x, times
    # cos(heading), gets it wrong).
    psi = math.radians(heading_deg)
    tilt = math.radians(tilt_deg)
    robot = Pose2D(3.0, -2.0, psi)
    n = (-math.sin(psi), math.cos(psi))  # the robot's left
    walls = {}
    for name, offset in (("left", 1.2), ("right", -1.6)):
        px, py = robot.x_m + offset * n[0], robot.y_m + offset * n[1]
        d = (math.cos(psi + tilt), math.sin(psi + tilt))
        line = fit_line(np.array([[px, py], [px + d[0], py + d[1]]]))
        assert line is not None
        walls[name] = line
    left, right = assign_sides([walls["right"], walls["left"]], robot)
    assert (left, right) == (walls["left"], walls["right"])
    c = math.cos(tilt)  # distance to a line through the probe point, tilted by `tilt`
    assert signed_lateral_offset_m(walls["left"], robot) == pytest.approx(1.2 * c)
    assert signed_lateral_offset_m(walls["right"], robot) == pytest.approx(-1.6 * c)


@pytest.mark.parametrize(
    ("a_deg", "b_deg", "signed_deg"),
    [
        (10.0, 0.0, 10.0),
        (0.0, 10.0, -10.0),
        (175.0, -5.0, 0.0),
        (-85.0, 85.0, 10.0),
        (95.0, 0.0, -85.0),
    ],
)
def test_signed_line_angle_wraps_undirected_lines(
    a_deg: float, b_deg: float, signed_deg: float
) -> None:
    a, b = math.radians(a_deg), math.radians(b_deg)
    got = signed_line_angle_rad(a, b)
    assert got == pytest.approx(math.radians(signed_deg), abs=1e-12)
    assert abs(got) == pytest.approx(line_angle_difference_rad(a, b), abs=1e-12)
