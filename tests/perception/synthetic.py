"""Synthetic LiDAR scans of straight walls, for unit tests without the simulator.

Walls are horizontal lines y = c in the world frame between x0 and x1, made of
plant segments (canopy present where frac(x / spacing) < fill) so the scan sees gaps
and the walls behind them, like Fig. 3.2a.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from vinenav.core.geometry import Pose2D
from vinenav.core.messages import Header, LaserScan

FloatArray = NDArray[np.float64]

N_BEAMS = 1081
FOV_RAD = math.radians(270.0)


def wall_scan(
    pose_laser_in_world: Pose2D,
    walls_y_m: list[float],
    *,
    x0_m: float = 0.0,
    x1_m: float = 20.0,
    spacing_m: float = 1.0,
    fill: float = 0.7,
    noise_m: float = 0.01,
    max_range_m: float = 30.0,
    rng: np.random.Generator,
    stamp_s: float = 0.0,
) -> LaserScan:
    """A 270° / 1081-beam scan of the walls from a laser pose in the world frame."""
    angles = -0.5 * FOV_RAD + (FOV_RAD / (N_BEAMS - 1)) * np.arange(N_BEAMS)
    world_angles = angles + pose_laser_in_world.yaw_rad
    dx, dy = np.cos(world_angles), np.sin(world_angles)
    ranges = np.full(N_BEAMS, np.inf)
    with np.errstate(divide="ignore", invalid="ignore"):
        for c in walls_y_m:  # a handful of walls, vectorised over beams
            t = (c - pose_laser_in_world.y_m) / dy
            hx = pose_laser_in_world.x_m + t * dx
            phase = np.mod(hx / spacing_m, 1.0)
            hit = (t > 0.0) & (hx >= x0_m) & (hx <= x1_m) & (phase < fill)
            ranges = np.where(hit & (t < ranges), t, ranges)
    finite = np.isfinite(ranges)
    ranges[finite] += rng.normal(0.0, noise_m, int(finite.sum()))
    ranges[ranges > max_range_m] = np.inf
    return LaserScan(
        header=Header(stamp_s, "laser"),
        angle_min_rad=float(angles[0]),
        angle_max_rad=float(angles[-1]),
        angle_increment_rad=float(FOV_RAD / (N_BEAMS - 1)),
        time_increment_s=0.0,
        scan_time_s=0.1,
        range_min_m=0.02,
        range_max_m=max_range_m,
        ranges=ranges,
    )


def point_scan(points_in_laser: FloatArray, *, range_max_m: float = 30.0) -> LaserScan:
    """A scan whose beams hit exactly the given laser-frame points (one beam per point)."""
    pts = np.asarray(points_in_laser, dtype=np.float64)
    angles = np.arctan2(pts[:, 1], pts[:, 0])
    order = np.argsort(angles)
    inc = 1e-3
    # Re-grid: beam k at angle_min + k·inc; place each point on its own beam.
    angle_min = float(angles[order][0])
    idx = np.round((angles[order] - angle_min) / inc).astype(int)
    ranges = np.full(int(idx.max()) + 1, np.inf)
    ranges[idx] = np.hypot(pts[order, 0], pts[order, 1])
    return LaserScan(
        header=Header(0.0, "laser"),
        angle_min_rad=angle_min,
        angle_max_rad=angle_min + inc * (len(ranges) - 1),
        angle_increment_rad=inc,
        time_increment_s=0.0,
        scan_time_s=0.1,
        range_min_m=0.02,
        range_max_m=range_max_m,
        ranges=ranges,
    )


def two_wall_points(
    rng: np.random.Generator,
    *,
    n_left: int,
    n_right: int,
    separation_m: float,
    slope: float = 0.0,
    offset_m: float = 0.0,
    thickness_m: float = 0.1,
    length_m: float = 8.0,
) -> tuple[FloatArray, NDArray[np.int64]]:
    """Points of two parallel noisy walls y = slope·x + offset ± separation/2, and labels."""
    xs = rng.uniform(-0.25 * length_m, 0.75 * length_m, n_left + n_right)
    side = np.r_[np.ones(n_left), -np.ones(n_right)]
    ys = slope * xs + offset_m + side * 0.5 * separation_m
    ys += rng.normal(0.0, thickness_m, len(xs))
    labels = (side < 0).astype(np.int64)
    return np.column_stack([xs, ys]), labels
