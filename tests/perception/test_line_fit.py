"""Least-squares wall lines and the left/right assignment (§3.2.2)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vinenav.core.geometry import Pose2D
from vinenav.core.messages import RowLine
from vinenav.perception import assign_sides, fit_line, perpendicular_distance_m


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
