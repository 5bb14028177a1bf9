"""``ClusteringNodeAction``: scan → two clusters → two line equations (§3.2.2, Table 3.1).

Each tick with clustering enabled and a new ``/scan``: the box-filtered scan is
projected into the navigation frame, split by the 2-Gaussian EM and one line fitted
per cluster (:class:`vinenav.perception.RowLineDetector`); the lines (m, q, x_min,
x_max) are published on ``/row_lines_raw``. With the config's ``wall_gate_m`` the
averaged walls of the last tick (``/row_lines``, in the same frame) gate the points.
"""

from __future__ import annotations

from typing import ClassVar

from vinenav.bt.context import BtContext
from vinenav.bt.node import BtNode, Status
from vinenav.bt.ports import Port, input_port
from vinenav.core.bus import Bus
from vinenav.core.geometry import Pose2D
from vinenav.core.messages import LaserScan, RowLines
from vinenav.core.tf import TfBuffer, TfError
from vinenav.perception import PerceptionConfig, RowLineDetector


class ClusteringNodeAction(BtNode):
    """Clusters LiDAR data and publishes the row line equations (Table 3.1).

    Ports:
        enable (in, bool): the *Enable Clustering* key; false → nothing is done.
        frame_id (in, str, default ``map``): the navigation frame of the lines.
        scan_topic (in, str, default ``/scan``), topic_name (in, str, default
        ``/row_lines_raw``), robot_frame (in, str, default ``base_link``),
        lines_topic (in, str, default ``/row_lines``): the averaged walls of the gate.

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
    )

    def on_setup(self, context: BtContext) -> None:
        self._bus = context.require(Bus)
        self._tf = context.require(TfBuffer)
        self._detector = RowLineDetector(context.get(PerceptionConfig))
        self._last_stamp_s: float | None = None
        self._frame_pose: Pose2D | None = None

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
        lines = self._detector.detect(scan, t_nav_laser, robot, frame_id=frame, prior=prior)
        self._bus.publish(str(self.get_input("topic_name")), lines)
        return Status.SUCCESS
