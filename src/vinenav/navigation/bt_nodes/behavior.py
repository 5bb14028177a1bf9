"""behavior_server leaves: Spin, BackUp, DriveOnHeading, Wait, AssistedTeleop and their
Cancel* nodes (nav2_behavior_tree Humble IDs and ports).

Each action is stepped once per tick on the local costmap
(:mod:`vinenav.navigation.behaviors`): RUNNING, then SUCCESS; FAILURE on timeout
or a collision ahead (Wait never fails). A canceled goal returns SUCCESS (Nav2's
``on_cancelled``). ``AssistedTeleop`` drives with the latest ``Twist`` on
``/cmd_vel_teleop``, slowed before collisions, until a message arrives on
``/preempt_teleop`` (SUCCESS) or its time allowance ends (FAILURE when
``is_recovery``, else SUCCESS, as Nav2's ``on_aborted``).
"""

from __future__ import annotations

from typing import ClassVar

from vinenav.bt import Port, Status, input_port
from vinenav.core.geometry import Pose2D
from vinenav.core.messages import Twist
from vinenav.navigation import behaviors as bh
from vinenav.navigation.behaviors import BehaviorState, BehaviorStep
from vinenav.navigation.bt_nodes.base import SERVER_PORTS, ActionLeaf
from vinenav.navigation.bt_nodes.controller import CancelAction
from vinenav.navigation.errors import BehaviorErrorCode

#: Topics of Nav2's AssistedTeleop behavior.
TELEOP_TOPIC = "/cmd_vel_teleop"
PREEMPT_TELEOP_TOPIC = "/preempt_teleop"


class _BehaviorLeaf(ActionLeaf):
    """A behavior-server action: stepped each tick on the local costmap."""

    PORTS: ClassVar[tuple[Port, ...]] = (
        input_port("is_recovery", bool, default=True, description="count as a recovery"),
        *SERVER_PORTS,
    )

    def start(self) -> None:
        core = self.core
        core.record("behavior", self.node_id())
        if bool(self.get_input("is_recovery")):
            core.number_of_recoveries += 1
        self._start(core.clock.now_s)

    def _start(self, now_s: float) -> None:
        raise NotImplementedError

    def _cycle(self, pose: Pose2D, now_s: float) -> BehaviorStep:
        raise NotImplementedError

    def _aborted(self) -> Status:
        return Status.FAILURE

    def step(self) -> Status:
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
        return self._aborted()

    def on_halt(self) -> None:
        self.core.stop_robot()
        super().on_halt()


class _Moving(_BehaviorLeaf):
    _behavior: bh.Spin | bh.DriveOnHeading

    def _cycle(self, pose: Pose2D, now_s: float) -> BehaviorStep:
        local = self.core.local_costmap
        return self._behavior.cycle(pose, now_s, local.costmap, local.outline_m)


class Spin(_Moving):
    """Rotate in place by ``spin_dist`` (rad), checking the footprint sweep."""

    ACTION_NAME = "spin"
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

    ACTION_NAME = "drive_on_heading"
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

    ACTION_NAME = "backup"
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
    """Stand still ``wait_duration`` seconds (sim time); not a recovery by default
    (Humble's Wait does not count)."""

    ACTION_NAME = "wait"
    PORTS: ClassVar[tuple[Port, ...]] = (
        input_port("wait_duration", float, default=1.0, description="s"),
        input_port("is_recovery", bool, default=False, description="count as a recovery"),
        *SERVER_PORTS,
    )

    def _start(self, now_s: float) -> None:
        self._wait = bh.Wait(float(self.get_input("wait_duration")), now_s)

    def _cycle(self, pose: Pose2D, now_s: float) -> BehaviorStep:
        return self._wait.cycle(now_s)


class AssistedTeleop(_BehaviorLeaf):
    """Drive with the operator's ``/cmd_vel_teleop``, slowed before collisions.

    SUCCESS when a message is published on ``/preempt_teleop`` after the start;
    when ``time_allowance`` (s, 0 = none) runs out: FAILURE if ``is_recovery``,
    else SUCCESS (Nav2 ``on_aborted``).
    """

    ACTION_NAME = "assisted_teleop"
    PORTS: ClassVar[tuple[Port, ...]] = (
        input_port("time_allowance", float, default=10.0, description="s, 0 = no limit"),
        input_port("is_recovery", bool, default=False, description="count as a recovery"),
        *SERVER_PORTS,
    )

    def _start(self, now_s: float) -> None:
        core = self.core
        self._teleop = bh.AssistedTeleop(
            core.config.behaviors, float(self.get_input("time_allowance")), now_s
        )
        self._preempts_seen = core.bus.count(PREEMPT_TELEOP_TOPIC)

    def _cycle(self, pose: Pose2D, now_s: float) -> BehaviorStep:
        core = self.core
        teleop = core.bus.latest(TELEOP_TOPIC, Twist) or Twist()
        preempted = core.bus.count(PREEMPT_TELEOP_TOPIC) > self._preempts_seen
        local = core.local_costmap
        return self._teleop.cycle(pose, now_s, teleop, preempted, local.costmap, local.outline_m)

    def _aborted(self) -> Status:
        return Status.FAILURE if bool(self.get_input("is_recovery")) else Status.SUCCESS


class CancelSpin(CancelAction):
    """Cancel the behavior server's ``spin`` goal."""

    ACTION_NAME = "spin"


class CancelBackUp(CancelAction):
    """Cancel the behavior server's ``backup`` goal."""

    ACTION_NAME = "backup"


class CancelDriveOnHeading(CancelAction):
    """Cancel the behavior server's ``drive_on_heading`` goal."""

    ACTION_NAME = "drive_on_heading"


class CancelWait(CancelAction):
    """Cancel the behavior server's ``wait`` goal."""

    ACTION_NAME = "wait"


class CancelAssistedTeleop(CancelAction):
    """Cancel the behavior server's ``assisted_teleop`` goal."""

    ACTION_NAME = "assisted_teleop"
