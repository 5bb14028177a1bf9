"""``ClusteringNodeAction``: scan → two clusters → two line equations (§3.2.2, Table 3.1).

Each tick with clustering enabled and a new ``/scan``: the box-filtered scan is
projected into the navigation frame, split by the 2-Gaussian EM and one line fitted
per cluster (:class:`vinenav.perception.RowLineDetector`); the lines (m, q, x_min,
x_max) are published on ``/row_lines_raw``. With the config's ``wall_gate_m`` the
averaged walls of the last tick (``/row_lines``, in the same frame) gate the points.

The walls' sides are split by the robot's heading (§3.2.2) while those averaged
walls are a row; without them (a new row's entry, its filter still empty) the split
runs about the last row's axis, kept in ``map`` across the turn. A turn that ends
21° across the next row, 1 m short of its walls, puts the robot's heading line
through one wall 3 m ahead: the far plants of that wall fall on the other's side and
EM fits a line 39° across the row (docs/decisions.md, "A new row's walls are split
about the last row's axis").
"""

from __future__ import annotations

import math
from typing import ClassVar

from vinenav.behaviors.goals import lines_axis_rad
from vinenav.bt.context import BtContext
from vinenav.bt.errors import PortError
from vinenav.bt.node import BtNode, Status
from vinenav.bt.ports import Port, input_port
from vinenav.core.bus import Bus
from vinenav.core.geometry import Pose2D
from vinenav.core.messages import LaserScan, RowLines
from vinenav.core.tf import TfBuffer, TfError
from vinenav.perception import PerceptionConfig, RowLineDetector
from vinenav.perception.detector import plausible_walls


class ClusteringNodeAction(BtNode):
    """Clusters LiDAR data and publishes the row line equations (Table 3.1).

    Ports:
        enable (in, bool): the *Enable Clustering* key; false → nothing is done.
        frame_id (in, str, default ``map``): the navigation frame of the lines.
        scan_topic (in, str, default ``/scan``), topic_name (in, str, default
        ``/row_lines_raw``), robot_frame (in, str, default ``base_link``),
        lines_topic (in, str, default ``/row_lines``): the averaged walls of the gate.
        row_ends (in, int, default ``{row_ends}``): row ends so far; a change is a new
        row's entry (a tree without the key: every row is split as the first).

    Returns SUCCESS (also when disabled or without a new scan); FAILURE when the
    navigation frame or the laser is not in TF. Services: Bus, TfBuffer, and
    optionally a :class:`PerceptionConfig`.
    """

    PORTS: ClassVar[tuple[Port, ...]] = (
        input_port("enable", bool, description="Enable Clustering key"),
        input_port("frame_id", str, default="map", description="navigation frame"),
        input_port("scan_topic", str, default="/scan", description="LaserScan topic"),
        input_port("topic_name", str, default="/row_lines_raw", description="RowLines output"),
        input_port("robot_frame", str, default="base_link", description="robot frame"),
        input_port("lines_topic", str, default="/row_lines", description="averaged RowLines"),
        input_port("row_ends", int, default="{row_ends}", description="row ends detected"),
    )

    def on_setup(self, context: BtContext) -> None:
        self._bus = context.require(Bus)
        self._tf = context.require(TfBuffer)
        self._detector = RowLineDetector(context.get(PerceptionConfig))
        self._last_stamp_s: float | None = None
        self._frame_pose: Pose2D | None = None
        #: The last row's axis in ``map`` (rad), from its last averaged walls that were a row.
        self._axis_map_rad: float | None = None
        #: A row is being entered (``row_ends`` changed) and its walls are no row yet.
        self._entering = False
        self._row: int | None = None

    def update(self) -> Status:
        if not bool(self.get_input("enable")):
            return Status.SUCCESS
        scan = self._bus.latest(str(self.get_input("scan_topic")), LaserScan)
        if scan is None or scan.header.stamp_s == self._last_stamp_s:
            return Status.SUCCESS
        frame = str(self.get_input("frame_id"))
        try:
            t_nav_laser = self._tf.lookup(frame, scan.header.frame_id)
            robot = self._tf.lookup(frame, str(self.get_input("robot_frame")))
            frame_pose = self._tf.lookup("map", frame) if self._tf.has_frame("map") else Pose2D()
        except TfError as err:
            return self.fail_with(f"no transform: {err}")
        if frame_pose != self._frame_pose:
            self._detector.reset()  # a new navigation frame voids the EM warm start
            self._frame_pose = frame_pose
        self._last_stamp_s = scan.header.stamp_s
        prior = self._bus.latest(str(self.get_input("lines_topic")), RowLines)
        if prior is not None and prior.header.frame_id != frame:
            prior = None
        side = self._side_heading_rad(prior, robot, frame_pose.yaw_rad)
        lines = self._detector.detect(
            scan, t_nav_laser, robot, frame_id=frame, prior=prior, side_heading_rad=side
        )
        self._bus.publish(str(self.get_input("topic_name")), lines)
        return Status.SUCCESS

    def _side_heading_rad(
        self, prior: RowLines | None, robot: Pose2D, frame_yaw_rad: float
    ) -> float | None:
        """The heading the walls' sides are split about: from a row's entry (``row_ends``
        changed) until its averaged walls are a row, the last row's axis, kept in
        ``map``, in the direction nearer the robot's heading; else None, the robot's own
        (and before any row).

        Not for walls that stop being a row inside it: on a curved row the axis kept
        there lags the row by the distance since (a baseline run split the walls 0.24
        rad off 6 m into a 25 m-radius row and hit the wall)."""
        try:
            row: int | None = int(self.get_input("row_ends"))
        except PortError:  # a tree without the down counter's key: every row as the first
            row = None
        if row != self._row:
            self._row, self._entering = row, True
        if prior is not None and plausible_walls(prior, robot):
            assert prior.left is not None  # plausible walls are two
            assert prior.right is not None
            self._axis_map_rad = lines_axis_rad(prior.left, prior.right) + frame_yaw_rad
            self._entering = False
            return None
        if self._axis_map_rad is None or not self._entering:
            return None
        axis = self._axis_map_rad - frame_yaw_rad
        return axis if math.cos(axis - robot.yaw_rad) >= 0.0 else axis + math.pi
