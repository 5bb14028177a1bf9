"""The trajectory figure's estimated path (evaluation/trajectory_plot.py)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vinenav.core.geometry import Pose2D
from vinenav.evaluation.trajectory_plot import _estimate_to_draw
from vinenav.mission.record import RunRecord


def _record(algorithm: str, true_pose: np.ndarray, est_pose: np.ndarray) -> RunRecord:
    n = len(true_pose)
    return RunRecord(
        algorithm=algorithm,
        scenario="standard",
        world="w",
        seed=0,
        rows_target=1,
        t_s=np.arange(n, dtype=np.float64),
        true_pose=true_pose,
        est_pose=est_pose,
        mode=np.array(["inrow"] * n),
    )


def test_an_odometry_estimate_is_drawn_from_the_true_start() -> None:
    # the robot starts at (3, 1) heading 30° and drives 4 m straight; its odometry
    # starts at (0, 0, 0) and reads the same 4 m (then a NaN sample, a lost TF)
    start = Pose2D(3.0, 1.0, math.radians(30.0))
    along = np.linspace(0.0, 4.0, 5)
    true_xy = start.transform_points(np.column_stack([along, np.zeros(5)]))
    true_pose = np.column_stack([true_xy, np.full(5, start.yaw_rad)])
    est_pose = np.column_stack([along, np.zeros(5), np.zeros(5)])
    est_pose[2] = np.nan
    for algorithm in ("lidar", "hybrid"):
        xy, label = _estimate_to_draw(_record(algorithm, true_pose, est_pose))
        assert label == "estimated (odometry, from the true start)"
        keep = [0, 1, 3, 4]
        assert xy[keep] == pytest.approx(true_xy[keep], abs=1e-12)
        assert np.isnan(xy[2]).all()
    # the baseline's map holds GNSS: drawn as recorded
    xy, label = _estimate_to_draw(_record("gnss", true_pose, est_pose))
    assert label == "estimated (map)"
    assert np.array_equal(xy, est_pose[:, :2], equal_nan=True)
