"""Goal leaves of the bt_navigator blackboard: GoalReached, GoalUpdated,
GlobalUpdatedGoal, RemovePassedGoals, GoalUpdater, GoalUpdatedController
(nav2_behavior_tree Humble).

The navigators keep ``goal`` (NavigateToPose, a ``PoseStamped``) or ``goals``
(NavigateThroughPoses, a list) on the tree's blackboard.

=========================  ====================================================
node                       returns
=========================  ====================================================
GoalReached                SUCCESS within ``goal_reached_tol`` of ``goal``
GoalUpdated                SUCCESS when ``goal``/``goals`` changed since its
                           previous tick (FAILURE on its first)
GlobalUpdatedGoal          SUCCESS on its first tick and whenever they changed
RemovePassedGoals          SUCCESS (drops goals within ``radius``, keeps one)
GoalUpdater                (decorator) ``output_goal`` = the newer of
                           ``input_goal`` and the last ``/goal_update``; the
                           child's status
GoalUpdatedController      (decorator) ticks the child on entry, while it runs
                           and when the goal changed; else RUNNING
=========================  ====================================================
"""

from __future__ import annotations

from typing import Any, ClassVar

from vinenav.bt import (
    BtContext,
    BtDecorator,
    BtNode,
    NodeKind,
    Port,
    Status,
    input_port,
    output_port,
)
from vinenav.bt.controls import TickGen
from vinenav.core.messages import PoseStamped
from vinenav.core.tf import TfError
from vinenav.navigation.bt_nodes.base import NavLeaf, navigation_core

#: Topic of Nav2's GoalUpdater (``goal_updater_topic``).
GOAL_UPDATE_TOPIC = "/goal_update"


def navigator_goals(node: BtNode) -> tuple[list[Any], Any]:
    """The ``goals`` and ``goal`` entries of the node's blackboard (empty when unset)."""
    bb = node.blackboard
    return list(bb.get("goals", None) or []), bb.get("goal", None)


class GoalReached(NavLeaf):
    """SUCCESS when the robot is within ``goal_reached_tol`` (m) of ``goal`` (xy)."""

    KIND: ClassVar[NodeKind] = NodeKind.CONDITION
    PORTS: ClassVar[tuple[Port, ...]] = (
        input_port("goal", PoseStamped, description="destination"),
        input_port("global_frame", str, default="map", description="frame of the check"),
        input_port("robot_base_frame", str, default="base_link", description="robot frame"),
    )

    def update(self) -> Status:
        core = self.core
        try:
            robot = core.tf.lookup(
                str(self.get_input("global_frame")), str(self.get_input("robot_base_frame"))
            )
        except TfError:
            return Status.FAILURE
        goal: PoseStamped = self.get_input("goal")
        dx, dy = goal.pose.x_m - robot.x_m, goal.pose.y_m - robot.y_m
        tol = core.config.goal_reached_tol
        return Status.SUCCESS if dx * dx + dy * dy <= tol * tol else Status.FAILURE


class GoalUpdated(BtNode):
    """SUCCESS when ``goals`` (or ``goal``) differ in value from this node's last tick.

    The first tick of the node only remembers them (FAILURE). The memory lasts the
    node's life, not an activation: BT.CPP 4's reactive controls reset their other
    children every tick, which would make Humble's per-activation memory blind.
    """

    KIND: ClassVar[NodeKind] = NodeKind.CONDITION

    def __init__(self, name: str = "") -> None:
        super().__init__(name)
        self._seen: tuple[list[Any], Any] | None = None

    def update(self) -> Status:
        current = navigator_goals(self)
        seen, self._seen = self._seen, current
        if seen is None:
            return Status.FAILURE
        return Status.SUCCESS if seen != current else Status.FAILURE


class GlobalUpdatedGoal(BtNode):
    """SUCCESS on the first tick and whenever ``goal``/``goals`` changed since the last
    (Nav2 ``GloballyUpdatedGoalCondition``); FAILURE otherwise."""

    KIND: ClassVar[NodeKind] = NodeKind.CONDITION

    def __init__(self, name: str = "") -> None:
        super().__init__(name)
        self._seen: tuple[list[Any], Any] | None = None

    def update(self) -> Status:
        current = navigator_goals(self)
        if self._seen is None or self._seen != current:
            self._seen = current
            return Status.SUCCESS
        return Status.FAILURE


class RemovePassedGoals(NavLeaf):
    """Drop leading goals within ``radius`` of the robot, always keeping the last one."""

    PORTS: ClassVar[tuple[Port, ...]] = (
        input_port("input_goals", list, description="goals to prune"),
        output_port("output_goals", list, description="goals left"),
        input_port("radius", float, default=0.5, description="m, viapoint achieved radius"),
        input_port("global_frame", str, default="", description="frame (default: navigator's)"),
        input_port("robot_base_frame", str, default="", description="robot frame"),
        input_port("transform_tolerance", float, default=0.1, description="s (TF is exact)"),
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


class GoalUpdater(BtDecorator):
    """Write ``output_goal``: the last ``/goal_update`` if it is newer than ``input_goal``.

    Nav2 ``GoalUpdater``: a received goal replaces the input goal only when its
    stamp is later; then the child is ticked and its status returned.
    """

    PORTS: ClassVar[tuple[Port, ...]] = (
        input_port("input_goal", PoseStamped, description="original goal"),
        output_port("output_goal", PoseStamped, description="goal after the update"),
    )

    def __init__(self, name: str = "") -> None:
        super().__init__(name)
        self._received: PoseStamped | None = None

    def on_setup(self, context: BtContext) -> None:
        """Subscribe to ``/goal_update`` (messages from now on, as a volatile subscription)."""
        navigation_core(context).bus.subscribe(GOAL_UPDATE_TOPIC, self._on_goal)

    def _on_goal(self, msg: PoseStamped) -> None:
        self._received = msg

    def tick_children(self) -> TickGen:
        goal: PoseStamped = self.get_input("input_goal")
        received = self._received
        if received is not None and received.header.stamp_s > goal.header.stamp_s:
            goal = received
        self.set_output("output_goal", goal)
        child = self.children[0]
        yield from child.tick()
        status: Status = child.status
        return status


class GoalUpdatedController(BtDecorator):
    """Tick the child on entry, while it is RUNNING and when ``goal``/``goals`` changed;
    in between RUNNING (Nav2 ``GoalUpdatedController``)."""

    def __init__(self, name: str = "") -> None:
        super().__init__(name)
        self._seen: tuple[list[Any], Any] = ([], None)
        self._updated = False

    def tick_children(self) -> TickGen:
        current = navigator_goals(self)
        if self._status is Status.INVALID:
            self._seen = current
            self._updated = True
        if current != self._seen:
            self._seen = current
            self._updated = True
        child = self.children[0]
        if child.status is Status.RUNNING or self._updated:
            self._updated = False
            yield from child.tick()
            status: Status = child.status
            return status
        return Status.RUNNING
