"""LaserScanBoxFilter chain: keep a rectangle of the scan around the robot (§3.2.2, Fig. 3.2b).

Semantics of ROS laser_filters' ``LaserScanBoxFilter``: every valid beam
(range_min ≤ r < range_max) is projected into ``box_frame``; a beam whose point lies
strictly inside the box (min < p < max on x, y and z) gets range NaN, or, with
``invert``, a beam whose point lies outside it. Beams that do not project (inf, out of
range, already NaN) are left as they are. The output is still a scan.

Four boxes chained (front, behind, left, right) remove everything beyond a rectangle::

        y ▲   left box (y > 2.5)
          │ ┌───────────────┐
   behind │ │  kept region  │ front
  (x < −2)│ │   robot → x   │ (x > 6)
          │ └───────────────┘
          │   right box (y < −2.5)

The scan plane is z = 0 of ``box_frame`` (a planar robot: base_link and laser share it).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import replace

import numpy as np
from numpy.typing import NDArray

from vinenav.core.geometry import Pose2D
from vinenav.core.messages import LaserScan
from vinenav.perception.config import FAR_M, BoxFilterConfig
from vinenav.perception.errors import BoxFrameError

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]


def valid_beams(scan: LaserScan) -> BoolArray:
    """Beams laser_geometry projects: finite and range_min ≤ r < range_max."""
    r = scan.ranges
    lo, hi = scan.range_min_m, scan.range_max_m
    valid = r >= lo  # comparisons are False for NaN (and raise no warning)
    valid &= r < hi
    if not (math.isfinite(lo) and math.isfinite(hi)):  # else finite bounds exclude ±inf
        valid &= np.isfinite(r)
    return valid


def beam_points(scan: LaserScan, T_frame_laser: Pose2D) -> FloatArray:
    """Every beam's end point in the target frame, (n_beams, 2); invalid beams give NaN/inf."""
    trig = scan.beam_trig()
    c, s = math.cos(T_frame_laser.yaw_rad), math.sin(T_frame_laser.yaw_rad)
    r = scan.ranges
    with np.errstate(invalid="ignore"):
        lx = r * trig[0]
        ly = r * trig[1]
        out = np.empty((len(r), 2))
        out[:, 0] = T_frame_laser.x_m + c * lx - s * ly
        out[:, 1] = T_frame_laser.y_m + s * lx + c * ly
    return out


def in_box(points: FloatArray, box: BoxFilterConfig, z_m: float = 0.0) -> BoolArray:
    """laser_filters ``inBox``: strictly inside on every axis ((N, 2) points at height z_m).

    Bounds at ±``FAR_M`` (the configs' "unbounded") are not compared: no valid return
    lies that far.
    """
    with np.errstate(invalid="ignore"):
        inside = _inside_xy(points[:, 0], points[:, 1], box, z_m)
    if isinstance(inside, bool):
        return np.full(len(points), inside)
    return inside


def _inside_xy(x: FloatArray, y: FloatArray, box: BoxFilterConfig, z_m: float) -> BoolArray | bool:
    """:func:`in_box` on coordinate arrays; a bool when no bound of x or y is compared."""
    if not box.min_z < z_m < box.max_z:
        return False
    inside: BoolArray | bool = True
    for coord, lo, hi in ((x, box.min_x, box.max_x), (y, box.min_y, box.max_y)):
        if lo > -FAR_M:
            inside = coord > lo if inside is True else inside & (coord > lo)
        if hi < FAR_M:
            inside = coord < hi if inside is True else inside & (coord < hi)
    return inside


def chain_removes_xy(x: FloatArray, y: FloatArray, boxes: Sequence[BoxFilterConfig]) -> BoolArray:
    """Points (all of valid beams, box frame) that some box of the chain sets to NaN.

    A box sees only the beams the previous ones kept, but a beam it would remove and
    that was removed before stays removed: the chain removes the union of the boxes'
    removals, whatever their order.
    """
    removed: BoolArray | bool = False
    for box in boxes:  # a handful of boxes, each vectorised over beams
        inside = _inside_xy(x, y, box, 0.0)
        removes = (not inside if isinstance(inside, bool) else ~inside) if box.invert else inside
        if removes is True:
            return np.ones(len(x), dtype=bool)
        if removes is not False:
            removed = removes if removed is False else removed | removes
    if isinstance(removed, bool):
        return np.zeros(len(x), dtype=bool)
    return removed


def chain_removal_mask(
    points_in_box: FloatArray, valid: BoolArray, boxes: Sequence[BoxFilterConfig]
) -> BoolArray:
    """Beams the chain sets to NaN, each box seeing only the beams the previous ones kept."""
    with np.errstate(invalid="ignore"):
        return valid & chain_removes_xy(points_in_box[:, 0], points_in_box[:, 1], boxes)


def box_filter_chain(
    scan: LaserScan, T_box_laser: Pose2D, boxes: Sequence[BoxFilterConfig]
) -> LaserScan:
    """Apply the boxes in order (each sees the previous one's output); filtered beams = NaN.

    ``T_box_laser`` is the pose of the laser in the boxes' common ``box_frame``.
    """
    frames = {box.box_frame for box in boxes}
    if len(frames) > 1:
        raise BoxFrameError(f"boxes of one chain must share a box_frame, got {sorted(frames)}")
    if not boxes:
        return scan
    valid = valid_beams(scan)
    removed = chain_removal_mask(beam_points(scan, T_box_laser), valid, boxes)
    ranges = scan.ranges.copy()
    ranges[removed] = np.nan
    return replace(scan, ranges=ranges)


def box_filter(scan: LaserScan, T_box_laser: Pose2D, box: BoxFilterConfig) -> LaserScan:
    """One ``LaserScanBoxFilter``."""
    return box_filter_chain(scan, T_box_laser, (box,))
