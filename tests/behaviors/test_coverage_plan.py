"""The side of the first turn from the mission plan, whatever its start row (§4.2.2).

Plans are built like ``World.mission_waypoints``: rows numbered from the right of the
field's direction ψ, 2.8 m apart, odd rows driven along ψ and even rows back, each
row a ``start`` (entry) and an ``end`` (exit) waypoint, put in the mission's order
(``World.mission_order``). Expected sides are read off the drawing, not computed::

      row 3  ──►          ψ = 0: looking along +x, row 1 is the right-most
      row 2  ◄──
      row 1  ──►
"""

from __future__ import annotations

import math
from typing import Any

import pytest

from vinenav.behaviors import CustomGoalUpdaterAction, GnssWaypoint, WaypointList, WaypointsError
from vinenav.behaviors.waypoints import first_turn_side
from vinenav.bt import Blackboard, BtContext, Status
from vinenav.core.bus import Bus
from vinenav.core.clock import Clock
from vinenav.core.geodesy import GeodeticPoint, enu_to_geodetic
from vinenav.core.geometry import Pose2D
from vinenav.core.messages import Header, RowLine, RowLines
from vinenav.core.tf import TfBuffer

from .test_nodes import _Navigator, _node, _tick

ORIGIN = GeodeticPoint(45.0628, 7.6616, 240.0)


def _plan(order: list[int], heading_deg: float, length_m: float = 12.0) -> WaypointList:
    psi = math.radians(heading_deg)
    u, n = (math.cos(psi), math.sin(psi)), (-math.sin(psi), math.cos(psi))
    out = []
    for row in order:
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
    ("order", "first_turn"),
    [
        ([1, 2, 3], "left"),  # the thesis: right-most row, left first
        ([3, 2, 1], "right"),  # left-most of 3, driven along ψ: right first
        ([4, 3, 2, 1], "left"),  # left-most of 4, driven back: the rows are on its left
        ([2, 3, 4], "right"),  # row 2 driven back: rows 3, 4 lie on its right
        ([1], "left"),  # one row never turns
    ],
)
def test_the_first_turn_goes_toward_the_plans_second_row(
    heading_deg: float, order: list[int], first_turn: str
) -> None:
    assert first_turn_side(_plan(order, heading_deg)) == first_turn


def test_a_plan_without_its_first_rows_end_is_an_error() -> None:
    plan = _plan([1, 2], 0.0)
    with pytest.raises(WaypointsError, match="start row 1"):
        first_turn_side(WaypointList(plan.waypoints[1:]))


@pytest.mark.parametrize(("start_row", "turn_y_m"), [(1, 2.4), (3, -3.2)])
def test_goal_updater_auto_turns_toward_the_plans_next_row(start_row: int, turn_y_m: float) -> None:
    # Row lines 1.2 m left and 1.6 m right of the robot at the end of its row: the
    # circle of §3.2.3 ends 2·d0 = 2.4 m to the left or 2·d1 = 3.2 m to the right.
    clock, bus, tf, bb = Clock(), Bus(), TfBuffer(), Blackboard()
    plan = _plan([1, 2, 3] if start_row == 1 else [3, 2, 1], 0.0)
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
