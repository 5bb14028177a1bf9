"""Regulated Pure Pursuit against Nav2 Humble 1.1.20's ``test_regulated_pp.cpp``:
``rotateTests`` (the slow-down clamp) and the ``TransformGlobalPlanTest`` cases, with
Nav2's ``path_utils`` path generators re-expressed.

Nav2's "costmap of N" is N metres wide, so its extent is N / 2 m.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from vinenav.core.geometry import Pose2D
from vinenav.core.messages import Twist
from vinenav.navigation.config import RegulatedPurePursuitConfig
from vinenav.navigation.costmap import Costmap2D, footprint_outline
from vinenav.navigation.errors import ControllerError, ControllerErrorCode
from vinenav.navigation.rpp import (
    RegulatedPurePursuit,
    costmap_max_extent_m,
    rotate_to_heading,
    transform_global_plan,
)

CONTROL_DURATION_S = 1.0 / 20.0  # controller_frequency 20 Hz


@pytest.mark.parametrize(
    ("angle", "current", "expected"),
    [
        (0.4, 1.75, 1.6),  # hit the slow-down limit sqrt(2 * 3.2 * 0.4)
        (-0.4, -1.75, -1.6),
        (0.4, 0.0, 0.16),  # kinematic clamping: accelerating from rest
        (0.4, 1.0, 1.16),
        (-0.4, 1.0, 0.84),  # decelerating
    ],
)
def test_rotate_tests(angle: float, current: float, expected: float) -> None:
    cfg = RegulatedPurePursuitConfig()
    got = rotate_to_heading(angle, current, CONTROL_DURATION_S, cfg)
    assert got == pytest.approx(expected, abs=0.01 if abs(expected) < 1.5 else 1e-12)


def generate_path(spacing: float, *segments: tuple[str, float]) -> np.ndarray:
    """Nav2 ``path_utils::generate_path`` from (0, 0, 0): ("straight", length) or
    ("arc", radians) with radius 1 / 2 as given by ("arc2", radians)."""
    poses = [(0.0, 0.0, 0.0)]
    for kind, value in segments:
        if kind == "straight":
            steps = [(spacing, 0.0)] * math.floor(value / spacing)
        else:
            radius, radians = (1.0, value) if kind == "arc" else (2.0, value)
            n = math.floor(radius * abs(radians) / spacing)
            dtheta = radians / n
            steps = [(2.0 * radius * math.sin(abs(dtheta) / 2.0), dtheta)] * n
        for chord, dtheta in steps:
            x, y, yaw = poses[-1]
            poses.append((x + chord * math.cos(yaw), y + chord * math.sin(yaw), yaw + dtheta))
    return np.array(poses)


def _transform(
    path: np.ndarray, robot: tuple[float, float], costmap_m: float, search_m: float
) -> np.ndarray:
    _, local = transform_global_plan(
        path, Pose2D(*robot, 0.0), search_dist_m=search_m, max_extent_m=costmap_m / 2.0
    )
    return local


def test_no_pruning_on_large_costmap() -> None:
    circle = generate_path(0.1, ("arc", 2 * math.pi))
    local = _transform(circle, (-0.1, 0.0), 100.0, 5.0)
    assert len(local) == len(circle)  # nor does it skip to the end (also near the robot)


def test_transform_start_selection() -> None:
    circle = generate_path(0.1, ("arc2", 2 * math.pi))
    local = _transform(circle, (0.0, 4.0), 100.0, 10.0)
    assert abs(len(local) - len(circle) // 2) <= 1
    assert np.hypot(*local[0, :2]) < 0.5


def test_all_poses_outside_of_costmap() -> None:
    circle = generate_path(0.1, ("arc2", 2 * math.pi))
    with pytest.raises(ControllerError) as err:
        _transform(circle, (1000.0, 1000.0), 10.0, 10.0)
    assert err.value.code is ControllerErrorCode.INVALID_PATH


def test_good_circle_shortcut() -> None:
    circle = generate_path(0.1, ("arc2", 2 * math.pi))
    local = _transform(circle, (-0.1, 0.0), 100.0, 15.0)
    assert len(local) <= 2
    assert np.hypot(*local[0, :2]) < 0.5


def test_costmap_pruning() -> None:
    straight = generate_path(1.0, ("straight", 100.0))
    local = _transform(straight, (-0.1, 0.0), 20.0, 10.0)
    assert abs(len(local) - 10) <= 1
    assert np.hypot(*local[0, :2]) < 0.5


def test_prune_after_leaving_costmap() -> None:
    there_and_back = generate_path(1.0, ("straight", 100.0), ("arc", math.pi), ("straight", 100.0))
    local = _transform(there_and_back, (-0.1, 0.0), 20.0, 10.0)
    assert abs(len(local) - 10) <= 1  # the way back, inside again, is not kept
    assert np.hypot(*local[0, :2]) < 0.5


def test_follow_path_fails_when_no_pose_lies_in_the_local_costmap() -> None:
    """Far from its whole path the robot does not drive toward it: INVALID_PATH."""
    costmap = Costmap2D.empty("odom", -3.0, -3.0, 6.0, 6.0, 0.05)
    assert costmap_max_extent_m(costmap) == pytest.approx(3.0)
    rpp = RegulatedPurePursuit(RegulatedPurePursuitConfig(), xy_goal_tolerance_m=0.25)
    rpp.set_plan(np.array([[5.0 + 0.1 * i, 0.0, 0.0] for i in range(30)]))
    outline = footprint_outline(((0.25, 0.2), (0.25, -0.2), (-0.25, -0.2), (-0.25, 0.2)), 0.05)
    with pytest.raises(ControllerError) as err:
        rpp.compute_velocity_commands(
            Pose2D(),
            Pose2D(),
            Twist(),
            costmap,
            outline_m=outline,
            inscribed_radius_m=0.2,
            control_duration_s=CONTROL_DURATION_S,
        )
    assert err.value.code is ControllerErrorCode.INVALID_PATH
    rpp.set_plan(np.array([[2.5 + 0.1 * i, 0.0, 0.0] for i in range(30)]))  # 2.5 m: inside
    cmd = rpp.compute_velocity_commands(
        Pose2D(),
        Pose2D(),
        Twist(),
        costmap,
        outline_m=outline,
        inscribed_radius_m=0.2,
        control_duration_s=CONTROL_DURATION_S,
    )
    assert cmd.linear_x_mps > 0.0


def test_a_dense_plan_is_cut_at_its_first_pose_outside_the_costmap() -> None:
    # poses every 0.01 m: pose k is 0.01·k + 0.1 m from the robot, the first beyond
    # the costmap's 10 m half side is k = 991, far past the first few hundred poses
    dense = generate_path(0.01, ("straight", 30.0), ("arc", math.pi), ("straight", 30.0))
    local = _transform(dense, (-0.1, 0.0), 20.0, 1.0)
    assert len(local) == 991
    assert local[-1, 0] == pytest.approx(9.9 + 0.1, abs=1e-9)
