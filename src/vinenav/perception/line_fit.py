"""Wall lines and their left/right side (§3.2.2 Row Lines Approximation).

Each cluster gets y = m·x + q by ordinary least squares (y on x) in the navigation
frame, with the x extent [x_min, x_max] of its points (the thesis' line message).
That form, and a regression in y, only suit walls along the frame's x axis, so the
navigation frames are taken along the row (``local``, ``row``: a copy of the
robot's pose at each row entry); a cluster without x spread is not fitted.

A line is *left* when the point of it nearest the robot lies on the robot's left
(REP 103: y is left of forward), whatever the robot's heading in the frame.

Headings of lines are undirected: two lines at 89° and −89° are 2° apart
(:func:`line_angle_difference_rad`).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from vinenav.core.geometry import Pose2D
from vinenav.core.messages import RowLine

FloatArray = NDArray[np.float64]

#: Below this x spread (m²) the least-squares slope is meaningless.
_MIN_X_VARIANCE_M2 = 1e-12


def line_angle_difference_rad(a_rad: float, b_rad: float) -> float:
    """Angle (rad, in [0, π/2]) between two undirected lines of directions a and b."""
    d = math.fmod(abs(a_rad - b_rad), math.pi)
    return min(d, math.pi - d)


def signed_line_angle_rad(a_rad: float, b_rad: float) -> float:
    """Signed angle (rad, in [−π/2, π/2)) from undirected line b to undirected line a;
    its magnitude is :func:`line_angle_difference_rad`."""
    return (a_rad - b_rad + math.pi / 2.0) % math.pi - math.pi / 2.0


def fit_line(points: FloatArray) -> RowLine | None:
    """OLS fit y = m·x + q over (N, 2) points; None with < 2 points or no x spread."""
    pts = np.asarray(points, dtype=np.float64)
    if pts.ndim != 2 or pts.shape[1] != 2 or len(pts) < 2 or not np.all(np.isfinite(pts)):
        return None
    return fit_line_xy(np.ascontiguousarray(pts.T))


def fit_line_xy(xy: FloatArray) -> RowLine | None:
    """:func:`fit_line` on finite points given as a C-contiguous (2, N) array of x, y rows."""
    n = xy.shape[1]
    if n < 2:
        return None
    # float(sum) / n is what ndarray.mean computes; the sums of a C-contiguous array's
    # rows are each row's own sum; the ufunc reductions are what ndarray.sum/min/max
    # call, without their Python-level wrappers
    sum_x, sum_y = np.add.reduce(xy, axis=1).tolist()
    mx = sum_x / n
    my = sum_y / n
    x = xy[0]
    dx = x - mx
    sxx = float(dx.dot(dx))
    if sxx <= _MIN_X_VARIANCE_M2 * n:
        return None
    m = float(dx.dot(xy[1] - my)) / sxx
    x_min, x_max = float(np.minimum.reduce(x)), float(np.maximum.reduce(x))
    return RowLine(m=m, q_m=my - m * mx, x_min_m=x_min, x_max_m=x_max)


def signed_lateral_offset_m(line: RowLine, pose: Pose2D) -> float:
    """Signed distance from the robot to the line, + when the line is on the robot's left.

    The magnitude is the perpendicular distance; the sign is the side, in the robot's
    own axes, of the line's point nearest the robot (the foot of the perpendicular),
    so it holds at any robot heading in the frame. For a line crossing the robot's
    heading at a right angle the foot lies straight ahead and the side is undefined
    (reported +); such a line is no wall beside the robot.
    """
    norm = math.sqrt(1.0 + line.m * line.m)
    # unit normal (a, b) of m·x − y + q = 0 and the robot's signed distance along it
    a, b = line.m / norm, -1.0 / norm
    s = a * pose.x_m + b * pose.y_m + line.q_m / norm
    # robot → foot is −s·(a, b); its component on the robot's left axis (−sin ψ, cos ψ)
    side = -s * (-math.sin(pose.yaw_rad) * a + math.cos(pose.yaw_rad) * b)
    distance = abs(s)
    return math.copysign(distance, side) if side != 0.0 else distance


def perpendicular_distance_m(line: RowLine, x_m: float, y_m: float) -> float:
    """Distance (m) from (x_m, y_m) to the infinite line y = m·x + q."""
    return abs(line.m * x_m - y_m + line.q_m) / math.sqrt(1.0 + line.m * line.m)


def assign_sides(lines: list[RowLine], pose: Pose2D) -> tuple[RowLine | None, RowLine | None]:
    """(left, right) among the lines; with two lines on one side, the nearer one is kept."""
    left: RowLine | None = None
    right: RowLine | None = None
    left_d = right_d = math.inf
    for line in lines:
        offset = signed_lateral_offset_m(line, pose)
        if offset > 0.0 and offset < left_d:
            left, left_d = line, offset
        elif offset <= 0.0 and -offset < right_d:
            right, right_d = line, -offset
    return left, right
