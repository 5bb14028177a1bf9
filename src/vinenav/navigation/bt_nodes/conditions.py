"""Robot-state conditions: IsStuck, DistanceTraveled, TimeExpired, PathExpiringTimer,
InitialPoseReceived, TransformAvailable, IsBatteryLow, IsBatteryCharging
(nav2_behavior_tree Humble ``plugins/condition``).

=========================  ====================================================
node                       returns SUCCESS when ... (else FAILURE)
=========================  ====================================================
IsStuck                    the robot moved less than the progress radius over
                           the progress window
DistanceTraveled           the robot moved ``distance`` since the activation
                           (or the last SUCCESS); the first tick fails
TimeExpired                ``seconds`` of sim time passed since the activation
                           (or the last SUCCESS); the first tick fails
PathExpiringTimer          ``seconds`` passed without ``path`` changing
InitialPoseReceived        the blackboard's ``initial_pose_received`` is true
TransformAvailable         TF can give ``parent`` → ``child`` (latched once found)
IsBatteryLow               the last ``BatteryState`` is at or below
                           ``min_battery`` (fraction, or V with ``is_voltage``)
IsBatteryCharging          the last ``BatteryState`` says CHARGING
=========================  ====================================================

The battery is published by the simulator (:mod:`vinenav.sim.battery`) on
``/battery_status``; with no message yet the battery is neither low nor charging.
"""

from __future__ import annotations

from typing import Any, ClassVar

from vinenav.bt import BtNode, NodeKind, Port, Status, input_port
from vinenav.bt.errors import PortError
from vinenav.core.geometry import Pose2D
from vinenav.core.messages import BatteryState, Path, PowerSupplyStatus
from vinenav.core.tf import TfError
from vinenav.navigation.bt_nodes.base import NavLeaf
from vinenav.navigation.bt_nodes.paths import same_path

_S, _F = Status.SUCCESS, Status.FAILURE


class _Condition(NavLeaf):
    KIND: ClassVar[NodeKind] = NodeKind.CONDITION

    def robot_in(self, global_frame: str, base_frame: str) -> Pose2D | None:
        try:
            return self.core.tf.lookup(global_frame, base_frame)
        except TfError:
            return None


class IsStuck(_Condition):
    """SUCCESS when the robot moved less than the progress radius over the window."""

    def update(self) -> Status:
        return _S if self.core.is_stuck() else _F


class DistanceTraveled(_Condition):
    """SUCCESS each time the robot has moved ``distance`` (m) from the last start pose."""

    PORTS: ClassVar[tuple[Port, ...]] = (
        input_port("distance", float, default=1.0, description="m"),
        input_port("global_frame", str, default="map", description="frame of the check"),
        input_port("robot_base_frame", str, default="base_link", description="robot frame"),
    )

    def __init__(self, name: str = "") -> None:
        super().__init__(name)
        self._start: Pose2D | None = None

    def update(self) -> Status:
        robot = self.robot_in(
            str(self.get_input("global_frame")), str(self.get_input("robot_base_frame"))
        )
        if self._status is Status.INVALID:
            self._start = robot
            return _F
        if robot is None or self._start is None:
            return _F
        if robot.distance_to(self._start) < float(self.get_input("distance")):
            return _F
        self._start = robot
        return _S


class TimeExpired(BtNode):
    """SUCCESS each time ``seconds`` of sim time have passed since the last start."""

    KIND: ClassVar[NodeKind] = NodeKind.CONDITION
    PORTS: ClassVar[tuple[Port, ...]] = (
        input_port("seconds", float, default=1.0, description="s of sim time"),
    )

    def __init__(self, name: str = "") -> None:
        super().__init__(name)
        self._start_s = 0.0

    def update(self) -> Status:
        now_s = self.context.clock.now_s
        if self._status is Status.INVALID:
            self._start_s = now_s
            return _F
        if now_s - self._start_s < float(self.get_input("seconds")):
            return _F
        self._start_s = now_s
        return _S


class PathExpiringTimer(BtNode):
    """SUCCESS when ``seconds`` passed since ``path`` last changed (or the last SUCCESS).

    The first tick only starts the timer (FAILURE); a changed path restarts it.
    """

    KIND: ClassVar[NodeKind] = NodeKind.CONDITION
    PORTS: ClassVar[tuple[Port, ...]] = (
        input_port("seconds", float, default=1.0, description="s of sim time"),
        input_port("path", Path, default=None, description="path whose change resets the timer"),
    )

    def __init__(self, name: str = "") -> None:
        super().__init__(name)
        self._first_time = True
        self._path: Path | None = None
        self._start_s = 0.0

    def update(self) -> Status:
        now_s = self.context.clock.now_s
        path = self._path_input()
        if self._first_time:
            self._first_time = False
            self._path = path
            self._start_s = now_s
            return _F
        if not same_path(path, self._path):
            self._path = path
            self._start_s = now_s
        if now_s - self._start_s < float(self.get_input("seconds")):
            return _F
        self._start_s = now_s
        return _S

    def _path_input(self) -> Path | None:
        try:
            path: Path | None = self.get_input("path")
        except PortError:  # the planner has not written it yet: no path
            return None
        return path


class InitialPoseReceived(BtNode):
    """SUCCESS when the blackboard entry ``initial_pose_received`` is true."""

    KIND: ClassVar[NodeKind] = NodeKind.CONDITION

    def update(self) -> Status:
        value: Any = self.blackboard.get("initial_pose_received", False)
        if isinstance(value, str):
            value = value.strip().lower() in ("true", "1")
        return _S if bool(value) else _F


class TransformAvailable(_Condition):
    """SUCCESS once TF can transform ``child`` into ``parent``; stays SUCCESS after."""

    PORTS: ClassVar[tuple[Port, ...]] = (
        input_port("child", str, default="", description="child frame"),
        input_port("parent", str, default="", description="parent frame"),
    )

    def __init__(self, name: str = "") -> None:
        super().__init__(name)
        self._found = False

    def check(self) -> None:
        """Both frames must be named (Nav2 exits otherwise)."""
        for port in ("child", "parent"):
            binding = self._binding(port)
            if binding.key is None and not str(binding.value):
                raise PortError(f"TransformAvailable needs a non-empty {port!r} frame")

    def update(self) -> Status:
        if self._found:
            return _S
        try:
            self.core.tf.lookup(str(self.get_input("parent")), str(self.get_input("child")))
        except TfError:
            return _F
        self._found = True
        return _S


_BATTERY_TOPIC = input_port(
    "battery_topic", str, default="/battery_status", description="BatteryState topic"
)


class IsBatteryLow(_Condition):
    """SUCCESS when the battery is at or below ``min_battery``."""

    PORTS: ClassVar[tuple[Port, ...]] = (
        input_port("min_battery", float, description="fraction in [0, 1], or V (is_voltage)"),
        _BATTERY_TOPIC,
        input_port("is_voltage", bool, default=False, description="compare the voltage"),
    )

    def update(self) -> Status:
        msg = self.core.bus.latest(str(self.get_input("battery_topic")), BatteryState)
        if msg is None:
            return _F
        level = msg.voltage_v if bool(self.get_input("is_voltage")) else msg.percentage
        return _S if level <= float(self.get_input("min_battery")) else _F


class IsBatteryCharging(_Condition):
    """SUCCESS when the battery reports CHARGING."""

    PORTS: ClassVar[tuple[Port, ...]] = (_BATTERY_TOPIC,)

    def update(self) -> Status:
        msg = self.core.bus.latest(str(self.get_input("battery_topic")), BatteryState)
        charging = msg is not None and msg.power_supply_status is PowerSupplyStatus.CHARGING
        return _S if charging else _F
