"""``Nav2ClientAction``: the client of the NavigateThroughPoses action (§3.2.3, Table 3.1).

Sends the goals with the NavBT XML (Fig. 3.5) and mirrors the action: RUNNING while
the goal is active, SUCCESS when it succeeded (writing the *Goal Reached* key),
FAILURE when it was aborted or cancelled. New goals on the input port (the in-row
goal moves with the robot) are sent again — once they moved more than
``update_distance_m`` — which preempts the active goal, as a new action goal does in
Nav2. Halting the node cancels the goal.
"""

from __future__ import annotations

import math
from typing import Any, ClassVar

import numpy as np

from vinenav.behaviors.services import NavigationClient
from vinenav.bt.context import BtContext
from vinenav.bt.node import BtNode, Status
from vinenav.bt.ports import Port, input_port, output_port
from vinenav.core.bus import Bus
from vinenav.core.messages import Header, PoseArray, PoseStamped


def _moved_m(a: list[PoseStamped], b: list[PoseStamped]) -> float:
    if len(a) != len(b) or any(
        x.header.frame_id != y.header.frame_id for x, y in zip(a, b, strict=True)
    ):
        return math.inf
    return max(
        (
            math.hypot(x.pose.x_m - y.pose.x_m, x.pose.y_m - y.pose.y_m)
            for x, y in zip(a, b, strict=True)
        ),
        default=0.0,
    )


class Nav2ClientAction(BtNode):
    """Implements a Nav2 client to call the Nav2 action server (Table 3.1).

    Ports:
        goals (in, list[PoseStamped]): the goals, usually ``{goals}``.
        behavior_tree (in, str, default ""): NavBT XML file; empty = the server's default.
        update_distance_m (in, float, default 0.25): resend when a goal moved farther.
        goals_topic (in, str, default ``/goals``): the goals are also published there.
        goal_reached (out, bool, default ``{goal_reached}``).

    Returns RUNNING while the goal is active, SUCCESS when it succeeded, FAILURE when
    it was aborted or cancelled (or the goal list is empty). Services:
    :class:`NavigationClient`, Bus.
    """

    PORTS: ClassVar[tuple[Port, ...]] = (
        input_port("goals", list[PoseStamped], description="goals to navigate through"),
        input_port("behavior_tree", str, default="", description="NavBT XML file"),
        input_port("update_distance_m", float, default=0.25, description="m, resend threshold"),
        input_port("goals_topic", str, default="/goals", description="PoseArray of the goals"),
        output_port("goal_reached", bool, default="{goal_reached}", description="goal reached"),
    )

    def on_setup(self, context: BtContext) -> None:
        self._nav = context.require(NavigationClient)  # type: ignore[type-abstract]
        self._bus = context.require(Bus)
        self._handle: Any = None
        self._sent: list[PoseStamped] = []

    def initialise(self) -> None:
        self._handle = None
        self._sent = []

    def _send(self, goals: list[PoseStamped]) -> None:
        tree = str(self.get_input("behavior_tree")) or None
        self._handle = self._nav.navigate_through_poses(list(goals), tree)
        self._sent = list(goals)
        poses = np.array([[g.pose.x_m, g.pose.y_m, g.pose.yaw_rad] for g in goals])
        self._bus.publish(
            str(self.get_input("goals_topic")),
            PoseArray(Header(goals[0].header.stamp_s, goals[0].header.frame_id), poses),
        )

    def update(self) -> Status:
        goals = list(self.get_input("goals"))
        if not goals:
            self.set_output("goal_reached", False)
            return self.fail_with("no goals to navigate to")
        if self._handle is None or _moved_m(goals, self._sent) > float(
            self.get_input("update_distance_m")
        ):
            self._send(goals)
        status = str(getattr(self._handle.status, "name", self._handle.status))
        if status == "SUCCEEDED":
            self.set_output("goal_reached", True)
            return Status.SUCCESS
        self.set_output("goal_reached", False)
        if status in ("ABORTED", "CANCELED"):
            result = getattr(self._handle, "result", None)
            why = f": {result.error_msg} (error {result.error_code})" if result else ""
            return self.fail_with(f"navigation {status.lower()}{why}")
        return Status.RUNNING

    def on_halt(self) -> None:
        if self._handle is not None and str(getattr(self._handle.status, "name", "")) == "ACTIVE":
            self._handle.cancel()
        self._handle = None
