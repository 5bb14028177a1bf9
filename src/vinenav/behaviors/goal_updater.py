"""``CustomGoalUpdaterAction``: the goals of §3.2.3 and §3.4.3 from the row lines (Table 3.1).

In row: one goal, eq. 3.3–3.4. End row: N goals on the circle of Fig. 3.7 over
θ_tot, turning alternately left and right (serpentine, §4.2.2), plus the two extra
goals of §3.4.3 when ``extra_goals`` is set. The maths is in
:mod:`vinenav.behaviors.goals`. The first turn's side is the tree's, or with
``first_turn="auto"`` the mission plan's (:func:`vinenav.behaviors.waypoints.first_turn_side`:
toward the plan's second row). With a :class:`~vinenav.behaviors.turns.TurnPlan`
service (the mission's: headland, speed) the end-row goals are the headland turn of
:mod:`vinenav.behaviors.turns` instead — as wide as the plan's row spacing, started
just past the row end the robot sees and sized to fit the headland — framed by the
same §3.4.3 entry goal; without one, the thesis' circle. With ``last_row`` the end
row is the last one's: no turn follows, the one goal is the turn's exit alone, along
the row to just past the end of the walls the robot sees
(:func:`~vinenav.behaviors.turns.last_row_exit_m`).
"""

from __future__ import annotations

import math
from typing import ClassVar

import numpy as np

from vinenav.behaviors.goals import (
    GoalComputationError,
    RowAxes,
    endrow_goals,
    inrow_goal,
    row_axes,
    turn_is_left,
)
from vinenav.behaviors.row_lines import latest_headland_view
from vinenav.behaviors.safety import LOST_ROW, publish_stop, stop_topic_port
from vinenav.behaviors.turns import (
    TurnPlan,
    TurnShape,
    headland_turn,
    last_row_exit_m,
    plan_spacing_m,
    trusted_walls_end_m,
    turn_shape,
    wall_end_ahead_m,
)
from vinenav.behaviors.waypoints import (
    TurnSide,
    WaypointList,
    WaypointsError,
    first_turn_side,
)
from vinenav.bt.context import BtContext
from vinenav.bt.node import BtNode, Status
from vinenav.bt.ports import Port, input_port, output_port
from vinenav.core.bus import Bus
from vinenav.core.geometry import Pose2D, wrap_angle
from vinenav.core.messages import Header, LaserScan, PointCloud2, PoseStamped, RowLines
from vinenav.core.tf import TfBuffer, TfError
from vinenav.perception import PerceptionConfig
from vinenav.perception.headland import scan_points_xy, standing_beyond_m


def _well_conditioned(lines: RowLines) -> bool:
    """Both lines within 45° of the frame's x axis (|m| ≤ 1), where y = m·x + q and
    its x extent place the walls' ends well."""
    return all(line is not None and abs(line.m) <= 1.0 for line in (lines.left, lines.right))


class CustomGoalUpdaterAction(BtNode):
    """Updates goals based on current navigation data (Table 3.1).

    Ports:
        inrow (in, bool): which goals: in-row (true) or end-row (false); the main trees
            set it literally in each subtree.
        frame_id (in, str, default ``map``): navigation frame of the goals.
        lines_topic (in, str, default ``/row_lines``): the averaged row lines.
        delta_x_m (in, float, default 2.0): Δx of eq. 3.3 (its sign follows the travel).
        goals_number (in, int, default 6): N goals on the circle.
        theta_tot_deg (in, float, default 180): θ_tot, total turn angle.
        extra_goals (in, bool, default false): add the exit and entry goals of §3.4.3.
        exit_distance_m / entry_distance_m (in, float, default 1.0 / 1.5).
        first_turn (in, str, default ``auto``): side of the first turn (§4.2.2):
            ``left``, ``right``, or ``auto`` = toward the second row of the mission's
            :class:`WaypointList` (the start row comes first), ``left`` without one.
        row_ends (in, int, default ``{row_ends}``): row ends detected so far; the
            k-th turn goes to the first side for odd k, the other for even k.
        scan_topic (in, str, default ``/scan``): with a TurnPlan, where the walls end
            is read from this scan (the headland test, :func:`wall_end_m`), and what
            stands beyond the headland in the turn's way (:meth:`_standing_ahead_m`).
        last_row (in, bool, default false): end row only: the last row's end, one goal
            along the row, ``exit_distance_m`` ahead at most (with a TurnPlan the
            turn's exit: just past the end of the walls seen; without, exactly).
        lidar_end (in, bool, default true): end row only: false when the row's end came
            from the GNSS waypoints (the hybrid's ``{lidar_end}``): the robot stands at
            the plan's row end, so the walls end at most the TurnPlan's
            ``waypoint_end_ahead_max_m`` ahead, not ``row_end_ahead_max_m``.
        cloud_topic (in, str, default ``/row_walls``): with a TurnPlan, the row's last
            wall cloud, republished when the turn is planned without its points beyond
            the walls' end (:meth:`_cut_walls`).
        stop_topic (in, str, default ``/safety_stop``): where the ``lost_row`` stop goes.
        goals (out, list[PoseStamped], default ``{goals}``).

    In a row, the travel direction (the sign of Δx, eq. 3.4) is taken from the
    robot's heading on the row's first tick and then follows the lines' axis from tick
    to tick (the direction nearer the last one), so it holds along a row that bends
    through the frame's y axis and after a recovery spins the robot. End-row goals are
    computed once per turn (per ``row_ends`` value): a retried end
    row gets the same goals (read before the lines: they need none). Returns SUCCESS
    with the goals written; FAILURE without TF, and after a ``lost_row`` stop without
    both row lines: the robot does not know where the row is.
    Services: Bus, TfBuffer, optionally a :class:`WaypointList` (for ``auto`` and the
    turn width) and a :class:`TurnPlan` (then ``exit_distance_m`` is the longest exit
    and ``theta_tot_deg`` is not used: a turn always ends turned back along the row).
    """

    PORTS: ClassVar[tuple[Port, ...]] = (
        input_port("inrow", bool, description="navigation mode key, {inrow}"),
        input_port("frame_id", str, default="map", description="navigation frame"),
        input_port("lines_topic", str, default="/row_lines", description="averaged RowLines"),
        input_port("robot_frame", str, default="base_link", description="robot frame"),
        input_port("delta_x_m", float, default=2.0, description="m, Δx of eq. 3.3, > 0"),
        input_port("goals_number", int, default=6, description="N goals on the circle, ≥ 1"),
        input_port("theta_tot_deg", float, default=180.0, description="deg, θ_tot of §3.2.3"),
        input_port("extra_goals", bool, default=False, description="§3.4.3 exit/entry goals"),
        input_port("exit_distance_m", float, default=1.0, description="m, exit goal ahead"),
        input_port("entry_distance_m", float, default=1.5, description="m, entry goal beyond G_N"),
        input_port("first_turn", str, default="auto", description="left | right | auto"),
        input_port("row_ends", int, default="{row_ends}", description="row ends detected"),
        input_port("scan_topic", str, default="/scan", description="LaserScan (wall ends)"),
        input_port("last_row", bool, default=False, description="end row: exit goal only"),
        input_port("lidar_end", bool, default=True, description="false: row end from GNSS"),
        input_port("cloud_topic", str, default="/row_walls", description="wall PointCloud2"),
        stop_topic_port(),
        output_port("goals", list[PoseStamped], default="{goals}", description="computed goals"),
    )

    def on_setup(self, context: BtContext) -> None:
        self._bus = context.require(Bus)
        self._tf = context.require(TfBuffer)
        self._clock = context.clock
        self._endrow_turn: int | None = None
        self._endrow_goals: list[PoseStamped] = []
        self._inrow_turn: int | None = None
        self._inrow_heading_map_rad = 0.0  # the row's travel direction, in map
        plan = context.get(WaypointList)
        self._plan = plan
        self._turns = context.get(TurnPlan)
        self._headland = (context.get(PerceptionConfig) or PerceptionConfig()).end_of_row
        self.last_turn: TurnShape | None = None
        try:
            self._planned_turn: TurnSide = first_turn_side(plan) if plan else "left"
        except WaypointsError as err:
            raise self.error(f"first_turn auto: {err}") from err

    def wall_end_m(
        self, lines: RowLines, robot: Pose2D, axes: RowAxes, reach_m: float
    ) -> float | None:
        """Along-row distance (m) from the robot to where its walls end.

        The nearer of the row lines' far end and, when it sees the end within
        ``reach_m``, the headland test of :mod:`vinenav.perception.headland` on the
        latest scan (free ground on both sides, across two walls each, over
        ``near_end_min_m``). The lines alone run on across a short headland into an
        aligned neighbouring block's walls, which would start the turn up to
        ``reach_m`` too late; the test alone reads the end to its 0.25 m bins. Lines
        steeper than 45° in the frame (y = m·x + q, |m| > 1: the far end of a long bent
        row) place their ends by extrapolating a steep slope and are not used.
        """
        from_lines = wall_end_ahead_m(lines, robot, axes)
        hl = self._headland.headland_test
        view = latest_headland_view(
            self._bus,
            self._tf,
            (str(self.get_input("scan_topic")), str(self.get_input("robot_frame"))),
            lines,
            robot,
            hl,
            reach_m=reach_m,
            min_free_m=hl.near_end_min_m,
        )
        if view is None or not math.isfinite(view.end_m):
            return from_lines
        if from_lines is None or not _well_conditioned(lines):
            return view.end_m
        return min(view.end_m, from_lines)

    def _walls_end_m(
        self, lines: RowLines, robot: Pose2D, axes: RowAxes, plan: TurnPlan
    ) -> float | None:
        """:meth:`wall_end_m` within the reach of the test that ended the row: the
        LiDAR's ``row_end_ahead_max_m``, or the waypoints' ``waypoint_end_ahead_max_m``."""
        cfg = plan.config
        lidar = bool(self.get_input("lidar_end"))
        reach = cfg.row_end_ahead_max_m if lidar else cfg.waypoint_end_ahead_max_m
        ahead = self.wall_end_m(lines, robot, axes, reach)
        return ahead if ahead is None or lidar else min(ahead, reach)

    def _headland_turn(
        self, lines: RowLines, robot: Pose2D, axes: RowAxes, turn: int, first_left: bool
    ) -> list[Pose2D]:
        """The turn of :mod:`vinenav.behaviors.turns`, with the §3.4.3 entry goal."""
        plan = self._turns
        assert plan is not None
        left = turn_is_left(turn, first_turn_left=first_left)
        extra = bool(self.get_input("extra_goals"))
        end_ahead = self._walls_end_m(lines, robot, axes, plan)
        trusted = trusted_walls_end_m(end_ahead, plan)
        if end_ahead is not None:  # the turn takes the walls to end there
            self._cut_walls(lines.header.frame_id, robot, axes, trusted)
        shape = turn_shape(
            axes,
            turn_left=left,
            end_ahead_m=end_ahead,
            spacing_m=plan_spacing_m(self._plan, turn),
            plan=plan,
            max_exit_m=float(self.get_input("exit_distance_m")) if extra else 0.0,
            standing_ahead_m=self._standing_ahead_m(robot, axes, trusted, left),
        )
        self.last_turn = shape
        poses = headland_turn(
            robot,
            axes,
            shape,
            turn_left=left,
            arc_goals=int(self.get_input("goals_number")),
            goal_spacing_m=plan.config.goal_spacing_m,
        )
        entry = float(self.get_input("entry_distance_m")) if extra else 0.0
        if entry > 0.0:
            last = poses[-1]
            c, s = math.cos(last.yaw_rad), math.sin(last.yaw_rad)
            poses.append(Pose2D(last.x_m + entry * c, last.y_m + entry * s, last.yaw_rad))
        return poses

    def _standing_ahead_m(
        self, robot: Pose2D, axes: RowAxes, walls_end_m: float, turn_left: bool
    ) -> float:
        """How far ahead (m) the latest scan shows something standing beyond the
        headland's free ground, across the turn's way: from the robot's row centre to
        the next row's (two distances to the turn side's wall), widened by the body's
        half width on both sides; inf without a scan or its TF.

        It looks as far as any turn reaches: the exit's clearance, a radius of at most
        the corridor, and the body. The free ground must be at least as long as the
        body is wide, or it is still the row's last plants.
        """
        plan = self._turns
        assert plan is not None
        scan = self._bus.latest(str(self.get_input("scan_topic")), LaserScan)
        if scan is None:
            return math.inf
        try:
            laser = self._tf.lookup(str(self.get_input("frame_id")), scan.header.frame_id)
        except TfError:
            return math.inf
        xy = scan_points_xy(scan, laser)
        (ux, uy), (nx, ny) = axes.u, axes.n
        dx, dy = xy[0] - robot.x_m, xy[1] - robot.y_m
        half = plan.half_width_m
        d_turn = axes.d0_m if turn_left else axes.d1_m
        band = (-half, 2.0 * d_turn + half) if turn_left else (-2.0 * d_turn - half, half)
        corridor = axes.d0_m + axes.d1_m
        return standing_beyond_m(
            dx * ux + dy * uy,
            dx * nx + dy * ny,
            self._headland.headland_test,
            from_m=walls_end_m,
            reach_m=walls_end_m + plan.config.clearance_m + corridor + half,
            band_m=band,
            free_m=2.0 * half,
        )

    def _cut_walls(self, frame: str, robot: Pose2D, axes: RowAxes, end_ahead_m: float) -> None:
        """Republish the row's last wall cloud without its points beyond the walls' end.

        No row lines are averaged in the turn, so the costmaps keep the row's last
        cloud through it; lines that ran on across the headland (into an aligned block,
        or a wall drawn on to the other one's end) would wall the turn's way out.
        """
        topic = str(self.get_input("cloud_topic"))
        cloud = self._bus.latest(topic, PointCloud2)
        if cloud is None or cloud.header.frame_id != frame or len(cloud.points) == 0:
            return
        ux, uy = axes.u
        pts = np.asarray(cloud.points, dtype=np.float64)
        ahead = (pts[:, 0] - robot.x_m) * ux + (pts[:, 1] - robot.y_m) * uy
        keep = ahead <= end_ahead_m
        if not keep.all():
            self._bus.publish(topic, PointCloud2(cloud.header, pts[keep]))

    def _last_row_exit(self, lines: RowLines, robot: Pose2D, axes: RowAxes) -> Pose2D:
        """The last row's one end-row goal: the turn's exit, facing along the row."""
        max_exit = float(self.get_input("exit_distance_m"))
        plan = self._turns
        if plan is None:
            exit_m = max(0.0, max_exit)
        else:
            ahead = self._walls_end_m(lines, robot, axes, plan)
            exit_m = last_row_exit_m(ahead, plan, max_exit)
        ux, uy = axes.u
        yaw = wrap_angle(axes.heading_rad)
        return Pose2D(robot.x_m + exit_m * ux, robot.y_m + exit_m * uy, yaw)

    def update(self) -> Status:
        frame = str(self.get_input("frame_id"))
        inrow = bool(self.get_input("inrow"))
        turn = int(self.get_input("row_ends"))
        if not inrow and turn == self._endrow_turn and self._endrow_goals:
            # A retried end row drives the same trajectory; the navigator drops the
            # goals already passed (RemovePassedGoals).
            self.set_output("goals", list(self._endrow_goals))
            return Status.SUCCESS
        lines = self._bus.latest(str(self.get_input("lines_topic")), RowLines)
        if lines is None or not lines.valid or lines.header.frame_id != frame:
            return self._lost_row(f"no row lines in {frame!r}")
        try:
            robot = self._tf.lookup(frame, str(self.get_input("robot_frame")))
            # kept in map: the frame may turn with a bending row (FixedFramePubNodeAction)
            frame_yaw = self._tf.lookup("map", frame).yaw_rad if frame != "map" else 0.0
        except TfError as err:
            return self.fail_with(f"no transform: {err}")
        first = str(self.get_input("first_turn"))
        if first == "auto":
            first = self._planned_turn
        if first not in ("left", "right"):
            raise self.error(f"first_turn must be left, right or auto, got {first!r}")
        try:
            if inrow and turn != self._inrow_turn:
                # A new row: its travel direction is latched from the heading at entry
                # and then follows the row as it bends, so a recovery that spins the
                # robot never reverses it (eq. 3.4).
                self._inrow_turn = turn
                self._inrow_heading_map_rad = robot.yaw_rad + frame_yaw
            toward = self._inrow_heading_map_rad - frame_yaw if inrow else None
            axes = row_axes(lines, robot, toward_rad=toward)
            if inrow:
                self._inrow_heading_map_rad = axes.heading_rad + frame_yaw
                poses = [inrow_goal(robot, axes, float(self.get_input("delta_x_m")))]
            elif bool(self.get_input("last_row")):
                poses = [self._last_row_exit(lines, robot, axes)]
            elif self._turns is None:
                extra = bool(self.get_input("extra_goals"))
                poses = endrow_goals(
                    robot,
                    axes,
                    goals_number=int(self.get_input("goals_number")),
                    theta_tot_rad=math.radians(float(self.get_input("theta_tot_deg"))),
                    turn_left=turn_is_left(max(1, turn), first_turn_left=first == "left"),
                    exit_m=float(self.get_input("exit_distance_m")) if extra else 0.0,
                    entry_m=float(self.get_input("entry_distance_m")) if extra else 0.0,
                )
            else:
                poses = self._headland_turn(lines, robot, axes, max(1, turn), first == "left")
        except GoalComputationError as err:
            return self.fail_with(f"no goals: {err}")
        header = Header(self._clock.now_s, frame)
        goals = [PoseStamped(header, p) for p in poses]
        if not inrow:
            self._endrow_turn, self._endrow_goals = turn, goals
        self.set_output("goals", goals)
        return Status.SUCCESS

    def _lost_row(self, detail: str) -> Status:
        """A ``lost_row`` stop: without both walls' lines the robot does not know where
        the row is (the thesis' tree failed here, and the mission ended as an error)."""
        publish_stop(self, self._bus, LOST_ROW, detail)
        return self.fail_with(detail)
