"""Row lines that lose a wall for a moment: the goal updater goes on from the last lines
with both walls for ``lines_hold_s``, then stops the robot with ``lost_row``."""

from __future__ import annotations

import pytest

from vinenav.behaviors import CustomGoalUpdaterAction
from vinenav.behaviors.held_lines import HeldLines
from vinenav.behaviors.safety import SAFETY_STOP_TOPIC, SafetyStop
from vinenav.bt import Blackboard, BtContext, BtNode, Status, TreeError
from vinenav.core.bus import Bus
from vinenav.core.clock import Clock
from vinenav.core.geometry import Pose2D
from vinenav.core.messages import Header, RowLine, RowLines
from vinenav.core.tf import TfBuffer

#: A 2.8 m row along x: left wall 1.2 m, right wall 1.6 m from the robot's line.
BOTH = (RowLine(0.0, 1.2, 0.0, 20.0), RowLine(0.0, -1.6, 0.0, 20.0))


def _publish(bus: Bus, clock: Clock, *, left: bool = True, right: bool = True) -> None:
    lines = RowLines(
        Header(clock.now_s, "local"), BOTH[0] if left else None, BOTH[1] if right else None
    )
    bus.publish("/row_lines", lines)


Rig = tuple[Blackboard, BtContext, Bus, TfBuffer, Clock, list[SafetyStop]]


@pytest.fixture
def rig() -> Rig:
    clock, bus, tf = Clock(), Bus(), TfBuffer()
    tf.set_transform("map", "local", Pose2D(), 0.0)
    tf.set_transform("local", "base_link", Pose2D(10.0, 0.0, 0.0), 0.0)
    bb = Blackboard()
    bb.set("inrow", True)
    bb.set("row_ends", 0)
    stops: list[SafetyStop] = []
    bus.subscribe(SAFETY_STOP_TOPIC, lambda msg: stops.append(SafetyStop.parse(msg)))
    return bb, BtContext.of(clock, bus, tf, blackboard=bb), bus, tf, clock, stops


def _node(bb: Blackboard, ctx: BtContext, **attrs: str) -> BtNode:
    node = CustomGoalUpdaterAction()
    node.bind(bb, {"frame_id": "local", **attrs})
    node.setup(context=ctx)
    return node


def _tick(node: BtNode) -> Status:
    for _ in node.tick():
        pass
    return node.status


def test_a_row_goes_on_from_the_last_lines_then_stops_with_lost_row(rig: Rig) -> None:
    bb, ctx, bus, tf, clock, stops = rig
    node = _node(bb, ctx, inrow="true")
    _publish(bus, clock)
    assert _tick(node) is Status.SUCCESS
    assert bb.get("goals")[0].pose.x_m == pytest.approx(12.0)
    # The right wall drops out (a dropout, the filter refilling): 1.5 s later the robot
    # has driven 0.7 m, and its goal is 2 m ahead of it on the held lines.
    clock.advance(1.5)
    _publish(bus, clock, right=False)
    tf.set_transform("local", "base_link", Pose2D(10.7, 0.0, 0.0), 1.5)
    assert _tick(node) is Status.SUCCESS
    (goal,) = bb.get("goals")
    assert (goal.pose.x_m, goal.pose.y_m) == pytest.approx((12.7, -0.4 / 2.8))
    assert stops == []
    # 2.1 s without both walls: a lost_row stop, the node fails.
    clock.advance(0.6)
    assert _tick(node) is Status.FAILURE
    assert [s.reason for s in stops] == ["lost_row"]
    assert "no row lines in 'local' for 2.1 s (lines_hold_s 2)" in stops[0].detail
    # The walls come back: goals again.
    _publish(bus, clock)
    assert _tick(node) is Status.SUCCESS


def test_the_turn_is_planned_on_the_row_last_lines(rig: Rig) -> None:
    bb, ctx, bus, _tf, clock, stops = rig
    endrow = _node(bb, ctx, inrow="false", goals_number="4")
    _publish(bus, clock)  # the row's last lines with both walls…
    clock.advance(0.5)
    _publish(bus, clock, left=False, right=False)  # …then none, at the row's end
    bb.set("inrow", False)
    bb.set("row_ends", 1)
    assert _tick(endrow) is Status.SUCCESS
    assert len(bb.get("goals")) == 4
    # A retried turn drives the goals it planned, lines or not.
    clock.advance(10.0)
    assert _tick(endrow) is Status.SUCCESS
    assert len(bb.get("goals")) == 4
    # The next turn, with no lines for 10 s: lost_row.
    bb.set("row_ends", 2)
    assert _tick(endrow) is Status.FAILURE
    assert [s.reason for s in stops] == ["lost_row"]


def test_held_lines_need_their_frame_where_it_stood(rig: Rig) -> None:
    _bb, _ctx, bus, tf, clock, _stops = rig
    held = HeldLines(bus, tf, clock, "/row_lines")
    assert held.get("local", 2.0) is None  # nothing yet
    assert held.seen_s is None
    _publish(bus, clock)
    clock.advance(1.0)
    _publish(bus, clock, left=False)
    lines = held.get("local", 2.0)
    assert lines is not None
    assert lines.left == BOTH[0]
    assert held.seen_s == 0.0
    assert held.get("row", 2.0) is None  # another frame
    assert held.get("local", 0.5) is None  # older than the hold
    tf.set_transform("map", "local", Pose2D(0.0, 0.0, 0.2), 1.0)  # local turned with the row
    assert held.get("local", 2.0) is None


def test_a_negative_hold_is_refused(rig: Rig) -> None:
    bb, ctx, *_ = rig
    node = _node(bb, ctx, inrow="true", lines_hold_s="-1")
    with pytest.raises(TreeError, match="lines_hold_s must be >= 0"):
        _tick(node)
