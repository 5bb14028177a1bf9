"""Goal and progress checkers of the controller server (nav2_controller, Humble).

``SimpleGoalChecker``: reached when within ``xy_goal_tolerance`` and
``yaw_goal_tolerance`` of the goal; stateful, once the position is reached only the
heading is checked. ``SimpleProgressChecker``: the robot must leave a circle of
``required_movement_radius`` around its last baseline within
``movement_time_allowance``; the IsStuck condition of the NavBT uses the same test.
"""

from __future__ import annotations

from vinenav.core.geometry import Pose2D, wrap_angle
from vinenav.navigation.config import GoalCheckerConfig, ProgressCheckerConfig


class SimpleGoalChecker:
    """xy then yaw tolerance check."""

    def __init__(self, config: GoalCheckerConfig) -> None:
        self.config = config
        self._xy_reached = False

    def reset(self) -> None:
        """Forget a latched position (new goal)."""
        self._xy_reached = False

    def is_goal_reached(self, robot: Pose2D, goal: Pose2D) -> bool:
        """True when the robot is at the goal within both tolerances."""
        cfg = self.config
        if not (cfg.stateful and self._xy_reached):
            if robot.distance_to(goal) > cfg.xy_goal_tolerance:
                return False
            if cfg.stateful:
                self._xy_reached = True
        return abs(wrap_angle(goal.yaw_rad - robot.yaw_rad)) <= cfg.yaw_goal_tolerance


class SimpleProgressChecker:
    """Movement radius in a time window."""

    def __init__(self, config: ProgressCheckerConfig) -> None:
        self.config = config
        self._baseline: Pose2D | None = None
        self._baseline_s = 0.0

    def reset(self) -> None:
        """Start a new window at the next check."""
        self._baseline = None

    def check(self, robot: Pose2D, now_s: float) -> bool:
        """False when the robot stayed within the radius for longer than the allowance."""
        if self._baseline is None or robot.distance_to(self._baseline) > (
            self.config.required_movement_radius
        ):
            self._baseline = robot
            self._baseline_s = now_s
            return True
        return now_s - self._baseline_s <= self.config.movement_time_allowance
