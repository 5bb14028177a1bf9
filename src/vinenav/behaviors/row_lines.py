"""``RowLinesNodeAction``: EMA row lines, wall cloud, end of row (§3.2.2, §3.4.4, Table 3.1).

Every ``/row_lines_raw`` message feeds the EMA filter (eq. 3.1–3.2) as it arrives, so
the window fills during the settling delay too. The filter (and the end-of-row
detector) restart when raw lines resume after a pause (clustering is disabled in the
turns, and ``local`` is recomputed at the next row's entry): a new row. When the
navigation frame moves without a pause (it turned with a bending row,
``FixedFramePubNodeAction`` ``follow``), the filter's window is re-expressed in the
new frame instead and the end-of-row detector restarts.

On each tick the node publishes the averaged lines (``/row_lines``) and the artificial
wall cloud (``/row_walls``, N points per line between x_min and x_max) and, with
``detect_end`` (position agnostic), runs the §3.4.4 end-of-row test on the latest
raw lines: on detection it writes ``inrow = false`` so the end-row subtree runs on
the next tick. With the headland test on (``EndOfRowConfig.headland``) it also reads
the latest ``/scan`` in the robot's frame and the walls' axes from the last average
both of whose walls held ``min_samples`` samples (a stray line at the row's end may
restart a window; the walls it replaced still tell where the row runs). Near the
planned row end — the robot has come within ``near_end_window_m`` of the row's chord
from the mission's :class:`WaypointList` (the k-th row of the plan for ``row_ends`` =
k), measured as the path driven in ``map`` since ``row_ends`` last changed (odometry's
heading drifts and bends the chord; the wheels' distance holds) — a shorter free
stretch is a headland: a 2.5 m
headland before an aligned block leaves 2.0 m of free ground, which two missing
plants in a row also leave, so only there is the shorter test trusted.

Near the planned row end the headland test also runs without ``detect_end`` (the
baseline, the hybrid on GNSS), reading ``lines_reach_m`` ahead, and a raw line that
reaches past its side's wall end by more than that free stretch never enters the
filter (:class:`~vinenav.perception.headland.WallsEnd`): fitted from the row's last
plants across the headland to an aligned block's walls, such a line passes the
filter's gates on a curved row, turns the averaged wall, and the turn planned from it
leaves the robot at the next row's entry heading across it (docs/decisions.md, "A row
line never crosses the headland").
"""

from __future__ import annotations

import math
from typing import ClassVar

from vinenav.behaviors.goals import travel_sign
from vinenav.behaviors.waypoints import WaypointList, row_chords_m
from vinenav.bt.context import BtContext
from vinenav.bt.errors import PortError
from vinenav.bt.node import BtNode, Status
from vinenav.bt.ports import Port, input_port, output_port
from vinenav.core.bus import Bus
from vinenav.core.geometry import Pose2D
from vinenav.core.messages import Header, LaserScan, PointCloud2, RowLines
from vinenav.core.tf import TfBuffer, TfError
from vinenav.perception import EndOfRowDetector, EndOfRowEvent, PerceptionConfig, RowLinesFilter
from vinenav.perception.config import HeadlandConfig
from vinenav.perception.headland import (
    HeadlandView,
    WallsEnd,
    scan_headland_view,
    wall_axes,
    walls_end,
)


def latest_headland_view(
    bus: Bus,
    tf: TfBuffer,
    topics: tuple[str, str],
    lines: RowLines,
    robot: Pose2D,
    cfg: HeadlandConfig,
    *,
    reach_m: float,
    min_free_m: float,
) -> HeadlandView | None:
    """The headland test on the latest scan (``topics``: its topic and the robot frame)
    around the walls of ``lines``; None without both walls, a scan or its TF."""
    axes = wall_axes(lines, robot)
    scan_topic, robot_frame = topics
    scan = bus.latest(scan_topic, LaserScan)
    if axes is None or scan is None:
        return None
    try:
        base_laser = tf.lookup(robot_frame, scan.header.frame_id)
    except TfError:
        return None
    return scan_headland_view(scan, base_laser, axes, cfg, reach_m=reach_m, min_free_m=min_free_m)


class RowLinesNodeAction(BtNode):
    """Publishes PointCloud2 data from the received row line equations (Table 3.1).

    Ports:
        frame_id (in, str, default ``map``): navigation frame.
        input_topic (in, default ``/row_lines_raw``), lines_topic (in, default
        ``/row_lines``), cloud_topic (in, default ``/row_walls``).
        points_per_line (in, int, default 0 = the filter config's N).
        detect_end (in, bool, default false): run the §3.4.4 end-of-row test.
        reset_after_gap_s (in, float, default 0.5): a pause in the raw lines longer
            than this restarts the filter (a new row).
        scan_topic (in, str, default ``/scan``): the LaserScan of the headland test.
        row_ends (in, int, default ``{row_ends}``): row ends so far (which planned row).
        inrow (out, bool, default ``{inrow}``): written ``false`` at the end of the row.

    Returns SUCCESS when both averaged lines exist, RUNNING while waiting for them.
    Services: Bus, TfBuffer, optionally a :class:`PerceptionConfig`.
    """

    PORTS: ClassVar[tuple[Port, ...]] = (
        input_port("frame_id", str, default="map", description="navigation frame"),
        input_port("input_topic", str, default="/row_lines_raw", description="raw RowLines"),
        input_port("lines_topic", str, default="/row_lines", description="averaged RowLines"),
        input_port("cloud_topic", str, default="/row_walls", description="wall PointCloud2"),
        input_port("points_per_line", int, default=0, description="N wall points per line"),
        input_port("detect_end", bool, default=False, description="§3.4.4 end-of-row test"),
        input_port("reset_after_gap_s", float, default=0.5, description="s, pause that restarts"),
        input_port("robot_frame", str, default="base_link", description="robot frame"),
        input_port("scan_topic", str, default="/scan", description="LaserScan (headland test)"),
        input_port("row_ends", int, default="{row_ends}", description="row ends detected"),
        output_port("inrow", bool, default="{inrow}", description="navigation mode key"),
    )

    def on_setup(self, context: BtContext) -> None:
        self._bus = context.require(Bus)
        self._tf = context.require(TfBuffer)
        cfg = context.get(PerceptionConfig) or PerceptionConfig()
        self._filter = RowLinesFilter(cfg.filter)
        self._end = EndOfRowDetector(cfg.end_of_row)
        self._min_samples = cfg.end_of_row.min_samples
        self._good: RowLines | None = None
        plan = context.get(WaypointList)
        self._chords_m = row_chords_m(plan) if plan is not None else []
        self._frame = str(self.get_input("frame_id"))
        self._robot_frame = str(self.get_input("robot_frame"))
        self._gap_s = float(self.get_input("reset_after_gap_s"))
        self._frame_pose: Pose2D | None = None
        self._last_raw: RowLines | None = None
        self._last_used_stamp_s: float | None = None
        self._needs_end_reset = True
        #: Where the last near-end headland view saw the walls end (None: not seen).
        self._walls_end: WallsEnd | None = None
        #: m, path driven in ``map`` since ``row_ends`` last changed (the row's entry).
        self.travelled_m = 0.0
        self._travel: tuple[int | None, Pose2D] | None = None  # row_ends, robot in map
        #: Every end-of-row detection of the mission (for the record).
        self.events: list[EndOfRowEvent] = []
        self._bus.subscribe(str(self.get_input("input_topic")), self._on_raw)

    def _on_raw(self, msg: RowLines) -> None:
        if msg.header.frame_id != self._frame:
            return
        try:
            robot = self._tf.lookup(self._frame, self._robot_frame)
            frame_pose = self._tf.lookup("map", self._frame)
        except TfError:
            return
        last = self._last_raw
        gap = last is None or msg.header.stamp_s - last.header.stamp_s > self._gap_s
        if gap or self._frame_pose is None:
            self._filter.reset()
            self._good, self._walls_end = None, None
            self._needs_end_reset = True
        elif frame_pose != self._frame_pose:  # the frame turned with the row: same row
            self._filter.reframe(self._frame_pose.inverse().compose(frame_pose))
            self._good, self._walls_end = None, None
            self._needs_end_reset = True
        self._frame_pose = frame_pose
        self._filter.update(self._short_of_headland(msg), robot)
        self._last_raw = msg

    def update(self) -> Status:
        try:
            robot = self._tf.lookup(self._frame, self._robot_frame)
        except TfError as err:
            return self.fail_with(f"no transform: {err}")
        self._drive()
        if self._needs_end_reset:
            self._end.reset(travel_sign(robot.yaw_rad))
            self._needs_end_reset = False
        average = self._filter.average()
        if average.valid and min(self._filter.samples) >= self._min_samples:
            self._good = average
        stamp = average.header.stamp_s
        self._bus.publish(
            str(self.get_input("lines_topic")),
            RowLines(Header(stamp, self._frame), average.left, average.right),
        )
        n = int(self.get_input("points_per_line"))
        near_end = self._near_planned_end()  # a wall whose last plants are missing ends there too
        cloud = self._filter.wall_cloud(n if n > 0 else None, robot, ends_together=near_end)
        self._bus.publish(
            str(self.get_input("cloud_topic")), PointCloud2(Header(stamp, self._frame), cloud)
        )
        raw = self._last_raw
        detect = bool(self.get_input("detect_end"))
        if (
            (detect or near_end)
            and raw is not None
            and raw.header.stamp_s != self._last_used_stamp_s
            and not self._end.detected
        ):
            self._last_used_stamp_s = raw.header.stamp_s
            view = self._headland(robot, near_end) if self._end.config.headland else None
            if near_end and view is not None and self._good is not None:
                free = self._end.config.headland_test.near_end_min_m
                self._walls_end = walls_end(self._good, robot, view, free)
            if view is not None:
                view = view.within(self._end.config.x_end_threshold_m)
                if near_end and view.end_m <= 0.0:
                    # the shorter near-end stretch, met beside the robot on both sides:
                    # a gap the window's opening made long enough, not a headland ahead
                    view = None
            if detect and self._end.update(raw, average, self._filter.samples, robot.x_m, view):
                if self._end.event is not None:
                    self.events.append(self._end.event)
                self.set_output("inrow", False)
        return Status.SUCCESS if average.valid else Status.RUNNING

    def _headland(self, robot: Pose2D, near_end: bool) -> HeadlandView | None:
        """The latest scan's :class:`HeadlandView` (None without good walls, scan or TF);
        ``near_end``: within the plan's near-end window, where the shorter free run counts."""
        good = self._good
        if good is None:
            return None
        cfg = self._end.config
        hl = cfg.headland_test
        free_m = hl.near_end_min_m if near_end else hl.headland_min_m
        reach_m = (
            max(hl.lines_reach_m, cfg.x_end_threshold_m) if near_end else cfg.x_end_threshold_m
        )
        return latest_headland_view(
            self._bus,
            self._tf,
            (str(self.get_input("scan_topic")), self._robot_frame),
            good,
            robot,
            hl,
            reach_m=reach_m,
            min_free_m=free_m,
        )

    def _short_of_headland(self, msg: RowLines) -> RowLines:
        """``msg`` without a line that reaches across the headland the last near-end
        view saw (:meth:`WallsEnd.crosses`): fitted through the free ground to whatever
        stands beyond, it would turn the row's averaged wall, and the headland turn
        planned from it, toward the next block's walls."""
        ends = self._walls_end
        if ends is None:
            return msg
        left = None if ends.crosses(msg.left, left=True) else msg.left
        right = None if ends.crosses(msg.right, left=False) else msg.right
        if left is msg.left and right is msg.right:
            return msg
        return RowLines(msg.header, left, right)

    def _drive(self) -> None:
        """Add the robot's step in ``map`` since the last tick to ``travelled_m``;
        restart it on a new row (``row_ends`` changed)."""
        try:
            row: int | None = int(self.get_input("row_ends"))
        except PortError:
            row = None
        try:
            pose = self._tf.lookup("map", self._robot_frame)
        except TfError:
            return
        last = self._travel
        if last is None or last[0] != row:
            self.travelled_m = 0.0
        else:
            self.travelled_m += math.hypot(pose.x_m - last[1].x_m, pose.y_m - last[1].y_m)
        self._travel = (row, pose)

    def _near_planned_end(self) -> bool:
        """True once the path driven since the row's entry comes within
        ``near_end_window_m`` of the planned row's chord (False without a plan).

        The path, not the displacement in the navigation frame: odometry's heading
        drifts (the IMU's yaw-rate bias, a skid-steer track error), which bends the
        odometry path and shortens its chord (3.5 m over a 100 m row bent 57°), while
        the distance the wheels measure stays within a fraction of a percent. The path
        is never shorter than the chord, so the shorter test is never opened late.
        """
        try:
            k = int(self.get_input("row_ends"))
        except PortError:  # a tree without the down counter's key: no plan position
            return False
        if not 0 <= k < len(self._chords_m):
            return False
        window = self._end.config.headland_test.near_end_window_m
        return self.travelled_m >= self._chords_m[k] - window
