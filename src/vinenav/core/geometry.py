"""SE(2) geometry: poses, composition, inverse, vectorised point transforms.

A :class:`Pose2D` ``T_a_b`` is the pose of frame ``b`` expressed in frame ``a``; it
maps points from ``b`` to ``a``::

    p_a = T_a_b.transform_points(p_b)
    T_a_c = T_a_b.compose(T_b_c)

Angles are radians, wrapped to [-π, π).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import overload

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


@overload
def wrap_angle(angle_rad: float) -> float: ...
@overload
def wrap_angle(angle_rad: FloatArray) -> FloatArray: ...
def wrap_angle(angle_rad: float | FloatArray) -> float | FloatArray:
    """Wrap an angle (or an array of angles) to [-π, π)."""
    if isinstance(angle_rad, np.ndarray):
        return np.mod(angle_rad + np.pi, 2.0 * np.pi) - np.pi
    return (float(angle_rad) + math.pi) % (2.0 * math.pi) - math.pi


@dataclass(frozen=True, slots=True)
class Pose2D:
    """A rigid transform in the plane: translation (m) and heading (rad)."""

    x_m: float = 0.0
    y_m: float = 0.0
    yaw_rad: float = 0.0

    def compose(self, other: Pose2D) -> Pose2D:
        """Return ``self ∘ other`` (apply ``other`` first, then ``self``)."""
        c, s = math.cos(self.yaw_rad), math.sin(self.yaw_rad)
        return Pose2D(
            self.x_m + c * other.x_m - s * other.y_m,
            self.y_m + s * other.x_m + c * other.y_m,
            wrap_angle(self.yaw_rad + other.yaw_rad),
        )

    def __matmul__(self, other: Pose2D) -> Pose2D:
        return self.compose(other)

    def inverse(self) -> Pose2D:
        """Return the inverse transform."""
        c, s = math.cos(self.yaw_rad), math.sin(self.yaw_rad)
        return Pose2D(
            -c * self.x_m - s * self.y_m,
            s * self.x_m - c * self.y_m,
            wrap_angle(-self.yaw_rad),
        )

    def transform_point(self, x_m: float, y_m: float) -> tuple[float, float]:
        """Map one point from the child frame into the parent frame."""
        c, s = math.cos(self.yaw_rad), math.sin(self.yaw_rad)
        return self.x_m + c * x_m - s * y_m, self.y_m + s * x_m + c * y_m

    def transform_points(self, points: FloatArray) -> FloatArray:
        """Map an (N, 2) or (N, ≥2) array of points into the parent frame.

        Columns beyond the first two (e.g. z) are copied unchanged.
        """
        pts = np.asarray(points, dtype=np.float64)
        c, s = math.cos(self.yaw_rad), math.sin(self.yaw_rad)
        out = pts.copy()
        out[:, 0] = self.x_m + c * pts[:, 0] - s * pts[:, 1]
        out[:, 1] = self.y_m + s * pts[:, 0] + c * pts[:, 1]
        return out

    def as_matrix(self) -> FloatArray:
        """Return the 3×3 homogeneous matrix."""
        c, s = math.cos(self.yaw_rad), math.sin(self.yaw_rad)
        return np.array([[c, -s, self.x_m], [s, c, self.y_m], [0.0, 0.0, 1.0]])

    @staticmethod
    def from_matrix(matrix: FloatArray) -> Pose2D:
        """Build a pose from a 3×3 homogeneous matrix."""
        return Pose2D(
            float(matrix[0, 2]),
            float(matrix[1, 2]),
            wrap_angle(math.atan2(float(matrix[1, 0]), float(matrix[0, 0]))),
        )

    def distance_to(self, other: Pose2D) -> float:
        """Euclidean distance between the two positions (m)."""
        return math.hypot(other.x_m - self.x_m, other.y_m - self.y_m)

    def is_finite(self) -> bool:
        """True when every component is a finite number."""
        return math.isfinite(self.x_m) and math.isfinite(self.y_m) and math.isfinite(self.yaw_rad)
