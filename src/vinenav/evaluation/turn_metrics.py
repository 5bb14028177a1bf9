"""Headland turn metrics (issue 11): one entry per end-row turn of the true path.

A turn from row k to row k+1 runs from the last sample inside row k (before the
robot first enters row k+1) to the first sample inside row k+1; a run that ends
after leaving row k without reaching row k+1 has an incomplete last turn
(``completed: false``). Per turn:

- ``time_s``, ``path_m``: duration and true path length;
- ``max_excursion_m``: how far beyond row k's end the robot went, along the rows
  (:meth:`~vinenav.world.truth.FieldTruth.beyond_row_end_m`);
- ``min_clearance_m``: the least distance between the robot's footprint and any
  circle of the world (plant, post, obstacle) during the turn;
- ``inside_headland``: the whole turn stayed in the allowed area and within the
  headland (excursion ≤ ``headland_m``);
- ``heading_reversals``: how often the heading changed its sense of rotation by more
  than ``heading_reversal_threshold_rad`` (a clean U-turn has 0; an overshoot that
  turns back, or chattering in place, counts); ``rotation_deg``: total absolute
  rotation (a U-turn is 180°, each loop adds 360°) and ``loops``: the full turns
  beyond the net change of heading.
"""

from __future__ import annotations

import itertools
import math
from typing import Any

import numpy as np
from scipy.spatial import cKDTree

from vinenav.core.geometry import FloatArray
from vinenav.mission.record import RunRecord
from vinenav.sim.config import RobotConfig
from vinenav.world.model import Row
from vinenav.world.truth import FieldTruth, IntArray


def heading_reversals(yaw_rad: FloatArray, threshold_rad: float) -> int:
    """Changes of the sense of rotation of a heading sequence, with hysteresis ``threshold_rad``."""
    if len(yaw_rad) < 2:
        return 0
    theta = np.unwrap(np.asarray(yaw_rad, dtype=np.float64))
    sense = 0  # +1 turning left, −1 right, 0 not yet moved beyond the threshold
    extreme = float(theta[0])  # the farthest heading reached in the current sense
    reversals = 0
    for value in theta[1:].tolist():
        if sense == 0:
            if abs(value - extreme) > threshold_rad:
                sense = 1 if value > extreme else -1
                extreme = value
            continue
        if (value - extreme) * sense > 0.0:
            extreme = value
        elif abs(value - extreme) > threshold_rad:
            reversals += 1
            sense = -sense
            extreme = value
    return reversals


def _path_m(xy: FloatArray) -> float:
    if len(xy) < 2:
        return 0.0
    d = np.diff(xy, axis=0)
    return float(np.sum(np.hypot(d[:, 0], d[:, 1])))


class _Clearance:
    """Footprint-to-circle clearance along a path, circles prefiltered with a k-d tree."""

    def __init__(self, circles: FloatArray, robot: RobotConfig) -> None:
        self.circles = circles
        self.half_l = robot.footprint_length_m / 2.0
        self.half_w = robot.footprint_width_m / 2.0
        self.reach = math.hypot(self.half_l, self.half_w)
        self.tree = cKDTree(circles[:, :2]) if len(circles) else None
        self.r_max = float(circles[:, 2].max()) if len(circles) else 0.0

    def min_m(self, poses: FloatArray, search_m: float = 3.0) -> float | None:
        """Least clearance (m) over ``poses`` (N, 3); None when no circle is within reach."""
        if self.tree is None or len(poses) == 0:
            return None
        near = self.tree.query_ball_point(poses[:, :2], self.reach + self.r_max + search_m)
        counts = np.fromiter((len(a) for a in near), dtype=np.int64, count=len(near))
        if counts.sum() == 0:
            return None
        circle = np.concatenate([np.asarray(a, dtype=np.int64) for a in near])
        p = np.repeat(poses, counts, axis=0)
        c = self.circles[circle]
        # rectangle_clearance_m for one (pose, circle) pair per row.
        cos, sin = np.cos(p[:, 2]), np.sin(p[:, 2])
        rx, ry = c[:, 0] - p[:, 0], c[:, 1] - p[:, 1]
        dx = np.maximum(np.abs(cos * rx + sin * ry) - self.half_l, 0.0)
        dy = np.maximum(np.abs(-sin * rx + cos * ry) - self.half_w, 0.0)
        return float(np.min(np.hypot(dx, dy) - c[:, 2]))


def turn_metrics(
    record: RunRecord,
    truth: FieldTruth,
    targets: list[Row],
    row_of: IntArray,
    *,
    reversal_threshold_rad: float,
    robot: RobotConfig,
) -> list[dict[str, Any]]:
    """The ``turns`` list of ``metrics.json`` (see the module docstring)."""
    pose = record.true_pose
    n = len(record)
    clearance = _Clearance(np.asarray(truth.world.circles), robot)
    out: list[dict[str, Any]] = []
    start = 0
    for row, nxt in itertools.pairwise(targets):
        in_row = np.flatnonzero(row_of[start:] == row.index) + start
        if len(in_row) == 0:
            break
        later = np.flatnonzero(row_of[in_row[0] :] == nxt.index) + in_row[0]
        completed = len(later) > 0
        end = int(later[0]) if completed else n - 1
        before = in_row[in_row < end] if completed else in_row
        i0 = int(before[-1])
        if not completed and i0 >= n - 1:
            break
        seg = pose[i0 : end + 1]
        loc = truth.locate(seg[:, :2])
        beyond = truth.beyond_row_end_m(row, loc)
        excursion = float(beyond.max())
        yaw = np.unwrap(seg[:, 2])
        rotation_deg = float(np.degrees(np.sum(np.abs(np.diff(yaw)))))
        net_deg = float(np.degrees(yaw[-1] - yaw[0]))
        out.append(
            {
                "from_row": row.index,
                "to_row": nxt.index,
                "completed": completed,
                "time_s": float(record.t_s[end] - record.t_s[i0]),
                "path_m": _path_m(seg[:, :2]),
                "max_excursion_m": excursion,
                "min_clearance_m": clearance.min_m(seg),
                "inside_headland": bool(
                    np.all(truth.allowed(loc)) and excursion <= truth.headland_m
                ),
                "heading_reversals": heading_reversals(seg[:, 2], reversal_threshold_rad),
                "rotation_deg": rotation_deg,
                "loops": max(0, round((rotation_deg - abs(net_deg)) / 360.0)),
            }
        )
        if not completed:
            break
        start = end
    return out
