"""Where the headland turn starts when an aligned block's walls continue the row, and
the path the row-lines node measures for its near-end window (issue 12).

The robot stands in its row's centre at x = 18 m heading +x in ``local``; the walls
(y = ±1.4 m and the next ones at ±4.2 m) end at x = 18.3 m, and an aligned
neighbouring block resumes them 2.5 m further (x = 20.8 m). The row lines, fitted on a
window that reaches into the next block, run on to x = 20 m. Hand-computed: the scan's
headland test puts the wall end at the first 0.25 m bin past the last point, 0.5 m
ahead of the robot (nearer than the lines' end), so the exit goal is 0.5 + clearance
(0.35 m) ahead: x = 18.85 m.
From the lines alone, the end would be capped at row_end_ahead_max_m (0.6 m) and the
turn would start at x = 18.95 m; without a scan that is what the planner falls back to.
After the last row no turn follows: the one goal is that same exit, facing along the row.
Near the plan's row end the node drops a raw line that reaches across that headland.
Seen in the scan, that block also narrows the turn: it keeps the body clear of it.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from tests.perception.synthetic import point_scan
from vinenav.behaviors import CustomGoalUpdaterAction, RowLinesNodeAction
from vinenav.behaviors.turns import TurnConfig, TurnPlan
from vinenav.behaviors.waypoints import GnssWaypoint, WaypointList
from vinenav.bt import Blackboard, BtContext
from vinenav.core.bus import Bus
from vinenav.core.clock import Clock
from vinenav.core.geodesy import GeodeticPoint, enu_to_geodetic
from vinenav.core.geometry import Pose2D
from vinenav.core.messages import Header, LaserScan, PointCloud2, RowLine, RowLines
from vinenav.core.tf import TfBuffer
from vinenav.perception import PerceptionConfig
from vinenav.perception.config import EndOfRowConfig

ROBOT_X_M = 18.0
WALL_END_X_M = 18.3
NEXT_BLOCK_X_M = 20.8


def _wall_points() -> np.ndarray:
    """(x, y) of every wall point in the robot's (and laser's) frame."""
    x = np.concatenate(
        [np.arange(12.0, WALL_END_X_M + 1e-9, 0.1), np.arange(NEXT_BLOCK_X_M, 26.0, 0.1)]
    )
    points = [np.column_stack([x - ROBOT_X_M, np.full(len(x), y)]) for y in (1.4, -1.4, 4.2, -4.2)]
    return np.concatenate(points)


def _goals(
    *,
    with_scan: bool,
    lines_end_x_m: float = 20.0,
    last_row: bool = False,
    lidar_end: bool = True,
    bus: Bus | None = None,
) -> list[Pose2D]:
    clock, tf = Clock(), TfBuffer()
    bus = Bus() if bus is None else bus
    bb = Blackboard()
    plan = TurnPlan(TurnConfig(), headland_m=2.5, speed_mps=0.5, half_width_m=0.2159)
    ctx = BtContext.of(clock, bus, tf, plan, blackboard=bb)
    tf.set_transform("map", "local", Pose2D(), 0.0)
    tf.set_transform("local", "base_link", Pose2D(ROBOT_X_M, 0.0, 0.0), 0.0)
    tf.set_transform("base_link", "laser", Pose2D(), 0.0)
    bus.publish(
        "/row_lines",
        RowLines(
            Header(0.0, "local"),
            RowLine(0.0, 1.4, 0.0, lines_end_x_m),
            RowLine(0.0, -1.4, 0.0, lines_end_x_m),
        ),
    )
    if with_scan:
        bus.publish("/scan", point_scan(_wall_points()))
    bb.set("inrow", False)
    bb.set("row_ends", 1)
    node = CustomGoalUpdaterAction()
    attrs = {"inrow": "false", "frame_id": "local", "extra_goals": "true", "first_turn": "left"}
    if last_row:
        attrs["last_row"] = "true"
    if not lidar_end:
        attrs["lidar_end"] = "false"
    node.bind(bb, attrs)
    node.setup(context=ctx)
    for _ in node.tick():
        pass
    return [g.pose for g in bb.get("goals")]


def _exit_x_m(*, with_scan: bool, lines_end_x_m: float = 20.0) -> float:
    return _goals(with_scan=with_scan, lines_end_x_m=lines_end_x_m)[0].x_m


def test_the_turn_starts_past_the_wall_end_the_scan_shows_not_the_lines_far_end() -> None:
    assert _exit_x_m(with_scan=True) == pytest.approx(ROBOT_X_M + 0.5 + 0.35)


def test_lines_ending_nearer_than_the_scans_bin_boundary_are_used() -> None:
    assert _exit_x_m(with_scan=True, lines_end_x_m=18.2) == pytest.approx(18.2 + 0.35)


def test_without_a_scan_the_lines_far_end_capped_at_the_end_test_reach_is_used() -> None:
    assert _exit_x_m(with_scan=False) == pytest.approx(ROBOT_X_M + 0.6 + 0.35)


def test_the_turn_keeps_the_body_and_its_margins_short_of_the_block_it_sees() -> None:
    # The half circle (0.35 + 1.4 m past the walls' end at 18.5 m) would reach 20.25 m,
    # the body's side 20.47 m: 0.33 m from the block's first plant. Seen in the scan,
    # the farthest goal keeps the half width, the margin and the overshoot short of it.
    far_x_m = max(g.x_m for g in _goals(with_scan=True))
    assert far_x_m == pytest.approx(NEXT_BLOCK_X_M - 0.2159 - 0.3 - 0.5 * 0.2)
    bus = Bus()
    bus.publish("/scan", point_scan(_wall_points()[_wall_points()[:, 0] < 1.0]))
    assert max(g.x_m for g in _goals(with_scan=False, bus=bus)) == pytest.approx(20.25)


@pytest.mark.parametrize(("with_scan", "exit_x_m"), [(True, 18.85), (False, 18.95)])
def test_after_the_last_row_the_robot_drives_the_turns_exit_alone(
    with_scan: bool, exit_x_m: float
) -> None:
    (goal,) = _goals(with_scan=with_scan, last_row=True)
    assert (goal.x_m, goal.y_m, goal.yaw_rad) == pytest.approx((exit_x_m, 0.0, 0.0))


@pytest.mark.parametrize("last_row", [False, True])
def test_a_row_end_from_the_waypoints_caps_the_walls_end_at_its_own_reach(last_row: bool) -> None:
    # The hybrid ended the row on GNSS: the robot stands at the plan's row end, so the
    # walls end at most waypoint_end_ahead_max_m (0.35 m) ahead, whatever the scan's
    # 0.25 m bins (0.5 m) or the lines (2 m) say: the exit is 0.35 + 0.35 m ahead.
    goal = _goals(with_scan=True, last_row=last_row, lidar_end=False)[0]
    assert goal.x_m == pytest.approx(ROBOT_X_M + 0.35 + 0.35)
    goal = _goals(with_scan=False, last_row=last_row, lidar_end=False)[0]
    assert goal.x_m == pytest.approx(ROBOT_X_M + 0.35 + 0.35)


def _wall_cloud(x_from_m: float, x_to_m: float) -> np.ndarray:
    """The artificial walls at y = ±1.4 m from ``x_from_m`` to ``x_to_m``, 0.1 m apart."""
    x = np.arange(x_from_m, x_to_m + 1e-9, 0.1)
    walls = [np.column_stack([x, np.full(len(x), y), np.zeros(len(x))]) for y in (1.4, -1.4)]
    return np.concatenate(walls)


@pytest.mark.parametrize(("with_scan", "end_x_m"), [(True, 18.5), (False, 18.6)])
def test_the_rows_last_wall_cloud_ends_where_the_turn_takes_the_walls_to_end(
    with_scan: bool, end_x_m: float
) -> None:
    # The row's last cloud ran on with the lines into the next block (x = 20 m). No
    # lines are averaged in the turn, so the costmaps would keep it and wall the
    # turn's way out: planning the turn republishes it cut where the turn takes the
    # walls to end (the scan's 0.5 m, or the lines' end capped at 0.6 m).
    bus = Bus()
    bus.publish("/row_walls", PointCloud2(Header(0.0, "local"), _wall_cloud(12.0, 20.0)))
    _goals(with_scan=with_scan, bus=bus)
    cloud = bus.latest("/row_walls", PointCloud2)
    assert cloud is not None
    assert cloud.header.frame_id == "local"
    np.testing.assert_allclose(cloud.points, _wall_cloud(12.0, end_x_m), atol=1e-9)


def test_the_row_lines_node_measures_the_path_driven_since_the_rows_entry() -> None:
    """The near-end window reads the path driven in map, which odometry's heading drift
    leaves intact: a quarter circle of radius 10 m is 15.71 m of path for a 14.14 m chord."""
    clock, bus, tf = Clock(), Bus(), TfBuffer()
    bb = Blackboard()
    bb.set("row_ends", 0)
    ctx = BtContext.of(clock, bus, tf, blackboard=bb)
    node = RowLinesNodeAction()
    node.bind(bb, {"frame_id": "local"})
    node.setup(context=ctx)
    tf.set_transform("map", "local", Pose2D(), 0.0)
    for k in range(91):  # 1° steps along the quarter circle x = 10 sin θ, y = 10 (1 − cos θ)
        theta = np.radians(k)
        tf.set_transform(
            "local", "base_link", Pose2D(10 * np.sin(theta), 10 * (1 - np.cos(theta)), theta), 0.0
        )
        for _ in node.tick():
            pass
    assert node.travelled_m == pytest.approx(10 * np.pi / 2, rel=1e-4)
    # the frame turning with the row changes nothing; a new row (row_ends) restarts it
    tf.set_transform("map", "local", Pose2D(10.0, 10.0, np.pi / 2), 0.0)
    tf.set_transform("local", "base_link", Pose2D(0.0, 0.0, 0.0), 0.0)  # still (10, 10)
    for _ in node.tick():
        pass
    assert node.travelled_m == pytest.approx(10 * np.pi / 2, rel=1e-4)
    bb.set("row_ends", 1)
    for _ in node.tick():
        pass
    assert node.travelled_m == 0.0
    tf.set_transform("local", "base_link", Pose2D(1.0, 0.0, 0.0), 0.0)
    for _ in node.tick():
        pass
    assert node.travelled_m == pytest.approx(1.0)


def _near_end_node(
    row_length_m: float, attrs: dict[str, str]
) -> tuple[Clock, Bus, TfBuffer, Blackboard, RowLinesNodeAction]:
    """A row-lines node in ``local`` (= map) on row 1 of a plan whose row runs from
    x = 0 to ``row_length_m``, with the headland test on; the laser at base_link."""
    clock, bus, tf = Clock(), Bus(), TfBuffer()
    origin = GeodeticPoint(45.0, 7.6, 240.0)
    ends = [enu_to_geodetic(origin, x, 0.0) for x in (0.0, row_length_m)]
    plan = WaypointList(
        tuple(
            GnssWaypoint(1, k, p.latitude_deg, p.longitude_deg)  # type: ignore[arg-type]
            for k, p in zip(("start", "end"), ends, strict=True)
        )
    )
    bb = Blackboard()
    bb.set("row_ends", 0)
    node = RowLinesNodeAction()
    node.bind(bb, {"frame_id": "local", **attrs})
    perception = PerceptionConfig(end_of_row=EndOfRowConfig(near_x_end=False, headland=True))
    node.setup(context=BtContext.of(clock, bus, tf, plan, perception, blackboard=bb))
    tf.set_transform("map", "local", Pose2D(), 0.0)
    tf.set_transform("base_link", "laser", Pose2D(), 0.0)
    return clock, bus, tf, bb, node


def _right_wall_after_driving_up(row_length_m: float) -> RowLine:
    """The averaged right wall once the robot has driven from x = 0 to its place at
    x = 18 m, with the walls' lines in every scan, and then sees a line that leaves its
    wall's last plant and runs 6° across the headland onto the next block (through
    (18.3, −1.4), 6 m long: within the filter's gates, 0.03 m off at the robot)."""
    clock, bus, tf, _bb, node = _near_end_node(row_length_m, {})
    bus.publish("/scan", point_scan(_wall_points()))
    for x in np.arange(0.0, ROBOT_X_M + 1e-9, 0.1):
        clock.advance(0.1)
        tf.set_transform("local", "base_link", Pose2D(float(x), 0.0, 0.0), clock.now_s)
        far = min(float(x) + 6.0, WALL_END_X_M)
        walls = (RowLine(0.0, 1.4, x - 2.0, far), RowLine(0.0, -1.4, x - 2.0, far))
        bus.publish("/row_lines_raw", RowLines(Header(clock.now_s, "local"), *walls))
        for _ in node.tick():
            pass
    m = math.tan(math.radians(6.0))
    across = RowLine(m, -1.4 - m * WALL_END_X_M, 14.0, 20.0)
    for _ in range(10):
        clock.advance(0.1)
        bus.publish("/row_lines_raw", RowLines(Header(clock.now_s, "local"), walls[0], across))
        for _ in node.tick():
            pass
    right = bus.latest("/row_lines", RowLines)
    assert right is not None
    assert right.right is not None
    return right.right


def test_near_the_planned_end_a_line_across_the_headland_is_no_wall() -> None:
    # Near the plan's row end (20 m: the robot is within the 3 m window) the headland
    # view sees the right wall end 0.5 m ahead and 2.5 m of free ground: the line
    # reaching 2 m past the end is dropped, and the wall stays along the row.
    assert math.atan(_right_wall_after_driving_up(20.0).m) == pytest.approx(0.0, abs=1e-9)
    # Far from it (a 40 m row) nothing is dropped: the gates take the line, and the
    # averaged wall turns toward the next block.
    assert math.degrees(math.atan(_right_wall_after_driving_up(40.0).m)) > 3.0


def _end_detected(gap_from_m: float, gap_to_m: float) -> bool:
    """Whether the node ends the row with the robot 2 m before a 20 m row's planned end
    (inside the near-end window) and both sides' walls missing from ``gap_from_m`` to
    ``gap_to_m`` along the row, relative to the robot, the walls going on beyond."""
    clock, bus, tf, bb, node = _near_end_node(20.0, {"detect_end": "true"})

    def scan_of(s: np.ndarray) -> LaserScan:
        walls_xy = [np.column_stack([s, np.full(len(s), y)]) for y in (1.4, -1.4, 4.2, -4.2)]
        return point_scan(np.concatenate(walls_xy))

    s = np.arange(-6.0, 6.0, 0.1)
    full, gapped = scan_of(s), scan_of(s[(s < gap_from_m) | (s > gap_to_m)])
    walls = (RowLine(0.0, 1.4, -2.0, 6.0), RowLine(0.0, -1.4, -2.0, 6.0))
    x = 0.0
    while x < 18.0 + 1e-9:  # drive up to x = 18 m (the gap in the scans from 16 m on)
        clock.advance(0.1)
        tf.set_transform("local", "base_link", Pose2D(x, 0.0, 0.0), clock.now_s)
        bus.publish("/scan", full if x < 16.0 else gapped)
        bus.publish("/row_lines_raw", RowLines(Header(clock.now_s, "local"), *walls))
        for _ in node.tick():
            pass
        x += 0.1
    for _ in range(5):  # standing there, five more scans
        clock.advance(0.1)
        bus.publish("/row_lines_raw", RowLines(Header(clock.now_s, "local"), *walls))
        for _ in node.tick():
            pass
    return bb.get("inrow", True) is False


def test_near_the_planned_end_a_gap_met_beside_the_robot_is_no_headland() -> None:
    # Both walls missing from 1 m behind to 0.6 m ahead (1.6 m: longer than the
    # near-end 1.25 m, shorter than the 2 m test): the window opened beside the gap,
    # the walls stand on ahead. The row goes on; the same free ground starting 0.3 m
    # ahead of the robot is a headland there.
    assert not _end_detected(-1.0, 0.6)
    assert _end_detected(0.3, 1.9)
