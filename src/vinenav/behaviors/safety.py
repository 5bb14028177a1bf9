"""A robot that never runs away: the in-row watchdogs of the main trees (issue 12).

Position agnostic knows the row only through its walls (§3.4): a row end the LiDAR
test (§3.4.4) misses — an aligned neighbouring block beyond the headland, a field
shorter than its plan — leaves it driving on after walls that are no longer there.
Two conditions in the main tree's root stop it, as the thesis' nodes do, by their
status; both report ``lost_row``:

- :class:`RowInSightCondition`: in in-row mode, no scan of the row lines
  (``/row_lines_raw``, ClusteringNodeAction) has held a wall for ``timeout_s`` or
  over ``max_blind_m`` driven;
- :class:`RowLengthCondition`: in in-row mode, the robot has driven farther than
  ``max_row_length_m`` since the row began (its pose in ``odom`` when ``inrow``
  turned true), without an end of row: along its path when the field outline gives
  the rows' lengths, else in a straight line, as the waypoints' chord.

A stopping node publishes ``"<reason>: <its node path>: <what it saw>"``
(std_msgs/String) on ``/safety_stop`` and returns FAILURE; the root's
PipelineSequence then halts its children, which cancels the navigation goal (Nav2's
cancel stops the robot), and the mission ends the run with that reason, the robot
at rest (:mod:`vinenav.mission.runner`). The GNSS geofence (``geofence``) is
:mod:`vinenav.behaviors.geofence`.

::

    entry (inrow := true)                       row end          headland
    |==============================================|- - - - - - - - - - - -|
    |<-- displacement from the entry  > max_row_length_m ----------> stop  |
    walls in the box ........................... last wall  + timeout_s -> stop
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

from vinenav.bt.context import BtContext
from vinenav.bt.node import BtNode, NodeKind, Status
from vinenav.bt.ports import Port, input_port
from vinenav.core.bus import Bus
from vinenav.core.geometry import Pose2D
from vinenav.core.messages import RowLines, String
from vinenav.core.tf import TfBuffer, TfError

#: Where a stopping safety node says why (std_msgs/String ``"<reason>: <detail>"``).
SAFETY_STOP_TOPIC = "/safety_stop"
#: The ``failure_reason`` of each safety stop.
LOST_ROW = "lost_row"
GEOFENCE = "geofence"
BLOCKED_ROW = "blocked_row"
SAFETY_REASONS: tuple[str, ...] = (LOST_ROW, GEOFENCE, BLOCKED_ROW)


@dataclass(frozen=True, slots=True)
class SafetyStop:
    """One stop of the safety layer: its ``failure_reason``, the node, what it saw."""

    reason: str
    node_path: str
    detail: str

    def message(self) -> String:
        """The ``/safety_stop`` message of this stop."""
        return String(f"{self.reason}: {self.node_path}: {self.detail}")

    @classmethod
    def parse(cls, msg: String) -> SafetyStop | None:
        """The stop a ``/safety_stop`` message carries, or None for another text."""
        reason, sep, rest = msg.data.partition(": ")
        node_path, sep2, detail = rest.partition(": ")
        if not (sep and sep2) or reason not in SAFETY_REASONS:
            return None
        return cls(reason, node_path, detail)


def stop_topic_port() -> Port:
    """The ``stop_topic`` port every safety node has."""
    return input_port(
        "stop_topic", str, default=SAFETY_STOP_TOPIC, description="String topic of the stop"
    )


def publish_stop(node: BtNode, bus: Bus, reason: str, detail: str) -> None:
    """Publish ``node``'s stop (``reason``, what it saw) on its ``stop_topic`` port."""
    bus.publish(
        str(node.get_input("stop_topic")), SafetyStop(reason, node.node_path, detail).message()
    )


def odom_pose(node: BtNode, tf: TfBuffer) -> Pose2D | None:
    """The robot in the odometry frame, by ``node``'s ``odom_frame``/``robot_frame``
    ports (None while TF lacks it)."""
    try:
        return tf.lookup(str(node.get_input("odom_frame")), str(node.get_input("robot_frame")))
    except TfError:
        return None


class RowInSightCondition(BtNode):
    """SUCCESS while the robot in a row still sees one of its walls (issue 12, §3.2.2).

    Every ``/row_lines_raw`` message with a left or a right line counts as a wall in
    sight. In in-row mode the condition fails when the last such message is older
    than ``timeout_s``, or the robot has moved more than ``max_blind_m`` since the
    tick that saw it (both counted from the start of the in-row mode at the
    earliest: clustering is off in the turns); in end-row mode it holds. The
    distance bounds where a moving robot stops: the walls stay in the LiDAR's box
    until they are 2 m behind it (``PerceptionConfig``), so a robot that drives past
    a row end it missed stops about 2 m + ``max_blind_m`` beyond it at any speed
    above 0.4 m/s; the time catches a robot that turns or creeps without walls.

    Ports:
        inrow (in, bool, default ``{inrow}``): the navigation mode key.
        timeout_s (in, float, default 5.0): s, > 0; longest time in-row without a wall.
        max_blind_m (in, float, default 2.0): m, > 0; longest in-row displacement
            without a wall. Healthy runs lose both walls for at most 2.6 s and 1.07 m:
            the misaligned start swinging back to the centre, or a row entered askew
            (docs/decisions.md, "A robot that never runs away").
        input_topic (in, str, default ``/row_lines_raw``): the raw RowLines.
        odom_frame (in, str, default ``odom``), robot_frame (in, str, default
            ``base_link``): the odometry pose of the robot.
        stop_topic (in, str, default ``/safety_stop``).

    Returns SUCCESS, or FAILURE after publishing a ``lost_row`` stop; FAILURE when the
    robot is not in TF. Services: Bus, TfBuffer, Clock. ``longest_loss_s`` and
    ``longest_blind_m`` keep the longest in-row time and displacement without a wall.
    """

    KIND: ClassVar[NodeKind] = NodeKind.CONDITION
    PORTS: ClassVar[tuple[Port, ...]] = (
        input_port("inrow", bool, default="{inrow}", description="navigation mode key"),
        input_port("timeout_s", float, default=5.0, description="s, in-row time without a wall"),
        input_port("max_blind_m", float, default=2.0, description="m, driven without a wall"),
        input_port("input_topic", str, default="/row_lines_raw", description="raw RowLines"),
        input_port("odom_frame", str, default="odom", description="odometry frame"),
        input_port("robot_frame", str, default="base_link", description="robot frame"),
        stop_topic_port(),
    )

    def on_setup(self, context: BtContext) -> None:
        self._bus = context.require(Bus)
        self._tf = context.require(TfBuffer)
        self._clock = context.clock
        self._last_wall_s = -math.inf
        self._seen_s = -math.inf  # the sighting (or in-row start) ``_seen_at`` belongs to
        self._seen_at: Pose2D | None = None
        self._inrow_since_s: float | None = None
        #: s, the longest in-row time without a wall in sight so far.
        self.longest_loss_s = 0.0
        #: m, the longest in-row displacement without a wall in sight so far.
        self.longest_blind_m = 0.0
        self._bus.subscribe(str(self.get_input("input_topic")), self._on_lines)

    def _on_lines(self, msg: RowLines) -> None:
        if msg.left is not None or msg.right is not None:
            self._last_wall_s = max(self._last_wall_s, msg.header.stamp_s)

    def update(self) -> Status:
        timeout = float(self.get_input("timeout_s"))
        blind_limit = float(self.get_input("max_blind_m"))
        if not timeout > 0.0:
            raise self.error(f"timeout_s must be > 0, got {timeout}")
        if not blind_limit > 0.0:
            raise self.error(f"max_blind_m must be > 0, got {blind_limit}")
        now = self._clock.now_s
        if not bool(self.get_input("inrow")):
            self._inrow_since_s = None
            return Status.SUCCESS
        pose = odom_pose(self, self._tf)
        if pose is None:
            return Status.FAILURE
        if self._inrow_since_s is None:
            self._inrow_since_s = now
        seen_s = max(self._inrow_since_s, self._last_wall_s)
        if self._seen_at is None or seen_s != self._seen_s:
            self._seen_s, self._seen_at = seen_s, pose
        lost = now - seen_s
        blind = math.hypot(pose.x_m - self._seen_at.x_m, pose.y_m - self._seen_at.y_m)
        self.longest_loss_s = max(self.longest_loss_s, lost)
        self.longest_blind_m = max(self.longest_blind_m, blind)
        if lost <= timeout and blind <= blind_limit:
            return Status.SUCCESS
        publish_stop(
            self,
            self._bus,
            LOST_ROW,
            f"no wall in sight for {lost:.1f} s and {blind:.2f} m in the row "
            f"(timeout_s {timeout:g}, max_blind_m {blind_limit:g})",
        )
        return Status.FAILURE


class RowLengthCondition(BtNode):
    """SUCCESS while the robot has driven at most ``max_row_length_m`` since its row's
    entry (issue 12).

    The entry is the robot's pose in ``odom_frame`` on the first in-row tick (the
    mission's start, or the end-row trajectory's last goal: ``inrow`` turned true).
    With ``along_path`` the distance is the path driven since, forward less backward
    (each tick's step, signed by the robot's heading): the wheels' distance, to a
    fraction of a percent, whatever the odometry's heading does. It is compared with
    the longest row along its centre line. Without, it is the straight displacement
    from the entry, a chord like the waypoints' (start → end). That chord is only as
    good as the odometry's heading: a gyro bias that unbends a curved row's odometry
    path lengthens it up to the path driven (docs/decisions.md, "The row-length
    watchdog measures along the row"). In end-row mode the condition holds.

    Ports:
        inrow (in, bool, default ``{inrow}``): the navigation mode key.
        max_row_length_m (in, float, default ``{max_row_length_m}``): m, > 0; the
            mission sets the key (``MissionConfig.max_row_length_m``: by default the
            plan's longest row plus ``row_length_margin_m``).
        along_path (in, bool, default ``false``): measure along the path driven (the
            main trees bind it to ``{row_length_along_path}``).
        odom_frame (in, str, default ``odom``), robot_frame (in, str, default
            ``base_link``): the continuous odometry pose of the robot (REP 105).
        stop_topic (in, str, default ``/safety_stop``).

    Returns SUCCESS, or FAILURE after publishing a ``lost_row`` stop; FAILURE when the
    robot is not in TF. Services: Bus, TfBuffer. ``longest_row_m`` keeps the longest
    in-row distance so far.
    """

    KIND: ClassVar[NodeKind] = NodeKind.CONDITION
    PORTS: ClassVar[tuple[Port, ...]] = (
        input_port("inrow", bool, default="{inrow}", description="navigation mode key"),
        input_port(
            "max_row_length_m",
            float,
            default="{max_row_length_m}",
            description="m, farthest from the row entry without an end of row",
        ),
        input_port("along_path", bool, default=False, description="along the path driven"),
        input_port("odom_frame", str, default="odom", description="odometry frame"),
        input_port("robot_frame", str, default="base_link", description="robot frame"),
        stop_topic_port(),
    )

    def on_setup(self, context: BtContext) -> None:
        self._bus = context.require(Bus)
        self._tf = context.require(TfBuffer)
        self._entry: Pose2D | None = None
        self._last: Pose2D | None = None
        self._path_m = 0.0
        #: m, the longest in-row distance from a row entry so far.
        self.longest_row_m = 0.0

    def update(self) -> Status:
        limit = float(self.get_input("max_row_length_m"))
        if not limit > 0.0:
            raise self.error(f"max_row_length_m must be > 0, got {limit}")
        if not bool(self.get_input("inrow")):
            self._entry = None
            return Status.SUCCESS
        pose = odom_pose(self, self._tf)
        if pose is None:
            return Status.FAILURE
        if self._entry is None:
            self._entry = self._last = pose
            self._path_m = 0.0
        if bool(self.get_input("along_path")):
            self._path_m += _signed_step_m(self._last or pose, pose)
            self._last = pose
            driven = self._path_m
        else:
            driven = math.hypot(pose.x_m - self._entry.x_m, pose.y_m - self._entry.y_m)
        self.longest_row_m = max(self.longest_row_m, driven)
        if driven <= limit:
            return Status.SUCCESS
        publish_stop(
            self,
            self._bus,
            LOST_ROW,
            f"no end of row {driven:.2f} m from the row's entry (max_row_length_m {limit:.2f})",
        )
        return Status.FAILURE


def _signed_step_m(before: Pose2D, after: Pose2D) -> float:
    """The step's length, negative when it went against the robot's heading (reversing)."""
    dx, dy = after.x_m - before.x_m, after.y_m - before.y_m
    heading = math.atan2(
        math.sin(before.yaw_rad) + math.sin(after.yaw_rad),
        math.cos(before.yaw_rad) + math.cos(after.yaw_rad),
    )
    step = math.hypot(dx, dy)
    return step if dx * math.cos(heading) + dy * math.sin(heading) >= 0.0 else -step
