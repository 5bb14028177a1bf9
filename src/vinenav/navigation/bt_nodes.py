"""The NavBT leaves (nav2_behavior_tree plugins, Humble IDs and ports; §3.2.3, Fig. 3.5).

Every leaf acts on the :class:`~vinenav.navigation.services.NavigationCore` of the
context. Nav2's leaves are action or service clients; here the "servers" run in the
same tick, so ``server_name`` and ``server_timeout`` are accepted and unused.
Blackboard keys of the NavigateThroughPoses navigator: ``goals`` (list of
``PoseStamped`` in the global frame) and ``path`` (``Path``).

=========================  =================================================
node                       returns
=========================  =================================================
ComputePathThroughPoses    SUCCESS with ``path``; FAILURE with a planner code
FollowPath                 RUNNING while driving; SUCCESS at the goal;
                           FAILURE on collision ahead / no progress
RemovePassedGoals          SUCCESS (drops goals within ``radius``, keeps one)
GoalUpdated                SUCCESS when ``goals`` changed since its last tick
ClearEntireCostmap         SUCCESS (clears the costmaps ``service_name`` names)
Spin / BackUp /            RUNNING, then SUCCESS; FAILURE on timeout or a
DriveOnHeading / Wait      collision ahead (Wait never fails)
IsStuck                    SUCCESS when the robot moved less than
                           ``required_movement_radius`` in the progress window
ControllerSelector /       SUCCESS; ``selected_*`` = last String on the topic,
PlannerSelector            else the default
=========================  =================================================
"""

from __future__ import annotations

from typing import ClassVar

import numpy as np

from vinenav.bt import BtContext, BtNode, NodeKind, Port, Status, input_port, output_port
from vinenav.bt.registry import NodeRegistry
from vinenav.core.geometry import Pose2D
from vinenav.core.messages import Path, PoseStamped, String, Twist
from vinenav.core.tf import TfError
from vinenav.navigation import behaviors as bh
from vinenav.navigation.behaviors import BehaviorState, BehaviorStep
from vinenav.navigation.errors import (
    BehaviorErrorCode,
    ControllerError,
    ControllerErrorCode,
    PlannerErrorCode,
    PlanningError,
)
from vinenav.navigation.services import NavigationCore

_SERVER_PORTS: tuple[Port, ...] = (
    input_port("server_name", str, default="", description="Nav2 server (unused here)"),
    input_port("server_timeout", float, default=0.1, description="s (unused here)"),
)


def goals_array(goals: list[PoseStamped]) -> np.ndarray:
    """(N, 3) array of goal poses."""
    return np.array([[g.pose.x_m, g.pose.y_m, g.pose.yaw_rad] for g in goals]).reshape(-1, 3)


class NavLeaf(BtNode):
    """Base of the NavBT leaves: fetches the :class:`NavigationCore`."""

    def __init__(self, name: str = "") -> None:
        super().__init__(name)
        self._core: NavigationCore | None = None

    def on_setup(self, context: BtContext) -> None:
        """Fetch the navigation core."""
        self._core = context.require(NavigationCore)

    @property
    def core(self) -> NavigationCore:
        """The navigation core of the context."""
        if self._core is None:
            raise self.error("node used before setup(context=...)")
        return self._core


class ComputePathThroughPoses(NavLeaf):
    """Plan through ``goals`` in order on the global costmap (Smac2D-like planner).

    Ports: in ``goals``, ``start`` (optional), ``planner_id``; out ``path``,
    ``error_code_id``. FAILURE codes: :class:`PlannerErrorCode`.
    """

    PORTS: ClassVar[tuple[Port, ...]] = (
        input_port("goals", list, description="PoseStamped goals in the global frame"),
        output_port("path", Path, description="the planned path"),
        input_port("planner_id", str, default="", description="planner to use"),
        input_port("start", PoseStamped, default=None, description="start (default: robot)"),
        output_port("error_code_id", int, default=None, description="planner error code"),
        *_SERVER_PORTS,
    )

    def update(self) -> Status:
        core = self.core
        planner_id = self.get_input("planner_id") or core.config.planner.planner_id
        if planner_id != core.config.planner.planner_id:
            return self._fail(PlannerErrorCode.INVALID_PLANNER, f"no planner {planner_id!r}")
        goals: list[PoseStamped] = list(self.get_input("goals") or [])
        start_msg: PoseStamped | None = self.get_input("start")
        start = None
        if start_msg is not None:
            start = self._in_global(start_msg)
        try:
            path = core.plan(goals_array([self._goal_in_global(g) for g in goals]), start)
        except PlanningError as err:
            return self._fail(err.code, str(err))
        self.set_output("path", path)
        self.set_output("error_code_id", int(PlannerErrorCode.NONE))
        return Status.SUCCESS

    def _goal_in_global(self, goal: PoseStamped) -> PoseStamped:
        pose = self._in_global(goal)
        if pose is None:
            raise PlanningError(PlannerErrorCode.TF_ERROR, f"no TF from {goal.header.frame_id}")
        return PoseStamped(goal.header, pose)

    def _in_global(self, msg: PoseStamped) -> Pose2D | None:
        core = self.core
        if msg.header.frame_id == core.global_frame:
            return msg.pose
        try:
            return core.tf.lookup(core.global_frame, msg.header.frame_id).compose(msg.pose)
        except TfError:
            return None

    def _fail(self, code: PlannerErrorCode, message: str) -> Status:
        self.set_output("error_code_id", int(code))
        self.core.record("error", self.name, int(code), message)
        return Status.FAILURE


class FollowPath(NavLeaf):
    """Drive along ``path`` with Regulated Pure Pursuit until the goal checker agrees.

    The path may change while RUNNING (replanning): the controller takes it on the
    next tick. Ports: in ``path``, ``controller_id``, ``goal_checker_id``; out
    ``error_code_id``. FAILURE codes: :class:`ControllerErrorCode`.
    """

    PORTS: ClassVar[tuple[Port, ...]] = (
        input_port("path", Path, description="path to follow"),
        input_port("controller_id", str, default="", description="controller to use"),
        input_port("goal_checker_id", str, default="", description="goal checker (one here)"),
        output_port("error_code_id", int, default=None, description="controller error code"),
        *_SERVER_PORTS,
    )

    def __init__(self, name: str = "") -> None:
        super().__init__(name)
        self._path: Path | None = None

    def initialise(self) -> None:
        self._path = None
        self.core.goal_checker.reset()
        self.core.progress_checker.reset()

    def update(self) -> Status:
        core = self.core
        controller_id = self.get_input("controller_id") or core.config.controller.controller_id
        if controller_id != core.config.controller.controller_id:
            return self._fail(ControllerErrorCode.INVALID_CONTROLLER, f"no {controller_id!r}")
        path: Path | None = self.get_input("path")
        if path is None or len(path.poses) == 0:
            return self._fail(ControllerErrorCode.INVALID_PATH, "empty path")
        if path is not self._path:
            if path.header.frame_id != core.global_frame:
                return self._fail(ControllerErrorCode.INVALID_PATH, "path not in global frame")
            core.controller.set_plan(path.poses)
            self._path = path
        robot = core.robot_pose(core.global_frame)
        robot_local = core.robot_pose(core.local_costmap.frame)
        if robot is None or robot_local is None:
            return self._fail(ControllerErrorCode.TF_ERROR, "no robot pose")
        now_s = core.clock.now_s
        if not core.progress_checker.check(robot, now_s):
            return self._fail(
                ControllerErrorCode.FAILED_TO_MAKE_PROGRESS, "Failed to make progress"
            )
        try:
            cmd = core.controller.compute_velocity_commands(
                robot,
                robot_local,
                core.robot_speed(),
                core.local_costmap.costmap,
                outline_m=core.local_costmap.outline_m,
                inscribed_radius_m=core.local_costmap.inscribed_radius_m,
                control_duration_s=1.0 / core.config.controller_frequency,
            )
        except ControllerError as err:
            return self._fail(err.code, str(err))
        end = path.poses[-1]
        if core.goal_checker.is_goal_reached(robot, Pose2D(end[0], end[1], end[2])):
            core.stop_robot()
            self.set_output("error_code_id", int(ControllerErrorCode.NONE))
            return Status.SUCCESS
        core.publish_cmd(cmd)
        return Status.RUNNING

    def on_halt(self) -> None:
        self.core.stop_robot()

    def _fail(self, code: ControllerErrorCode, message: str) -> Status:
        self.core.stop_robot()
        self.set_output("error_code_id", int(code))
        self.core.record("error", self.name, int(code), message)
        return Status.FAILURE


class RemovePassedGoals(NavLeaf):
    """Drop leading goals within ``radius`` of the robot, always keeping the last one."""

    PORTS: ClassVar[tuple[Port, ...]] = (
        input_port("input_goals", list, description="goals to prune"),
        output_port("output_goals", list, description="goals left"),
        input_port("radius", float, default=0.5, description="m, viapoint achieved radius"),
        input_port("global_frame", str, default="", description="frame (default: navigator's)"),
        input_port("robot_base_frame", str, default="", description="robot frame"),
        input_port("transform_tolerance", float, default=0.1, description="s (unused here)"),
    )

    def update(self) -> Status:
        core = self.core
        goals: list[PoseStamped] = list(self.get_input("input_goals") or [])
        if not goals:
            self.set_output("output_goals", goals)
            return Status.SUCCESS
        robot = core.robot_pose(self.get_input("global_frame") or core.global_frame)
        if robot is None:
            return Status.FAILURE
        radius = float(self.get_input("radius"))
        while len(goals) > 1 and robot.distance_to(goals[0].pose) <= radius:
            goals.pop(0)
        self.set_output("output_goals", goals)
        return Status.SUCCESS


class GoalUpdated(NavLeaf):
    """SUCCESS when ``goals`` (or ``goal``) differ in value from this node's last tick."""

    KIND: ClassVar[NodeKind] = NodeKind.CONDITION

    def __init__(self, name: str = "") -> None:
        super().__init__(name)
        self._seen: tuple[list[PoseStamped], PoseStamped | None] | None = None

    def update(self) -> Status:
        bb = self.blackboard
        current = (list(bb.get("goals", None) or []), bb.get("goal", None))
        seen, self._seen = self._seen, current
        if seen is None:
            return Status.FAILURE
        return Status.SUCCESS if seen != current else Status.FAILURE


class ClearEntireCostmap(NavLeaf):
    """Clear every layer of the costmap(s) named by ``service_name``."""

    PORTS: ClassVar[tuple[Port, ...]] = (
        input_port(
            "service_name",
            str,
            default="local_costmap/clear_entirely_local_costmap",
            description="local_costmap/... or global_costmap/clear_entirely_global_costmap",
        ),
        input_port("server_timeout", float, default=0.1, description="s (unused here)"),
    )

    def update(self) -> Status:
        maps = self.core.costmap_for(str(self.get_input("service_name")))
        if not maps:
            return Status.FAILURE
        for layered in maps:
            layered.clear_entirely()
        self.core.record("clear", self.name)
        return Status.SUCCESS


class _BehaviorLeaf(NavLeaf):
    """A behavior-server action: stepped each tick on the local costmap."""

    PORTS: ClassVar[tuple[Port, ...]] = (
        input_port("is_recovery", bool, default=True, description="count as a recovery"),
        *_SERVER_PORTS,
    )

    def initialise(self) -> None:
        core = self.core
        core.record("behavior", self.node_id())
        if bool(self.get_input("is_recovery")):
            core.number_of_recoveries += 1
        self._start(core.clock.now_s)

    def _start(self, now_s: float) -> None:
        raise NotImplementedError

    def _cycle(self, pose: Pose2D, now_s: float) -> BehaviorStep:
        raise NotImplementedError

    def update(self) -> Status:
        core = self.core
        pose = core.robot_pose(core.local_costmap.frame)
        if pose is None:
            step = BehaviorStep(Twist(), BehaviorState.FAILED, BehaviorErrorCode.TF_ERROR, "TF")
        else:
            step = self._cycle(pose, core.clock.now_s)
        core.publish_cmd(step.cmd)
        if step.state is BehaviorState.RUNNING:
            return Status.RUNNING
        if step.state is BehaviorState.SUCCEEDED:
            return Status.SUCCESS
        core.record("error", self.node_id(), int(step.code), step.message)
        return Status.FAILURE

    def on_halt(self) -> None:
        self.core.stop_robot()


class _Moving(_BehaviorLeaf):
    _behavior: bh.Spin | bh.DriveOnHeading

    def _cycle(self, pose: Pose2D, now_s: float) -> BehaviorStep:
        local = self.core.local_costmap
        return self._behavior.cycle(pose, now_s, local.costmap, local.outline_m)


class Spin(_Moving):
    """Rotate in place by ``spin_dist`` (rad), checking the footprint sweep."""

    NODE_ID = "Spin"
    PORTS: ClassVar[tuple[Port, ...]] = (
        input_port("spin_dist", float, default=1.57, description="rad, signed"),
        input_port("time_allowance", float, default=10.0, description="s"),
        *_BehaviorLeaf.PORTS,
    )

    def _start(self, now_s: float) -> None:
        self._behavior = bh.Spin(
            self.core.config.behaviors,
            float(self.get_input("spin_dist")),
            float(self.get_input("time_allowance")),
            now_s,
        )


class DriveOnHeading(_Moving):
    """Drive straight ``dist_to_travel`` (m) at ``speed`` (m/s)."""

    NODE_ID = "DriveOnHeading"
    PORTS: ClassVar[tuple[Port, ...]] = (
        input_port("dist_to_travel", float, default=0.15, description="m"),
        input_port("speed", float, default=0.025, description="m/s"),
        input_port("time_allowance", float, default=10.0, description="s"),
        *_BehaviorLeaf.PORTS,
    )

    def _start(self, now_s: float) -> None:
        self._behavior = bh.DriveOnHeading(
            self.core.config.behaviors,
            float(self.get_input("dist_to_travel")),
            float(self.get_input("speed")),
            float(self.get_input("time_allowance")),
            now_s,
        )


class BackUp(_Moving):
    """Drive backwards ``backup_dist`` (m) at ``backup_speed`` (m/s)."""

    NODE_ID = "BackUp"
    PORTS: ClassVar[tuple[Port, ...]] = (
        input_port("backup_dist", float, default=0.15, description="m"),
        input_port("backup_speed", float, default=0.025, description="m/s"),
        input_port("time_allowance", float, default=10.0, description="s"),
        *_BehaviorLeaf.PORTS,
    )

    def _start(self, now_s: float) -> None:
        self._behavior = bh.BackUp(
            self.core.config.behaviors,
            float(self.get_input("backup_dist")),
            float(self.get_input("backup_speed")),
            float(self.get_input("time_allowance")),
            now_s,
        )


class Wait(_BehaviorLeaf):
    """Stand still ``wait_duration`` seconds (sim time)."""

    NODE_ID = "Wait"
    PORTS: ClassVar[tuple[Port, ...]] = (
        input_port("wait_duration", float, default=1.0, description="s"),
        *_BehaviorLeaf.PORTS,
    )

    def _start(self, now_s: float) -> None:
        self._wait = bh.Wait(float(self.get_input("wait_duration")), now_s)

    def _cycle(self, pose: Pose2D, now_s: float) -> BehaviorStep:
        return self._wait.cycle(now_s)


class IsStuck(NavLeaf):
    """SUCCESS when the robot moved less than the progress radius over the window."""

    KIND: ClassVar[NodeKind] = NodeKind.CONDITION

    def update(self) -> Status:
        return Status.SUCCESS if self.core.is_stuck() else Status.FAILURE


class _Selector(NavLeaf):
    """Nav2 ControllerSelector / PlannerSelector: the latest String on ``topic_name``."""

    _DEFAULT_PORT: ClassVar[str] = ""
    _OUTPUT_PORT: ClassVar[str] = ""

    def update(self) -> Status:
        topic = str(self.get_input("topic_name"))
        msg = self.core.bus.latest(topic if topic.startswith("/") else f"/{topic}", String)
        value = msg.data if msg is not None and msg.data else self.get_input(self._DEFAULT_PORT)
        self.set_output(self._OUTPUT_PORT, value)
        return Status.SUCCESS


class ControllerSelector(_Selector):
    """Select the controller for FollowPath (``selected_controller``)."""

    _DEFAULT_PORT = "default_controller"
    _OUTPUT_PORT = "selected_controller"
    PORTS: ClassVar[tuple[Port, ...]] = (
        input_port("topic_name", str, default="controller_selector", description="String topic"),
        input_port("default_controller", str, default="FollowPath", description="default id"),
        output_port("selected_controller", str, description="chosen controller id"),
    )


class PlannerSelector(_Selector):
    """Select the planner for ComputePathThroughPoses (``selected_planner``)."""

    _DEFAULT_PORT = "default_planner"
    _OUTPUT_PORT = "selected_planner"
    PORTS: ClassVar[tuple[Port, ...]] = (
        input_port("topic_name", str, default="planner_selector", description="String topic"),
        input_port("default_planner", str, default="GridBased", description="default id"),
        output_port("selected_planner", str, description="chosen planner id"),
    )


NAV_NODES: tuple[type[BtNode], ...] = (
    ComputePathThroughPoses,
    FollowPath,
    RemovePassedGoals,
    GoalUpdated,
    ClearEntireCostmap,
    Spin,
    BackUp,
    DriveOnHeading,
    Wait,
    IsStuck,
    ControllerSelector,
    PlannerSelector,
)


def register_nodes(registry: NodeRegistry) -> None:
    """Register the NavBT leaves under their Nav2 IDs."""
    for cls in NAV_NODES:
        registry.register(cls)
