"""Headland turns that fit the headland (issue 12 item 4): the geometry, as pure functions.

The oracles are the turn's defining properties in the row's axes, computed here from
the inputs: the turn ends on the next row's centre line (one plan spacing to the side
of the row centre) turned back along the row; its farthest point beyond the row end
stays ``headland_margin_m`` (plus the speed's overshoot) inside the headland; a half
circle keeps every goal at radius D/2 from its centre.
"""

from __future__ import annotations

import itertools
import math

import pytest

from vinenav.behaviors.goals import RowAxes
from vinenav.behaviors.turns import (
    TurnConfig,
    TurnPlan,
    TurnShape,
    headland_turn,
    last_row_exit_m,
    plan_spacing_m,
    turn_shape,
)
from vinenav.behaviors.waypoints import GnssWaypoint, WaypointList
from vinenav.core.geodesy import GeodeticPoint, enu_to_geodetic
from vinenav.core.geometry import Pose2D, wrap_angle

CFG = TurnConfig()
ROBOT = Pose2D(10.0, 0.0, 0.0)  # in its row's centre, heading +x; the row ends 0.5 m ahead
AXES = RowAxes(heading_rad=0.0, d0_m=1.15, d1_m=1.15)  # the thesis' 2.3 m corridor
END_AHEAD_M = 0.5


def _plan(headland_m: float | None, speed_mps: float = 0.5) -> TurnPlan:
    return TurnPlan(CFG, headland_m, speed_mps, half_width_m=0.2159)


def _goals(
    spacing_m: float | None, headland_m: float | None, *, left: bool = True, speed: float = 0.5
) -> list[Pose2D]:
    shape = turn_shape(
        AXES,
        turn_left=left,
        end_ahead_m=END_AHEAD_M,
        spacing_m=spacing_m,
        plan=_plan(headland_m, speed),
        max_exit_m=1.0,
    )
    return headland_turn(ROBOT, AXES, shape, turn_left=left, arc_goals=6, goal_spacing_m=0.6)


def _beyond_end_m(goals: list[Pose2D]) -> float:
    """Farthest goal beyond the row end: the walls seen end ``wall_overhang_m`` past it."""
    return max(g.x_m for g in goals) - (ROBOT.x_m + END_AHEAD_M - CFG.wall_overhang_m)


@pytest.mark.parametrize("left", [True, False])
def test_a_half_circle_that_fits_ends_on_the_next_row_centre(left: bool) -> None:
    goals = _goals(2.8, 5.0, left=left)
    side = 1.0 if left else -1.0
    last = goals[-1]
    assert last.y_m == pytest.approx(side * 2.8)
    assert abs(wrap_angle(last.yaw_rad - math.pi)) < 1e-9
    exit_x = ROBOT.x_m + END_AHEAD_M + CFG.clearance_m
    assert (goals[0].x_m, goals[0].y_m, goals[0].yaw_rad) == pytest.approx((exit_x, 0.0, 0.0))
    # every circle goal at D/2 from the centre (exit_x, ±1.4): the thesis' circle, wider
    for g in goals[1:]:
        assert math.hypot(g.x_m - exit_x, g.y_m - side * 1.4) == pytest.approx(1.4)
    assert len(goals) == 7


def test_the_turn_width_corrects_the_robots_offset_from_the_row_centre() -> None:
    # 0.2 m left of the centre (d0 = 0.95): a left turn is 0.2 m narrower
    axes = RowAxes(0.0, 0.95, 1.35)
    shape = turn_shape(
        axes, turn_left=True, end_ahead_m=0.5, spacing_m=2.8, plan=_plan(5.0), max_exit_m=1.0
    )
    assert shape.width_m == pytest.approx(2.6)


def test_without_a_plan_spacing_the_turn_is_the_thesis_circle() -> None:
    goals = _goals(None, 5.0)
    assert goals[-1].y_m == pytest.approx(2 * AXES.d0_m)


@pytest.mark.parametrize("spacing_m", [2.0, 4.0])  # narrower than the corridor, far wider
def test_a_plan_spacing_the_corridor_contradicts_is_not_trusted(spacing_m: float) -> None:
    assert _goals(spacing_m, 5.0)[-1].y_m == pytest.approx(2 * AXES.d0_m)


@pytest.mark.parametrize(("headland_m", "speed"), [(2.5, 1.5), (2.2, 0.5), (1.9, 1.0)])
def test_a_circle_that_does_not_fit_becomes_two_quarter_arcs_that_do(
    headland_m: float, speed: float
) -> None:
    # 3.2 m rows: the half circle would reach 0.35 + 1.6 m beyond the row end
    goals = _goals(3.2, headland_m, speed=speed)
    limit = headland_m - CFG.headland_margin_m - speed * CFG.overshoot_s
    assert _beyond_end_m(goals) <= limit + 1e-9
    assert _beyond_end_m(goals) > limit - 1e-6  # the largest arc that fits
    assert goals[-1].y_m == pytest.approx(3.2)
    assert abs(wrap_angle(goals[-1].yaw_rad - math.pi)) < 1e-9
    # goals go only sideways or back along the row after the farthest point
    far = max(range(len(goals)), key=lambda i: goals[i].x_m)
    assert all(b.x_m <= a.x_m + 1e-9 for a, b in itertools.pairwise(goals[far:]))


def test_no_room_for_an_arc_turns_in_place_at_both_corners() -> None:
    # 1.2 m leave 0.75 m for the turn at 0.5 m/s: an arc would be 0.4 m < min_arc_radius_m.
    # Turning in place, the robot crosses the row end sideways after pure pursuit cut
    # the corner (0.99 m beyond the walls' end here), but never farther than the
    # headland less the overhang and the speed's overshoot (0.85 m): 0.99 m put the
    # crossing 5 cm from the field's edge.
    goals = _goals(2.8, 1.2)
    xs = {round(g.x_m, 9) for g in goals}
    assert len(xs) == 1  # the robot drives out, turns, crosses at one x, turns again
    corner = CFG.clearance_m + 0.2159 + CFG.lookahead_m(0.5) / math.sqrt(2.0)
    room = 1.2 - CFG.wall_overhang_m - 0.5 * CFG.overshoot_s
    assert room < corner
    assert _beyond_end_m(goals) == pytest.approx(room + CFG.wall_overhang_m)
    assert goals[-1].y_m == pytest.approx(2.8)
    assert abs(wrap_angle(goals[-1].yaw_rad - math.pi)) < 1e-9
    sideways = goals[1:-1]
    assert sideways
    assert all(abs(wrap_angle(g.yaw_rad - math.pi / 2)) < 1e-9 for g in sideways)
    steps = [b.y_m - a.y_m for a, b in itertools.pairwise(goals[1:])]
    assert max(steps) <= CFG.goal_spacing_m + 1e-9


def _beside_block(headland_m: float | None, standing_ahead_m: float) -> TurnShape:
    """A left turn of a 2.8 m row whose walls end 0.5 m ahead, with something seen
    standing ``standing_ahead_m`` ahead."""
    return turn_shape(
        AXES,
        turn_left=True,
        end_ahead_m=END_AHEAD_M,
        spacing_m=2.8,
        plan=_plan(headland_m),
        max_exit_m=1.0,
        standing_ahead_m=standing_ahead_m,
    )


def test_a_block_standing_in_the_headland_narrows_the_turn_to_miss_it() -> None:
    headland_m = 2.5
    # 2.8 m rows ending 0.5 m ahead; the aligned block's first canopy 2.0 m beyond the
    # walls' end (a 2.5 m headland counted plant centre to plant centre): the half
    # circle would reach 0.35 + 1.4 = 1.75 m, its side 1.97 m, into that canopy. The
    # farthest point keeps the half width (0.2159), the margin (0.3) and the overshoot
    # (0.1) short of it: 1.3841 m beyond the walls' end, a radius of 1.0341 m.
    standing_m = END_AHEAD_M + 2.0
    shape = _beside_block(headland_m, standing_m)
    assert shape.excursion_m == pytest.approx(2.0 - 0.2159 - 0.3 - 0.1)
    assert shape.radius_m == pytest.approx(shape.excursion_m - CFG.clearance_m)
    goals = headland_turn(ROBOT, AXES, shape, turn_left=True, arc_goals=6, goal_spacing_m=0.6)
    assert max(g.x_m for g in goals) + 0.2159 < ROBOT.x_m + standing_m - 0.3
    assert goals[-1].y_m == pytest.approx(2.8)
    # nothing standing there (or far beyond the circle's reach): the half circle
    for standing in (math.inf, END_AHEAD_M + 4.0):
        assert _beside_block(headland_m, standing).radius_m == pytest.approx(1.4)


@pytest.mark.parametrize("headland_m", [3.9, None])
def test_plants_nearer_than_the_headland_allows_do_not_shape_the_turn(
    headland_m: float | None,
) -> None:
    # Plants 1.3 m past the walls' end in a 3.9 m headland: nearer than the next block
    # can stand (3.9 − 2 × 0.25 canopy − 0.3 margin = 3.1 m), so the walls have not
    # ended there (a gap on both sides). Fitting the turn into that gap would turn it
    # in place through the gap into the next row; the half circle is kept (it meets
    # the row's plants and the controller stops). Unknown headland: likewise.
    assert _beside_block(headland_m, END_AHEAD_M + 1.3).radius_m == pytest.approx(1.4)


def test_the_baseline_circle_starts_where_the_robot_is() -> None:
    shape = turn_shape(
        AXES, turn_left=True, end_ahead_m=0.3, spacing_m=2.8, plan=_plan(5.0), max_exit_m=0.0
    )
    assert shape.exit_m == 0.0
    goals = headland_turn(ROBOT, AXES, shape, turn_left=True, arc_goals=6, goal_spacing_m=0.6)
    assert len(goals) == 6
    last = goals[-1]
    assert (last.x_m, last.y_m) == pytest.approx((ROBOT.x_m, 2.8))
    assert abs(wrap_angle(last.yaw_rad - math.pi)) < 1e-9


def test_a_wall_seen_running_on_does_not_push_the_turn_out() -> None:
    # an aligned neighbouring block: the lines run on 6 m; the row end is trusted 0.6 m
    shape = turn_shape(
        AXES, turn_left=True, end_ahead_m=6.0, spacing_m=2.8, plan=_plan(5.0), max_exit_m=1.0
    )
    assert shape.exit_m == pytest.approx(min(1.0, CFG.row_end_ahead_max_m + CFG.clearance_m))


@pytest.mark.parametrize(
    ("end_ahead_m", "headland_m", "max_exit_m", "exit_m"),
    [
        (0.5, 5.0, 1.0, 0.85),  # the turn's exit: 0.35 m past the walls' end
        (None, 5.0, 1.0, 0.35),  # no end seen: the clearance from where it was detected
        (-0.2, 5.0, 1.0, 0.35),  # the walls ended behind: never backwards
        (2.0, 5.0, 1.0, 0.95),  # a wall seen running on is trusted 0.6 m ahead at most
        (0.5, 5.0, 0.7, 0.7),  # never farther than the tree's exit distance
        (0.5, 0.9, 1.0, 0.75),  # 0.9 m of headland − 0.3 margin − 0.25 overhang − 0.1 overshoot
        (0.5, 0.5, 1.0, 0.5),  # no room left in the headland: stop at the walls' end
        (0.5, None, 1.0, 0.85),  # headland unknown: the turn's own clearance
    ],
)
def test_the_last_rows_exit_is_the_turns_first_leg_inside_the_headland(
    end_ahead_m: float | None, headland_m: float | None, max_exit_m: float, exit_m: float
) -> None:
    assert last_row_exit_m(end_ahead_m, _plan(headland_m), max_exit_m) == pytest.approx(exit_m)
    if end_ahead_m is not None and end_ahead_m > 0.0:
        shape = turn_shape(
            AXES,
            turn_left=True,
            end_ahead_m=end_ahead_m,
            spacing_m=None,
            plan=_plan(5.0),
            max_exit_m=max_exit_m,
        )
        if headland_m == 5.0:  # where the headland holds the turn, the same exit as the turn
            assert shape.exit_m == pytest.approx(exit_m)


def test_the_plan_spacing_is_the_exit_to_next_entry_distance() -> None:
    origin = GeodeticPoint(45.0, 7.6, 240.0)

    def wp(row: int, kind: str, x: float, y: float) -> GnssWaypoint:
        p = enu_to_geodetic(origin, x, y)
        return GnssWaypoint(row, kind, p.latitude_deg, p.longitude_deg)  # type: ignore[arg-type]

    plan = WaypointList(
        (
            wp(1, "start", 0.0, 0.0),
            wp(1, "end", 20.0, 0.0),
            wp(2, "start", 20.0, 2.8),
            wp(2, "end", 0.0, 2.8),
            wp(3, "start", 0.0, 5.9),
            wp(3, "end", 20.0, 5.9),
        )
    )
    assert plan_spacing_m(plan, 1) == pytest.approx(2.8, abs=1e-3)
    assert plan_spacing_m(plan, 2) == pytest.approx(3.1, abs=1e-3)
    assert plan_spacing_m(plan, 3) is None
    assert plan_spacing_m(None, 1) is None


def test_speed_sets_the_look_ahead_and_the_curvature_slow_down() -> None:
    assert CFG.lookahead_m(0.5) == pytest.approx(0.6)
    assert CFG.lookahead_m(1.5) == pytest.approx(CFG.lookahead_max_m)
    assert CFG.min_turn_radius_m(0.5) == pytest.approx(0.9)
    assert CFG.min_turn_radius_m(1.5) == pytest.approx(1.5**2 / CFG.lateral_accel_mps2)
