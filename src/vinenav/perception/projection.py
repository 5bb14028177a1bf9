"""Projection of a (filtered) scan into the navigation frame (§3.2.2 Clustering).

The thesis projects the scan into the navigation frame (``map`` or ``local``) as a
PointCloud2; here the result is an (N, 2) array of the valid beams' end points. The
TF lookup ``T_frame_laser`` is done by the caller.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from vinenav.core.geometry import Pose2D
from vinenav.core.messages import LaserScan
from vinenav.perception.box_filter import beam_points, valid_beams

FloatArray = NDArray[np.float64]


def scan_to_points(scan: LaserScan, T_frame_laser: Pose2D) -> FloatArray:
    """(N, 2) end points of the valid beams (not NaN, not inf, in range) in the target frame."""
    return np.ascontiguousarray(beam_points(scan, T_frame_laser)[valid_beams(scan)])


def points_to_cloud(points: FloatArray, z_m: float = 0.0) -> FloatArray:
    """(N, 3) PointCloud2-style array of planar points at height ``z_m``."""
    out = np.empty((len(points), 3))
    out[:, :2] = points
    out[:, 2] = z_m
    return out


def transform_xy(pose: Pose2D, x: FloatArray, y: FloatArray) -> FloatArray:
    """(2, N) rows x, y of the points in the parent frame of ``pose``.

    The operations of :meth:`Pose2D.transform_points`, point by point and in the same order.
    """
    c, s = math.cos(pose.yaw_rad), math.sin(pose.yaw_rad)
    out = np.empty((2, len(x)))
    np.add(pose.x_m, c * x, out=out[0])
    out[0] -= s * y
    np.add(pose.y_m, s * x, out=out[1])
    out[1] += c * y
    return out
