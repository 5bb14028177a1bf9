"""The mission plan's serpentine from any start row and the side of its first turn (§4.2.2).

Plans are built like ``World.mission_waypoints``: rows numbered from the right of the
field's direction ψ, 2.8 m apart, odd rows driven along ψ and even rows back, each
row a ``start`` (entry) and an ``end`` (exit) waypoint. Expected orders and sides are
read off the drawing, not computed::

      row 3  ──►          ψ = 0: looking along +x, row 1 is the right-most
      row 2  ◄──
      row 1  ──►
"""

from __future__ import annotations

import math
from typing import Any

import pytest

from vinenav.behaviors import CustomGoalUpdaterAction, GnssWaypoint, WaypointList, WaypointsError
from vinenav.behaviors.waypoints import coverage_order, first_turn_side
from vinenav.bt import Blackboard, BtContext, Status
from vinenav.core.bus import Bus
from vinenav.core.clock import Clock
from vinenav.core.geodesy import GeodeticPoint, enu_to_geodetic
from vinenav.core.geometry import Pose2D
from vinenav.core.messages import Header, RowLine, RowLines
from vinenav.core.tf import TfBuffer

from .test_nodes import _Navigator, _node, _tick

ORIGIN = GeodeticPoint(45.0628, 7.6616, 240.0)


def _plan(rows: int, heading_deg: float, length_m: float = 12.0) -> WaypointList:
    psi = math.radians(heading_deg)
    u, n = (math.cos(psi), math.sin(psi)), (-math.sin(psi), math.cos(psi))
    out = []
    for row in range(1, rows + 1):
        v = (row - 1) * 2.8
        ends = [(0.0, v), (length_m, v)]
        if row % 2 == 0:
            ends.reverse()  # even rows are driven back
        for kind, (s, v_m) in zip(("start", "end"), ends, strict=True):
            p = enu_to_geodetic(ORIGIN, s * u[0] + v_m * n[0], s * u[1] + v_m * n[1])
            out.append(GnssWaypoint(row, kind, p.latitude_deg, p.longitude_deg))  # type: ignore[arg-type]
    return WaypointList(tuple(out))


def _rows(plan: WaypointList) -> list[int]:
    return [w.row for w in plan.waypoints if w.kind == "start"]


@pytest.mark.parametrize("heading_deg", [0.0, 90.0, 200.0])
@pytest.mark.parametrize(
    ("rows", "start_row", "order", "first_turn"),
    [
        (3, 1, [1, 2, 3], "left"),  # the thesis: right-most row, left first
        (3, 3, [3, 2, 1], "right"),  # left-most row driven along ψ: right first
        (4, 4, [4, 3, 2, 1], "left"),  # left-most row driven back: the rows are on its left
        (4, 2, [2, 3, 4], "right"),  # row 2 driven back: 2 rows on its right, 1 on its left
        (1, 1, [1], "left"),  # one row never turns
    ],
)
def test_serpentine_from_the_start_row(
    heading_deg: float, rows: int, start_row: int, order: list[int], first_turn: str
) -> None:
    plan = coverage_order(_plan(rows, heading_deg), start_row)
    assert _rows(plan) == order
    assert first_turn_side(plan) == first_turn
    for row in order:  # each row keeps its own entry and exit
        assert [w.kind for w in plan.waypoints if w.row == row] == ["start", "end"]


def test_the_thesis_plan_is_unchanged() -> None:
    plan = _plan(3, 0.0)
    assert coverage_order(plan, 1) == plan


def test_a_start_row_without_waypoints_is_an_error() -> None:
    with pytest.raises(WaypointsError, match="start row 5"):
        coverage_order(_plan(3, 0.0), 5)


@pytest.mark.parametrize(("start_row", "turn_y_m"), [(1, 2.4), (3, -3.2)])
def test_goal_updater_auto_turns_toward_the_plans_next_row(start_row: int, turn_y_m: float) -> None:
    # Row lines 1.2 m left and 1.6 m right of the robot at the end of its row: the
    # circle of §3.2.3 ends 2·d0 = 2.4 m to the left or 2·d1 = 3.2 m to the right.
    clock, bus, tf, bb = Clock(), Bus(), TfBuffer(), Blackboard()
    plan = coverage_order(_plan(3, 0.0), start_row)
    ctx = BtContext.of(clock, bus, tf, _Navigator(), plan, blackboard=bb)
    tf.set_transform("map", "local", Pose2D(), 0.0)
    tf.set_transform("local", "base_link", Pose2D(11.5, 0.0, 0.0), 0.0)
    bus.publish(
        "/row_lines",
        RowLines(Header(0.0, "local"), RowLine(0.0, 1.2, 0.0, 12.0), RowLine(0.0, -1.6, 0.0, 12.0)),
    )
    bb.set("row_ends", 1)
    node: Any = _node(CustomGoalUpdaterAction, bb, ctx, inrow="false", frame_id="local")
    assert _tick(node) is Status.SUCCESS
    assert bb.get("goals")[-1].pose.y_m == pytest.approx(turn_y_m)
