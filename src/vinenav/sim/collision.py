"""Footprint–circle contact: the Jackal's rectangle against the world's circles.

A circle (centre ``q`` in base_link, radius ``r``) touches the rectangle
``|x| ≤ a, |y| ≤ b`` iff the distance from ``q`` to the rectangle is at most ``r``::

    dx = max(|q_x| − a, 0),  dy = max(|q_y| − b, 0),  contact ⇔ dx² + dy² ≤ r²

Exact and vectorised over the candidates a :class:`CircleGrid` query returns.
"""

from __future__ import annotations

import math

import numpy as np

from vinenav.core.geometry import FloatArray, Pose2D
from vinenav.sim.spatial import CircleGrid


def rectangle_clearance_m(
    circles: FloatArray, pose: Pose2D, half_length_m: float, half_width_m: float
) -> FloatArray:
    """Signed clearance (m) of each circle from the rectangle at ``pose``; ≤ 0 is contact.

    Inside the rectangle the clearance is −r (the exact depth is not needed).
    """
    c, s = math.cos(pose.yaw_rad), math.sin(pose.yaw_rad)
    rx = circles[:, 0] - pose.x_m
    ry = circles[:, 1] - pose.y_m
    qx = c * rx + s * ry
    qy = -s * rx + c * ry
    dx = np.maximum(np.abs(qx) - half_length_m, 0.0)
    dy = np.maximum(np.abs(qy) - half_width_m, 0.0)
    return np.asarray(np.hypot(dx, dy) - circles[:, 2])


class FootprintChecker:
    """Which circles touch the robot's footprint at a pose.

    Two-level prefilter: a :class:`CircleGrid` query gathers the circles within
    ``margin_m`` of the footprint's circumcircle around a reference position; that
    short list serves every check until the robot has moved ``margin_m`` away from
    the reference (a Verlet list), then it is rebuilt. While the robot stays closer
    to the reference than the list's smallest clearance, no contact is possible and
    the exact test is skipped.
    """

    def __init__(
        self, circles: FloatArray, length_m: float, width_m: float, *, margin_m: float = 1.0
    ) -> None:
        self.circles = np.asarray(circles, dtype=np.float64).reshape(-1, 3)
        self.half_length_m = length_m / 2.0
        self.half_width_m = width_m / 2.0
        self.margin_m = margin_m
        self._reach_m = math.hypot(self.half_length_m, self.half_width_m)
        self._grid = CircleGrid(self.circles, cell_m=1.0)
        self._ref: tuple[float, float] | None = None
        self._near = np.zeros(0, dtype=np.int64)
        self._near_circles = np.zeros((0, 3))
        self._safe_m = -1.0

    def _refresh(self, x_m: float, y_m: float) -> None:
        r = self._reach_m + self.margin_m
        cand = self._grid.query(x_m - r, y_m - r, x_m + r, y_m + r)
        c = self.circles[cand]
        gap = np.hypot(c[:, 0] - x_m, c[:, 1] - y_m) - c[:, 2]
        close = gap <= r
        self._near = cand[close]
        self._near_circles = c[close]
        self._ref = (x_m, y_m)
        self._safe_m = float(gap[close].min()) - self._reach_m if np.any(close) else self.margin_m

    def contacts(self, pose: Pose2D) -> tuple[np.ndarray, FloatArray]:
        """Indices of the circles in contact at ``pose`` and their clearances (≤ 0)."""
        ref = self._ref
        moved = math.inf if ref is None else math.hypot(pose.x_m - ref[0], pose.y_m - ref[1])
        if moved > self.margin_m:
            self._refresh(pose.x_m, pose.y_m)
            moved = 0.0
        if len(self._near) == 0 or moved < self._safe_m:
            return self._near[:0], np.zeros(0)
        clearance = rectangle_clearance_m(
            self._near_circles, pose, self.half_length_m, self.half_width_m
        )
        touching = clearance <= 0.0
        return self._near[touching], clearance[touching]
