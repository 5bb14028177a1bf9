"""``FixedFramePubNodeAction``: the dynamic navigation frame ``local`` (§3.4.3, Table 3.1).

Copies the transform between two existing frames (``map → base_link``), stores it
on the blackboard and publishes it as ``map → local`` on every tick. With
``update = true`` it first recomputes the copy: at start-up (*Fallback First TF*)
and when the end-row trajectory is completed (Fig. 3.14), so the robot always
drives along +x of ``local``.

With ``follow = true`` (the main trees bind it to ``{inrow}``) the copy is also
recomputed when the row — the axis of the averaged row lines on ``lines_topic``, as
:func:`~vinenav.behaviors.goals.row_axes` reads it — runs more than
``max_heading_deg`` off the published frame's x axis: the frame moves to the robot,
turned onto the row (the direction with the frame's +x component, the travel's). The
frame follows a row that bends (issue 12), and not the robot's own heading, which a
recovery spin or a detour round a person swings as far — and which, through the row
filter's heading gate, can swing the averaged lines too. So a turn of the lines is
taken for the row's only when a row can bend that far: over the distance driven since
the copy at no more than ``max_curvature_1pm`` (twice the 0.05 1/m of the curved rows
issue 12 asks for), with the robot heading along the new axis (within
``max_misalignment_deg``). The row lines are
``y = m·x + q`` in this frame (§3.2.2), which cannot hold a wall near the frame's y
axis: a 100 m row bent 57°, entered 30° off its direction, ends at 87° in a frame
fixed at the entry, where the lines' slope flips sign from one scan to the next. The
row-lines node re-expresses its window in the new frame
(:meth:`~vinenav.perception.row_filter.RowLinesFilter.reframe`), so nothing is lost.
"""

from __future__ import annotations

import math
from typing import ClassVar

from vinenav.behaviors.goals import lines_axis_rad
from vinenav.bt.context import BtContext
from vinenav.bt.errors import PortError
from vinenav.bt.node import BtNode, Status
from vinenav.bt.ports import Port, inout_port, input_port
from vinenav.core.bus import Bus
from vinenav.core.geometry import Pose2D, wrap_angle
from vinenav.core.messages import RowLines
from vinenav.core.tf import TfBuffer, TfError


class FixedFramePubNodeAction(BtNode):
    """Publishes a static transform between two frames (Table 3.1).

    Ports:
        parent_frame (in, str, default ``map``), child_frame (in, str, default
        ``base_link``): the transform copied.
        frame_id (in, str, default ``local``): the frame published under ``parent_frame``.
        update (in, bool, default false): recompute the copy on this tick.
        follow (in, bool, default false): recompute it when the row lines' axis in
            ``frame_id`` turns past ``max_heading_deg``.
        max_heading_deg (in, float, default 60): deg, in (0, 90).
        max_curvature_1pm (in, float, default 0.1): 1/m, > 0.
        max_misalignment_deg (in, float, default 20): deg, in (0, 90).
        lines_topic (in, str, default ``/row_lines``): the averaged RowLines.
        transform (inout, Pose2D, default ``{local_transform}``): the stored copy.

    Returns SUCCESS after publishing; FAILURE when there is nothing to publish yet and
    the copy cannot be computed (frames not in TF). Services: TfBuffer, Bus (for
    ``follow``).
    """

    PORTS: ClassVar[tuple[Port, ...]] = (
        input_port("parent_frame", str, default="map", description="parent of the copy"),
        input_port("child_frame", str, default="base_link", description="frame copied"),
        input_port("frame_id", str, default="local", description="frame published"),
        input_port("update", bool, default=False, description="recompute the copy now"),
        input_port("follow", bool, default=False, description="follow the robot's heading"),
        input_port(
            "max_heading_deg", float, default=60.0, description="deg, row angle that re-copies"
        ),
        input_port(
            "max_curvature_1pm", float, default=0.1, description="1/m, fastest row bend, > 0"
        ),
        input_port(
            "max_misalignment_deg", float, default=20.0, description="deg, robot vs new axis"
        ),
        input_port("lines_topic", str, default="/row_lines", description="averaged RowLines"),
        inout_port("transform", Pose2D, default="{local_transform}", description="stored copy"),
    )

    def on_setup(self, context: BtContext) -> None:
        self._tf = context.require(TfBuffer)
        self._bus = context.get(Bus)
        self._clock = context.clock
        self._copy: Pose2D | None = None
        self._copied_at_s = -math.inf

    def _stored(self) -> Pose2D | None:
        try:
            value = self.get_input("transform")
        except PortError:
            return None
        return value if isinstance(value, Pose2D) else None

    def update(self) -> Status:
        parent = str(self.get_input("parent_frame"))
        stored = self._stored()
        if bool(self.get_input("update")) or stored is None:
            try:
                stored = self._tf.lookup(parent, str(self.get_input("child_frame")))
            except TfError as err:
                return self.fail_with(f"no transform: {err}")
            self.set_output("transform", stored)
        elif bool(self.get_input("follow")):
            turned = self._turned(stored)
            if turned is not None:
                stored = turned
                self.set_output("transform", stored)
        if stored != self._copy:  # a new copy (here or by another node: a row's entry)
            self._copy, self._copied_at_s = stored, self._clock.now_s
        self._tf.set_transform(parent, str(self.get_input("frame_id")), stored, self._clock.now_s)
        return Status.SUCCESS

    def _turned(self, stored: Pose2D) -> Pose2D | None:
        """The frame moved to the robot and turned onto the row, when the row's axis
        runs more than ``max_heading_deg`` off the frame's x axis; else None."""
        limit = float(self.get_input("max_heading_deg"))
        kappa = float(self.get_input("max_curvature_1pm"))
        misaligned = float(self.get_input("max_misalignment_deg"))
        for name, value, ok in (
            ("max_heading_deg", limit, 0.0 < limit < 90.0),
            ("max_curvature_1pm", kappa, kappa > 0.0),
            ("max_misalignment_deg", misaligned, 0.0 < misaligned < 90.0),
        ):
            if not ok:
                raise self.error(f"{name} out of range, got {value}")
        frame = str(self.get_input("frame_id"))
        lines = (
            None
            if self._bus is None
            else self._bus.latest(str(self.get_input("lines_topic")), RowLines)
        )
        # only lines fitted since the copy: older ones are in the frame's former pose
        if lines is None or lines.header.frame_id != frame:
            return None
        if not lines.header.stamp_s > self._copied_at_s:
            return None
        left, right = lines.left, lines.right
        if left is None or right is None:
            return None
        axis = lines_axis_rad(left, right)
        if abs(axis) <= math.radians(limit):
            return None
        try:
            robot = self._tf.lookup(
                str(self.get_input("parent_frame")), str(self.get_input("child_frame"))
            )
        except TfError:
            return None
        driven_m = math.hypot(robot.x_m - stored.x_m, robot.y_m - stored.y_m)
        off_axis_rad = wrap_angle(robot.yaw_rad - stored.yaw_rad - axis)
        if abs(axis) > kappa * driven_m or abs(off_axis_rad) > math.radians(misaligned):
            return None  # faster than a row bends, or not driven along: not the row
        return Pose2D(robot.x_m, robot.y_m, wrap_angle(stored.yaw_rad + axis))
