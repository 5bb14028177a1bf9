"""The custom nodes of Table 3.1 tick by tick, on a bus, a TF buffer and a scripted navigator.

Tables read ``tick. node status - outputs``, as in py_trees' tests.
"""

from __future__ import annotations

import enum
import math
from typing import Any

import pytest

from vinenav.behaviors import (
    BlackboardBoolCondition,
    CustomGoalUpdaterAction,
    FixedFramePubNodeAction,
    GnssWaypoint,
    GPSCheckerNodeAction,
    Nav2ClientAction,
    RosTopicCondition,
    RowsDownCounterAction,
    SetBlackboardBoolAction,
    WaypointList,
    WaypointsError,
    waypoints_from_document,
)
from vinenav.behaviors.safety import SAFETY_STOP_TOPIC, SafetyStop
from vinenav.behaviors.waypoints import row_chords_m
from vinenav.bt import Blackboard, BtContext, BtNode, Status
from vinenav.core.bus import Bus
from vinenav.core.clock import Clock
from vinenav.core.geodesy import GeodeticPoint, enu_to_geodetic
from vinenav.core.geometry import Pose2D
from vinenav.core.messages import Bool, Header, NavSatFix, PoseStamped, RowLine, RowLines
from vinenav.core.tf import TfBuffer
from vinenav.navigation.action import NavigationResult

S, F, R = Status.SUCCESS, Status.FAILURE, Status.RUNNING


class _Goal(enum.Enum):
    ACTIVE = 1
    SUCCEEDED = 2
    ABORTED = 3
    CANCELED = 4


class _Handle:
    def __init__(self) -> None:
        self.status = _Goal.ACTIVE
        self.cancelled = False

    def cancel(self) -> None:
        self.cancelled = True
        self.status = _Goal.CANCELED


class _Navigator:
    """Records every request; the test decides how each goal ends."""

    def __init__(self) -> None:
        self.requests: list[list[PoseStamped]] = []
        self.handles: list[_Handle] = []

    def navigate_through_poses(
        self, poses: list[PoseStamped], behavior_tree: str | None = None
    ) -> _Handle:
        self.requests.append(poses)
        self.handles.append(_Handle())
        return self.handles[-1]


def _same(a: Pose2D, b: Pose2D) -> bool:
    return (a.x_m, a.y_m, a.yaw_rad) == pytest.approx((b.x_m, b.y_m, b.yaw_rad))


def _node(cls: type[BtNode], bb: Blackboard, ctx: BtContext, **attrs: str) -> BtNode:
    node = cls()
    node.bind(bb, attrs)
    node.setup(context=ctx)
    return node


def _tick(node: BtNode) -> Status:
    for _ in node.tick():
        pass
    return node.status


@pytest.fixture
def env() -> tuple[Blackboard, BtContext, Bus, TfBuffer, Clock, _Navigator]:
    clock, bus, tf, nav = Clock(), Bus(), TfBuffer(), _Navigator()
    bb = Blackboard()
    ctx = BtContext.of(clock, bus, tf, nav, blackboard=bb)
    return bb, ctx, bus, tf, clock, nav


def test_set_and_check_bool(env: Any) -> None:
    bb, ctx, *_ = env
    setter = _node(SetBlackboardBoolAction, bb, ctx, key="{clustering}", value="false")
    is_on = _node(BlackboardBoolCondition, bb, ctx, key="{clustering}")
    is_off = _node(BlackboardBoolCondition, bb, ctx, key="{clustering}", expected="false")
    # 1. set false → S;  IsOn F;  IsOff S
    assert (_tick(setter), bb.get("clustering"), _tick(is_on), _tick(is_off)) == (S, False, F, S)
    bb.set("clustering", True)
    # 2. key true   →      IsOn S;  IsOff F
    assert (_tick(is_on), _tick(is_off)) == (S, F)


def test_ros_topic_condition_defaults_to_false(env: Any) -> None:
    bb, ctx, bus, *_ = env
    running = _node(RosTopicCondition, bb, ctx, topic_name="/end_of_mission", expected="false")
    # 1. no message (Bool() is false) → S
    assert _tick(running) is S
    bus.publish("/end_of_mission", Bool(True))
    # 2. true → F (the main tree stops)
    assert _tick(running) is F


def test_rows_down_counter_ends_the_mission_on_the_last_row_end(env: Any) -> None:
    bb, ctx, bus, *_ = env
    bb.set("rows", 2)
    bb.set("inrow", True)
    counter = _node(RowsDownCounterAction, bb, ctx, rows="{rows}", inrow="{inrow}")
    # tick  inrow   status  remaining  row_ends  /end_of_mission
    table = [
        (True, S, 2, 0, False),
        (False, S, 1, 1, False),  # first row end detected
        (False, S, 1, 1, False),  # still in the turn: counted once
        (True, S, 1, 1, False),
        (False, S, 0, 2, True),  # second row end → mission over
    ]
    for inrow, status, remaining, ends, end in table:
        bb.set("inrow", inrow)
        assert _tick(counter) is status
        assert (bb.get("rows_remaining"), bb.get("row_ends")) == (remaining, ends)
        msg = bus.latest("/end_of_mission", Bool)
        assert msg is not None
        assert msg.data is end


def test_rows_down_counter_waits_for_the_last_move_when_told(env: Any) -> None:
    bb, ctx, bus, *_ = env
    bb.set("rows", 1)
    bb.set("inrow", True)
    bb.set("rows_done", False)
    counter = _node(
        RowsDownCounterAction, bb, ctx, rows="{rows}", inrow="{inrow}", finished="{rows_done}"
    )
    # tick  inrow  rows_done  last_row_ended  /end_of_mission
    table = [
        (True, False, False, False),
        (False, False, True, False),  # the last row end: counted, the mission goes on
        (False, False, True, False),  # driving out of the row
        (False, True, True, True),  # out: the mission is over
    ]
    for inrow, done, last, end in table:
        bb.set("inrow", inrow)
        bb.set("rows_done", done)
        assert _tick(counter) is S
        assert (bb.get("last_row_ended"), bb.get("row_ends")) == (last, int(last))
        msg = bus.latest("/end_of_mission", Bool)
        assert msg is not None
        assert msg.data is end


def test_fixed_frame_copies_once_and_publishes_every_tick(env: Any) -> None:
    bb, ctx, _bus, tf, clock, _nav = env
    tf.set_transform("map", "base_link", Pose2D(1.0, 2.0, 0.3), 0.0)
    first = _node(FixedFramePubNodeAction, bb, ctx, update="true")
    publish = _node(FixedFramePubNodeAction, bb, ctx)
    # 1. compute at start → S, local = robot pose
    assert _tick(first) is S
    assert _same(tf.lookup("map", "local"), Pose2D(1.0, 2.0, 0.3))
    tf.set_transform("map", "base_link", Pose2D(5.0, 2.0, 0.0), 1.0)
    clock.advance(1.0)
    # 2. publish only → S, local unchanged but re-stamped
    assert _tick(publish) is S
    assert _same(tf.lookup("map", "local"), Pose2D(1.0, 2.0, 0.3))
    assert tf.stamp_s("map", "local") == pytest.approx(1.0)
    # 3. update (row entry) → S, local follows the robot
    assert _tick(first) is S
    assert _same(tf.lookup("map", "local"), Pose2D(5.0, 2.0, 0.0))


def _row_at(bus: Bus, angle_deg: float, stamp_s: float) -> None:
    """Row lines 1.1 m either side of local's origin, running at ``angle_deg`` in local."""
    m = math.tan(math.radians(angle_deg))
    q = 1.1 * math.hypot(1.0, m)
    bus.publish(
        "/row_lines",
        RowLines(Header(stamp_s, "local"), RowLine(m, q, 0.0, 5.0), RowLine(m, -q, 0.0, 5.0)),
    )


def test_fixed_frame_follows_a_row_that_bends_past_the_heading_limit(env: Any) -> None:
    bb, ctx, bus, tf, clock, _nav = env
    tf.set_transform("map", "base_link", Pose2D(0.0, 0.0, 0.0), 0.0)
    first = _node(FixedFramePubNodeAction, bb, ctx, update="true")
    follow = _node(FixedFramePubNodeAction, bb, ctx, follow="{inrow}", max_heading_deg="45")
    assert _tick(first) is S
    bb.set("inrow", True)
    assert _tick(follow) is S
    clock.advance(1.0)
    # 1. the row runs at 40° in local 12 m on: within the limit, local stays
    tf.set_transform("map", "base_link", Pose2D(12.0, 3.0, math.radians(45.0)), 1.0)
    _row_at(bus, 40.0, 1.0)
    assert _tick(follow) is S
    assert _same(tf.lookup("map", "local"), Pose2D())
    # 2. at 50° with the robot driving along it (55°): local moves to the robot, turned
    #    onto the row (50°, not the robot's heading)
    tf.set_transform("map", "base_link", Pose2D(12.0, 3.0, math.radians(55.0)), 1.0)
    _row_at(bus, 50.0, 1.0)
    assert _tick(follow) is S
    assert _same(tf.lookup("map", "local"), Pose2D(12.0, 3.0, math.radians(50.0)))
    # 3. the same lines again (fitted in local's former pose) do not turn it twice
    clock.advance(0.1)
    assert _tick(follow) is S
    assert _same(tf.lookup("map", "local"), Pose2D(12.0, 3.0, math.radians(50.0)))
    # 4. 50° more 4 m on is 0.22 1/m, no row bends so fast (a spin swung the lines): stays
    clock.advance(0.1)
    tf.set_transform("map", "base_link", Pose2D(14.0, 6.5, math.radians(100.0)), 2.0)
    _row_at(bus, 50.0, 2.0)
    assert _tick(follow) is S
    assert _same(tf.lookup("map", "local"), Pose2D(12.0, 3.0, math.radians(50.0)))
    # 5. 10 m on but the robot heads across the lines (70° off): not driven along, stays
    tf.set_transform("map", "base_link", Pose2D(16.0, 12.0, math.radians(170.0)), 2.0)
    assert _tick(follow) is S
    assert _same(tf.lookup("map", "local"), Pose2D(12.0, 3.0, math.radians(50.0)))
    # 6. in a turn (inrow false) the frame holds whatever the lines say
    bb.set("inrow", False)
    tf.set_transform("map", "base_link", Pose2D(16.0, 12.0, math.radians(100.0)), 2.0)
    assert _tick(follow) is S
    assert _same(tf.lookup("map", "local"), Pose2D(12.0, 3.0, math.radians(50.0)))


def test_fixed_frame_fails_without_the_source_frames(env: Any) -> None:
    bb, ctx, *_ = env
    assert _tick(_node(FixedFramePubNodeAction, bb, ctx)) is F


def _lines(bus: Bus, frame: str = "local") -> None:
    bus.publish(
        "/row_lines",
        RowLines(Header(0.0, frame), RowLine(0.0, 1.2, 0.0, 20.0), RowLine(0.0, -1.6, 0.0, 20.0)),
    )


def test_goal_updater_without_both_walls_stops_with_lost_row(env: Any) -> None:
    bb, ctx, bus, tf, clock, _nav = env
    stops: list[SafetyStop | None] = []
    bus.subscribe(SAFETY_STOP_TOPIC, lambda msg: stops.append(SafetyStop.parse(msg)))
    tf.set_transform("map", "local", Pose2D(), 0.0)
    tf.set_transform("local", "base_link", Pose2D(18.0, 0.0, 0.0), 0.0)
    bb.set("inrow", True)
    bb.set("row_ends", 0)
    inrow = _node(CustomGoalUpdaterAction, bb, ctx, inrow="true", frame_id="local")
    endrow = _node(CustomGoalUpdaterAction, bb, ctx, inrow="false", frame_id="local")
    _lines(bus)
    assert _tick(inrow) is S
    assert stops == []
    # The right wall is gone (a LiDAR back from a dropout, the filter refilling at a
    # row's end): the robot does not know where the row is, and stops.
    left = RowLine(0.0, 1.2, 0.0, 20.0)
    bus.publish("/row_lines", RowLines(Header(0.1, "local"), left, None))
    assert _tick(inrow) is F
    assert [(s.reason, s.detail) for s in stops if s] == [("lost_row", "no row lines in 'local'")]
    # A turn planned with both walls is driven again on a retry, lines or not.
    _lines(bus)
    bb.set("inrow", False)
    bb.set("row_ends", 1)
    assert _tick(endrow) is S
    planned = bb.get("goals")
    bus.publish("/row_lines", RowLines(Header(0.2, "local"), None, None))
    clock.advance(5.0)
    assert _tick(endrow) is S
    assert bb.get("goals") == planned
    assert len(stops) == 1


def test_goal_updater_inrow_and_endrow(env: Any) -> None:
    bb, ctx, bus, tf, _clock, _nav = env
    tf.set_transform("map", "local", Pose2D(), 0.0)
    tf.set_transform("local", "base_link", Pose2D(18.0, 0.0, 0.0), 0.0)
    bb.set("inrow", True)
    bb.set("row_ends", 0)
    inrow = _node(CustomGoalUpdaterAction, bb, ctx, inrow="true", frame_id="local")
    endrow = _node(
        CustomGoalUpdaterAction,
        bb,
        ctx,
        inrow="false",
        frame_id="local",
        extra_goals="true",
        goals_number="4",
    )
    # 1. no lines yet → F
    assert _tick(inrow) is F
    _lines(bus)
    # 2. in row → S, one goal 2 m ahead shifted by (1.2 − 1.6)/2.8 toward the right line
    assert _tick(inrow) is S
    (goal,) = bb.get("goals")
    assert (goal.pose.x_m, goal.pose.y_m) == pytest.approx((20.0, -0.4 / 2.8))
    assert goal.header.frame_id == "local"
    # 3. end row, first row end → S, exit + 4 circle goals + entry, turning left
    bb.set("inrow", False)
    bb.set("row_ends", 1)
    assert _tick(endrow) is S
    goals = bb.get("goals")
    assert len(goals) == 6
    assert goals[-2].pose.y_m == pytest.approx(2.4)
    # 4. second row end → the turn goes right
    bb.set("row_ends", 2)
    assert _tick(endrow) is S
    assert bb.get("goals")[-2].pose.y_m == pytest.approx(-3.2)
    # 5. the same turn again (a retry) → S, the same goals although the robot moved
    tf.set_transform("local", "base_link", Pose2D(19.0, 0.5, 1.0), 1.0)
    first_goals = bb.get("goals")
    assert _tick(endrow) is S
    assert bb.get("goals") == first_goals
    # 6. lines in another frame than the goals' → F
    _lines(bus, frame="map")
    bb.set("row_ends", 3)
    assert _tick(endrow) is F


def _goals(x_m: float) -> list[PoseStamped]:
    return [PoseStamped(Header(0.0, "map"), Pose2D(x_m, 0.0, 0.0))]


def test_nav2_client_mirrors_the_action(env: Any) -> None:
    bb, ctx, _bus, _tf, _clock, nav = env
    client = _node(Nav2ClientAction, bb, ctx, goals="{goals}", goal_reached="{goal_reached}")
    bb.set("goals", _goals(2.0))
    # tick  goals  action      status  requests  goal_reached
    # 1.    x=2    ACTIVE      R       1         false
    assert (_tick(client), len(nav.requests), bb.get("goal_reached")) == (R, 1, False)
    # 2.    x=2.1  ACTIVE      R       1 (moved < 0.25 m: not resent)
    bb.set("goals", _goals(2.1))
    assert (_tick(client), len(nav.requests)) == (R, 1)
    # 3.    x=2.5  ACTIVE      R       2 (preempts with the new goal)
    bb.set("goals", _goals(2.5))
    assert (_tick(client), len(nav.requests)) == (R, 2)
    # 4.           SUCCEEDED   S       2         true
    nav.handles[-1].status = _Goal.SUCCEEDED
    assert (_tick(client), bb.get("goal_reached")) == (S, True)
    # 5.    new activation sends again; ABORTED → F
    assert (_tick(client), len(nav.requests)) == (R, 3)
    nav.handles[-1].status = _Goal.ABORTED
    nav.handles[-1].result = NavigationResult(204, "no valid path")  # type: ignore[attr-defined]
    assert (_tick(client), bb.get("goal_reached")) == (F, False)
    # the reason the mission's error names when the main tree fails on this node
    assert client.failure_detail == "navigation aborted: no valid path (error 204)"
    bb.set("goals", [])
    assert (_tick(client), client.failure_detail) == (F, "no goals to navigate to")


def test_nav2_client_halt_cancels_the_goal(env: Any) -> None:
    bb, ctx, *_rest, nav = env
    client = _node(Nav2ClientAction, bb, ctx, goals="{goals}")
    bb.set("goals", _goals(1.0))
    assert _tick(client) is R
    client.halt()
    assert nav.handles[-1].cancelled is True


def _waypoints(origin: GeodeticPoint) -> WaypointList:
    pts = [("start", 0.0), ("end", 20.0)]
    return WaypointList(
        tuple(
            GnssWaypoint(1, kind, p.latitude_deg, p.longitude_deg)  # type: ignore[arg-type]
            for kind, x in pts
            for p in [enu_to_geodetic(origin, x, 0.0)]
        )
    )


def test_gps_checker_switches_mode_and_ends_the_mission() -> None:
    origin = GeodeticPoint(45.0628, 7.6616, 240.0)
    clock, bus, tf = Clock(), Bus(), TfBuffer()
    bb = Blackboard({"inrow": True})
    ctx = BtContext.of(clock, bus, tf, _waypoints(origin), blackboard=bb)
    checker = _node(GPSCheckerNodeAction, bb, ctx, threshold_m="0.5", start_threshold_m="1.5")

    def fix(x_m: float) -> None:
        p = enu_to_geodetic(origin, x_m, 0.0)
        bus.publish(
            "/gps/fix",
            NavSatFix(Header(clock.now_s, "gps"), p.latitude_deg, p.longitude_deg, 240.0),
        )

    # tick  robot x  status  inrow  waypoint_index  row_ends  /end_of_mission
    # 1.    no fix   R
    assert _tick(checker) is R
    table = [
        (1.2, S, True, 1, 0, False),  # start within 1.5 m → in-row, next waypoint
        (10.0, S, True, 1, 0, False),
        (19.4, S, True, 1, 0, False),  # 0.6 m from the end: not yet (0.5 m)
        (19.7, S, False, 2, 1, True),  # end reached → end-row; last waypoint → mission over
    ]
    for x, status, inrow, index, ends, end in table:
        fix(x)
        assert _tick(checker) is status
        assert (bb.get("inrow"), bb.get("waypoint_index"), bb.get("row_ends")) == (
            inrow,
            index,
            ends,
        )
        msg = bus.latest("/end_of_mission", Bool)
        assert msg is not None
        assert msg.data is end


def test_gps_checker_ends_a_row_the_robot_drives_past_beside_its_end() -> None:
    origin = GeodeticPoint(45.0628, 7.6616, 240.0)
    clock, bus, tf = Clock(), Bus(), TfBuffer()
    bb = Blackboard({"inrow": True})
    ctx = BtContext.of(clock, bus, tf, _waypoints(origin), blackboard=bb)
    checker = _node(
        GPSCheckerNodeAction, bb, ctx, threshold_m="0.3", start_threshold_m="1.5",
        pass_radius_m="1.0", pass_hysteresis_m="0.2",
    )  # fmt: skip

    def at(x_m: float, y_m: float) -> bool:
        p = enu_to_geodetic(origin, x_m, y_m)
        bus.publish(
            "/gps/fix",
            NavSatFix(Header(clock.now_s, "gps"), p.latitude_deg, p.longitude_deg, 240.0),
        )
        assert _tick(checker) is S
        return bool(bb.get("inrow"))

    assert at(1.0, 0.0) is True  # in the row
    # 0.5 m beside the row's line: never within 0.3 m of the end waypoint (20, 0)
    # closest approach 0.5 m at x = 20; "away" is beyond 0.5 + 0.2 = 0.7 m
    for x in (18.0, 19.5, 20.0, 20.3):  # d at 20.3: √(0.3² + 0.5²) = 0.583 m
        assert at(x, 0.5) is True, x
    assert at(20.5, 0.5) is False  # d = √(0.5² + 0.5²) = 0.707 m: passed, end row
    assert bb.get("row_ends") == 1


def test_waypoint_document_validation() -> None:
    doc = {"waypoints": [{"row": 1, "kind": "start", "latitude": 45.0, "longitude": 7.0}]}
    assert waypoints_from_document(doc).waypoints[0].kind == "start"
    with pytest.raises(WaypointsError, match="kind"):
        waypoints_from_document(
            {"waypoints": [{"row": 1, "kind": "middle", "latitude": 1, "longitude": 2}]}
        )
    with pytest.raises(WaypointsError, match="no waypoints"):
        waypoints_from_document({"waypoints": []})


def test_row_chords_from_the_plan_in_mission_order() -> None:
    origin = GeodeticPoint(45.0628, 7.6616, 240.0)
    pts = [
        (2, "start", 0.0, 2.8),
        (2, "end", 30.0, 42.8),
        (1, "start", 0.0, 0.0),
        (1, "end", 20.0, 0.0),
    ]
    plan = WaypointList(
        tuple(
            GnssWaypoint(row, kind, p.latitude_deg, p.longitude_deg)  # type: ignore[arg-type]
            for row, kind, x, y in pts
            for p in [enu_to_geodetic(origin, x, y)]
        )
    )
    # 30-40-50; haversine against the ENU plane: millimetres over 50 m
    assert row_chords_m(plan) == pytest.approx([50.0, 20.0], abs=0.01)
