"""controller_server leaves: FollowPath and CancelControl (nav2_behavior_tree Humble).

=========================  ====================================================
node                       returns
=========================  ====================================================
FollowPath                 RUNNING while driving; SUCCESS at the goal or when
                           its goal was canceled; FAILURE with a controller code
CancelControl              SUCCESS after canceling the ``follow_path`` goal (if
                           any); FAILURE for a server that does not exist
=========================  ====================================================

Like Nav2's controller_server, an empty ``controller_id`` / ``goal_checker_id``
selects the only plugin loaded; any other name than its own fails.
"""

from __future__ import annotations

from typing import ClassVar

from vinenav.bt import Port, Status, input_port, output_port
from vinenav.core.geometry import Pose2D
from vinenav.core.messages import Path
from vinenav.navigation.bt_nodes.base import SERVER_PORTS, ActionLeaf, NavLeaf, resolve_server
from vinenav.navigation.errors import ControllerError, ControllerErrorCode


class FollowPath(ActionLeaf):
    """Drive along ``path`` with Regulated Pure Pursuit until the goal checker agrees.

    The path may change while RUNNING (replanning): the controller takes it on the
    next tick. While the local costmap is not current (its scans older than the
    obstacle layer's ``expected_update_rate``: a silent LiDAR), it waits with the
    robot stopped and RUNNING, as Nav2's controller_server waits for
    ``costmap_ros_->isCurrent()`` before computing a command. Ports: in ``path``,
    ``controller_id``, ``goal_checker_id``; out ``error_code_id``. FAILURE codes:
    :class:`ControllerErrorCode`.
    """

    ACTION_NAME = "follow_path"
    PORTS: ClassVar[tuple[Port, ...]] = (
        input_port("path", Path, description="path to follow"),
        input_port("controller_id", str, default="", description="controller to use"),
        input_port("goal_checker_id", str, default="", description="goal checker to use"),
        output_port("error_code_id", int, default=None, description="controller error code"),
        *SERVER_PORTS,
    )

    def __init__(self, name: str = "") -> None:
        super().__init__(name)
        self._path: Path | None = None

    def start(self) -> None:
        self._path = None
        self.core.goal_checker.reset()
        self.core.progress_checker.reset()

    def fail(self, code: int, message: str, *, stop_robot: bool = True) -> Status:
        """Every controller failure stops the robot first."""
        return super().fail(code, message, stop_robot=stop_robot)

    def step(self) -> Status:
        core = self.core
        cfg = core.config
        controller_id = self.get_input("controller_id") or cfg.controller.controller_id
        if controller_id != cfg.controller.controller_id:
            return self.fail(ControllerErrorCode.INVALID_CONTROLLER, f"no {controller_id!r}")
        checker_id = self.get_input("goal_checker_id") or cfg.goal_checker.goal_checker_id
        if checker_id != cfg.goal_checker.goal_checker_id:
            return self.fail(ControllerErrorCode.INVALID_CONTROLLER, f"no {checker_id!r}")
        path: Path | None = self.get_input("path")
        if path is None or len(path.poses) == 0:
            return self.fail(ControllerErrorCode.INVALID_PATH, "empty path")
        if path is not self._path:
            if path.header.frame_id != core.global_frame:
                return self.fail(ControllerErrorCode.INVALID_PATH, "path not in global frame")
            core.controller.set_plan(path.poses)
            self._path = path
        robot = core.robot_pose(core.global_frame)
        robot_local = core.robot_pose(core.local_costmap.frame)
        if robot is None or robot_local is None:
            return self.fail(ControllerErrorCode.TF_ERROR, "no robot pose")
        if not core.local_costmap.is_current(core.clock.now_s):
            core.stop_robot()
            return Status.RUNNING
        if not core.progress_checker.check(robot, core.clock.now_s):
            return self.fail(ControllerErrorCode.FAILED_TO_MAKE_PROGRESS, "Failed to make progress")
        try:
            cmd = core.controller.compute_velocity_commands(
                robot,
                robot_local,
                core.robot_speed(),
                core.local_costmap.costmap,
                outline_m=core.local_costmap.outline_m,
                inscribed_radius_m=core.local_costmap.inscribed_radius_m,
                control_duration_s=1.0 / cfg.controller_frequency,
            )
        except ControllerError as err:
            return self.fail(err.code, str(err))
        end = path.poses[-1]
        if core.goal_checker.is_goal_reached(robot, Pose2D(end[0], end[1], end[2])):
            core.stop_robot()
            self.set_output("error_code_id", int(ControllerErrorCode.NONE))
            return Status.SUCCESS
        core.publish_cmd(cmd)
        return Status.RUNNING

    def on_halt(self) -> None:
        self.core.stop_robot()
        super().on_halt()


class CancelAction(NavLeaf):
    """Nav2 ``BtCancelActionNode``: cancel the goal of one action server; SUCCESS.

    Canceling an idle server succeeds too (nothing was older than the request);
    a ``server_name`` that is no server of ours fails, as a cancel request that
    times out does in Nav2. A canceled motion stops the robot at once.
    """

    ACTION_NAME: ClassVar[str] = ""
    PORTS: ClassVar[tuple[Port, ...]] = SERVER_PORTS

    def update(self) -> Status:
        server = resolve_server(str(self.get_input("server_name")), self.ACTION_NAME)
        if server is None:
            return self.fail(0, f"no action server {self.get_input('server_name')!r} to cancel")
        core = self.core
        if core.action_goals.cancel(server):
            core.stop_robot()
            core.record("cancel", self.name)
        return Status.SUCCESS


class CancelControl(CancelAction):
    """Cancel the controller server's ``follow_path`` goal (Nav2 ``ControllerCancel``)."""

    ACTION_NAME = "follow_path"
