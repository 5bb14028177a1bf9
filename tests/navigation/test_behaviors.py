"""Recovery behaviors: they complete in free space and stop before obstacles."""

from __future__ import annotations

import math

from vinenav.core.geometry import Pose2D
from vinenav.navigation.behaviors import BackUp, BehaviorState, DriveOnHeading, Spin, Wait
from vinenav.navigation.config import BehaviorConfig, CostmapConfig
from vinenav.navigation.costmap import LETHAL_OBSTACLE, Costmap2D, footprint_outline
from vinenav.navigation.errors import BehaviorErrorCode

CFG = BehaviorConfig()
OUTLINE = footprint_outline(CostmapConfig().footprint, 0.05)
DT = 0.05


def free_map() -> Costmap2D:
    return Costmap2D.empty("odom", -3.0, -3.0, 6.0, 6.0, 0.05)


def run_drive(behavior: DriveOnHeading, cm: Costmap2D, *, steps: int = 400) -> tuple[Pose2D, list]:
    pose, t, states = Pose2D(), 0.0, []
    for _ in range(steps):
        step = behavior.cycle(pose, t, cm, OUTLINE)
        states.append(step.state)
        if step.state is not BehaviorState.RUNNING:
            return pose, [*states, step]
        c, s = math.cos(pose.yaw_rad), math.sin(pose.yaw_rad)
        v = step.cmd.linear_x_mps
        pose = Pose2D(pose.x_m + v * DT * c, pose.y_m + v * DT * s, pose.yaw_rad)
        t += DT
    return pose, states


def test_backup_moves_back_the_distance() -> None:
    pose, trace = run_drive(BackUp(CFG, 0.30, 0.05, 10.0, 0.0), free_map())
    assert trace[-1].state is BehaviorState.SUCCEEDED
    assert -0.36 < pose.x_m <= -0.30


def test_drive_on_heading_stops_before_an_obstacle() -> None:
    cm = free_map()
    cm.costs[:, 75] = LETHAL_OBSTACLE  # wall at x = 0.75 m
    pose, trace = run_drive(DriveOnHeading(CFG, 2.0, 0.2, 30.0, 0.0), cm)
    assert trace[-1].state is BehaviorState.FAILED
    assert trace[-1].code is BehaviorErrorCode.COLLISION_AHEAD
    assert pose.x_m + 0.254 < 0.75  # the front never reached the wall


def test_drive_on_heading_times_out() -> None:
    _, trace = run_drive(DriveOnHeading(CFG, 2.0, 0.05, 5.0, 0.0), free_map())
    assert trace[-1].code is BehaviorErrorCode.TIMEOUT


def test_spin_turns_the_requested_angle() -> None:
    spin = Spin(CFG, 1.57, 10.0, 0.0)
    pose, t = Pose2D(), 0.0
    for _ in range(200):
        step = spin.cycle(pose, t, free_map(), OUTLINE)
        if step.state is not BehaviorState.RUNNING:
            break
        assert 0.4 <= step.cmd.angular_z_radps <= 1.0
        pose = Pose2D(0.0, 0.0, pose.yaw_rad + step.cmd.angular_z_radps * DT)
        t += DT
    assert step.state is BehaviorState.SUCCEEDED
    assert 1.57 <= pose.yaw_rad < 1.57 + 1.0 * DT + 1e-9


def test_spin_fails_when_the_footprint_would_sweep_an_obstacle() -> None:
    cm = free_map()
    cm.costs[60:63, 66:69] = LETHAL_OBSTACLE  # near the front-left corner at (0.3, 0.1)
    step = Spin(CFG, 1.57, 10.0, 0.0).cycle(Pose2D(), 0.0, cm, OUTLINE)
    assert step.code is BehaviorErrorCode.COLLISION_AHEAD
    assert step.cmd.angular_z_radps == 0.0


def test_wait_runs_for_its_duration() -> None:
    wait = Wait(5.0, 1.0)
    assert wait.cycle(5.9).state is BehaviorState.RUNNING
    assert wait.cycle(6.0).state is BehaviorState.SUCCEEDED


def test_projection_is_vectorised_over_the_lookahead() -> None:
    # a wall just beyond the remaining distance does not stop the behavior
    cm = free_map()
    cm.costs[:, 70] = LETHAL_OBSTACLE  # x = 0.5 m; front edge ends at 0.254 + 0.2
    _, trace = run_drive(DriveOnHeading(CFG, 0.2, 0.1, 10.0, 0.0), cm)
    assert trace[-1].state is BehaviorState.SUCCEEDED
