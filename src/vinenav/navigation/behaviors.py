"""Recovery behaviors (nav2_behaviors, Humble): Spin, DriveOnHeading, BackUp, Wait,
AssistedTeleop.

Each behavior is a small state machine stepped once per NavBT tick with the robot
pose in the local costmap frame; it returns the command and whether it is still
running. Before every command, the motion of the next ``simulate_ahead_time``
(stepped at ``cycle_frequency_hz``, and never beyond what is left to do) is checked
on the local costmap: a footprint pose that meets a lethal cell, or leaves the map,
stops the robot and fails the behavior with ``COLLISION_AHEAD``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum

import numpy as np
from numpy.typing import NDArray

from vinenav.core.geometry import Pose2D, wrap_angle
from vinenav.core.messages import Twist
from vinenav.navigation.config import BehaviorConfig
from vinenav.navigation.costmap import LETHAL_OBSTACLE, Costmap2D, footprint_cost
from vinenav.navigation.errors import BehaviorErrorCode

FloatArray = NDArray[np.float64]
STOP = Twist()


class BehaviorState(Enum):
    """Outcome of one behavior cycle."""

    RUNNING = "running"
    """Still working: send the command."""
    SUCCEEDED = "succeeded"
    """Done: the robot is stopped."""
    FAILED = "failed"
    """Gave up (``code`` says why): the robot is stopped."""


@dataclass(frozen=True, slots=True)
class BehaviorStep:
    """The command of one cycle and the behavior's state after it."""

    cmd: Twist
    state: BehaviorState
    code: BehaviorErrorCode = BehaviorErrorCode.NONE
    message: str = ""


def poses_collision_free(costmap: Costmap2D, outline_m: FloatArray, poses: FloatArray) -> bool:
    """True if no footprint pose meets a lethal cell or leaves the map."""
    if len(poses) == 0:
        return True
    return bool((footprint_cost(costmap, outline_m, poses) < LETHAL_OBSTACLE).all())


def _failed(code: BehaviorErrorCode, message: str) -> BehaviorStep:
    return BehaviorStep(STOP, BehaviorState.FAILED, code, message)


class Spin:
    """Rotate in place by ``spin_dist_rad`` (sign = direction)."""

    def __init__(
        self, config: BehaviorConfig, spin_dist_rad: float, time_allowance_s: float, now_s: float
    ) -> None:
        self.config = config
        self.cmd_yaw_rad = spin_dist_rad
        self.end_s = now_s + time_allowance_s
        self.time_allowance_s = time_allowance_s
        self.relative_yaw_rad = 0.0
        self._prev_yaw: float | None = None

    def cycle(
        self, pose: Pose2D, now_s: float, costmap: Costmap2D, outline_m: FloatArray
    ) -> BehaviorStep:
        """One step: integrate the yaw turned so far, command the remaining turn."""
        cfg = self.config
        if self.time_allowance_s > 0.0 and now_s > self.end_s:
            return _failed(BehaviorErrorCode.TIMEOUT, "Spin exceeded its time allowance")
        if self._prev_yaw is not None:
            self.relative_yaw_rad += wrap_angle(pose.yaw_rad - self._prev_yaw)
        self._prev_yaw = pose.yaw_rad
        remaining = abs(self.cmd_yaw_rad) - abs(self.relative_yaw_rad)
        if remaining < 1e-6:
            return BehaviorStep(STOP, BehaviorState.SUCCEEDED)
        vel = math.sqrt(2.0 * cfg.rotational_acc_lim * remaining)
        vel = min(max(vel, cfg.min_rotational_vel), cfg.max_rotational_vel)
        cmd = Twist(angular_z_radps=math.copysign(vel, self.cmd_yaw_rad))
        k = np.arange(round(cfg.cycle_frequency_hz * cfg.simulate_ahead_time), dtype=np.float64)
        change = cmd.angular_z_radps * k / cfg.cycle_frequency_hz
        change = change[np.abs(change) < remaining]
        poses = np.column_stack(
            [np.full(len(change), pose.x_m), np.full(len(change), pose.y_m), pose.yaw_rad + change]
        )
        if not poses_collision_free(costmap, outline_m, poses):
            return _failed(BehaviorErrorCode.COLLISION_AHEAD, "Collision Ahead - Exiting Spin")
        return BehaviorStep(cmd, BehaviorState.RUNNING)


class DriveOnHeading:
    """Drive straight ``distance_m`` at ``speed_mps`` (negative speed: backwards)."""

    NAME = "DriveOnHeading"

    def __init__(
        self,
        config: BehaviorConfig,
        distance_m: float,
        speed_mps: float,
        time_allowance_s: float,
        now_s: float,
    ) -> None:
        self.config = config
        self.distance_m = abs(distance_m)
        self.speed_mps = speed_mps
        self.end_s = now_s + time_allowance_s
        self.time_allowance_s = time_allowance_s
        self._start: Pose2D | None = None
        self._invalid = distance_m == 0.0 or speed_mps == 0.0

    def cycle(
        self, pose: Pose2D, now_s: float, costmap: Costmap2D, outline_m: FloatArray
    ) -> BehaviorStep:
        """One step: stop after the distance, fail on timeout or a collision ahead."""
        cfg = self.config
        if self._invalid:
            return _failed(BehaviorErrorCode.INVALID_INPUT, f"{self.NAME}: zero distance or speed")
        if self._start is None:
            self._start = pose
        if self.time_allowance_s > 0.0 and now_s > self.end_s:
            return _failed(BehaviorErrorCode.TIMEOUT, f"{self.NAME} exceeded its time allowance")
        travelled = pose.distance_to(self._start)
        if travelled >= self.distance_m:
            return BehaviorStep(STOP, BehaviorState.SUCCEEDED)
        cmd = Twist(linear_x_mps=self.speed_mps)
        k = np.arange(round(cfg.cycle_frequency_hz * cfg.simulate_ahead_time), dtype=np.float64)
        change = self.speed_mps * k / cfg.cycle_frequency_hz
        change = change[np.abs(change) < self.distance_m - travelled]
        poses = np.column_stack(
            [
                pose.x_m + change * math.cos(pose.yaw_rad),
                pose.y_m + change * math.sin(pose.yaw_rad),
                np.full(len(change), pose.yaw_rad),
            ]
        )
        if not poses_collision_free(costmap, outline_m, poses):
            return _failed(
                BehaviorErrorCode.COLLISION_AHEAD, f"Collision Ahead - Exiting {self.NAME}"
            )
        return BehaviorStep(cmd, BehaviorState.RUNNING)


class BackUp(DriveOnHeading):
    """DriveOnHeading backwards: ``backup_dist`` at ``−|backup_speed|``."""

    NAME = "BackUp"

    def __init__(
        self,
        config: BehaviorConfig,
        backup_dist_m: float,
        backup_speed_mps: float,
        time_allowance_s: float,
        now_s: float,
    ) -> None:
        super().__init__(config, backup_dist_m, -abs(backup_speed_mps), time_allowance_s, now_s)


class Wait:
    """Stand still for ``wait_duration_s``."""

    def __init__(self, wait_duration_s: float, now_s: float) -> None:
        self.end_s = now_s + wait_duration_s

    def cycle(self, now_s: float) -> BehaviorStep:
        """RUNNING until the duration has elapsed."""
        if now_s >= self.end_s - 1e-9:
            return BehaviorStep(STOP, BehaviorState.SUCCEEDED)
        return BehaviorStep(STOP, BehaviorState.RUNNING)


class AssistedTeleop:
    """nav2_behaviors AssistedTeleop: pass the teleop twist on, slowed before a collision.

    Each cycle the teleop command is projected forward in ``simulation_time_step``
    steps up to ``projection_time``; at the first footprint pose in collision the
    command is scaled by ``t / projection_time``, or zeroed if that is the first
    step. SUCCEEDED once a preempt arrives; FAILED (TIMEOUT) after
    ``time_allowance_s`` (0 = no limit).
    """

    def __init__(self, config: BehaviorConfig, time_allowance_s: float, now_s: float) -> None:
        self.config = config
        self.time_allowance_s = time_allowance_s
        self.end_s = now_s + time_allowance_s

    def cycle(
        self,
        pose: Pose2D,
        now_s: float,
        teleop: Twist,
        preempted: bool,
        costmap: Costmap2D,
        outline_m: FloatArray,
    ) -> BehaviorStep:
        """One step: the scaled teleop command, or the end of the behavior."""
        cfg = self.config
        if self.time_allowance_s > 0.0 and now_s > self.end_s:
            return _failed(BehaviorErrorCode.TIMEOUT, "AssistedTeleop exceeded its time allowance")
        if preempted:
            return BehaviorStep(STOP, BehaviorState.SUCCEEDED)
        step_s, horizon_s = cfg.simulation_time_step, cfg.projection_time
        x, y, yaw = pose.x_m, pose.y_m, pose.yaw_rad
        scale = 1.0
        t = step_s
        while t < horizon_s:  # Nav2 accumulates the step, so the last one may reach ~horizon
            x += step_s * teleop.linear_x_mps * math.cos(yaw)
            y += step_s * teleop.linear_x_mps * math.sin(yaw)
            yaw += step_s * teleop.angular_z_radps
            if not poses_collision_free(costmap, outline_m, np.array([[x, y, yaw]])):
                scale = 0.0 if t == step_s else t / horizon_s
                break
            t += step_s
        cmd = Twist(
            linear_x_mps=teleop.linear_x_mps * scale,
            angular_z_radps=teleop.angular_z_radps * scale,
        )
        return BehaviorStep(cmd, BehaviorState.RUNNING)
