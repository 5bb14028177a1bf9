"""The safety layer's nodes tick by tick (issue 12, item 5), and the geofence's geometry.

Tables read ``tick. inputs → status, stop message``, as in ``test_nodes``. Each
expected stop comes from the scripted inputs: seconds without a wall, metres from the
row's entry, metres of a fix beyond the outline.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from vinenav.behaviors import (
    FieldOutline,
    GnssWaypoint,
    InsideGeofenceCondition,
    RowInSightCondition,
    RowLengthCondition,
    SafetyStop,
    WaypointList,
    WaypointsError,
)
from vinenav.behaviors.geofence import OutlinePoints, convex_hull, distance_outside_m
from vinenav.behaviors.safety import _signed_step_m
from vinenav.behaviors.waypoints import longest_row_m
from vinenav.bt import Blackboard, BtContext, BtNode, Status
from vinenav.bt.errors import TreeError
from vinenav.core.bus import Bus
from vinenav.core.clock import Clock
from vinenav.core.geodesy import GeodeticPoint, enu_to_geodetic
from vinenav.core.geometry import Pose2D
from vinenav.core.messages import (
    CovarianceType,
    Header,
    NavSatFix,
    NavSatStatus,
    RowLine,
    RowLines,
    String,
)
from vinenav.core.tf import TfBuffer

S, F = Status.SUCCESS, Status.FAILURE
ORIGIN = GeodeticPoint(45.0628, 7.6616, 240.0)
WALL = RowLine(0.0, 1.2, 0.0, 4.0)


def _node(cls: type[BtNode], bb: Blackboard, ctx: BtContext, **attrs: str) -> BtNode:
    node = cls()
    node.bind(bb, attrs)
    node.setup(context=ctx)
    return node


def _tick(node: BtNode) -> Status:
    for _ in node.tick():
        pass
    return node.status


def _stop(bus: Bus) -> SafetyStop | None:
    msg = bus.latest("/safety_stop", String)
    return None if msg is None else SafetyStop.parse(msg)


@pytest.fixture
def env() -> tuple[Blackboard, BtContext, Bus, TfBuffer, Clock]:
    clock, bus, tf = Clock(), Bus(), TfBuffer()
    bb = Blackboard()
    bb.set("inrow", True)
    tf.set_transform("odom", "base_link", Pose2D(), 0.0)
    ctx = BtContext.of(clock, bus, tf, _waypoints(), blackboard=bb)
    return bb, ctx, bus, tf, clock


def _waypoints() -> WaypointList:
    """Two 20 m rows along east, 2.8 m apart: the outline is the rectangle [0, 20] × [0, 2.8]."""
    out = []
    for row, kind, x, y in (
        (1, "start", 0.0, 0.0),
        (1, "end", 20.0, 0.0),
        (2, "start", 20.0, 2.8),
        (2, "end", 0.0, 2.8),
    ):
        p = enu_to_geodetic(ORIGIN, x, y)
        out.append(GnssWaypoint(row, kind, p.latitude_deg, p.longitude_deg))  # type: ignore[arg-type]
    return WaypointList(tuple(out))


# ------------------------------------------------------------------ RowInSight
def test_walls_lost_in_the_row_for_the_timeout_stop_the_robot(env: Any) -> None:
    bb, ctx, bus, _tf, clock = env
    node = _node(RowInSightCondition, bb, ctx, inrow="{inrow}", timeout_s="1.0")
    # t (s)  scan published           inrow  status  (a scan is 0.1 s before the tick)
    table = [
        (0.0, (WALL, None), True, S),
        (0.5, (None, WALL), True, S),  # one wall is enough
        (1.0, (None, None), True, S),  # last wall seen at 0.5 s
        (1.5, (None, None), True, S),  # 1.0 s without: not more than the timeout
        (1.6, (None, None), True, F),  # 1.1 s → lost_row
    ]
    for t, (left, right), inrow, status in table:
        clock.advance_to(round(t * 1e9))
        bus.publish("/row_lines_raw", RowLines(Header(t, "local"), left, right))
        bb.set("inrow", inrow)
        assert _tick(node) is status, t
    stop = _stop(bus)
    assert stop is not None
    assert stop.reason == "lost_row"
    assert "1.1 s" in stop.detail
    assert stop.node_path == node.node_path


def test_a_fast_robot_stops_after_max_blind_m_without_a_wall(env: Any) -> None:
    bb, ctx, bus, tf, clock = env
    node = _node(RowInSightCondition, bb, ctx, timeout_s="3.0", max_blind_m="2.0")
    bus.publish("/row_lines_raw", RowLines(Header(0.0, "local"), WALL, None))
    # 1.5 m/s along x, the last wall at t = 0 (x = 0): ticks every 0.2 s (0.3 m)
    # t (s)  x (m)  status
    table = [(0.0, 0.0, S), (0.6, 0.9, S), (1.2, 1.8, S), (1.4, 2.1, F)]  # 2.1 m in 1.4 s
    for t, x, status in table:
        clock.advance_to(round(t * 1e9))
        tf.set_transform("odom", "base_link", Pose2D(x, 0.0, 0.0), t)
        assert _tick(node) is status, t
    stop = _stop(bus)
    assert stop is not None
    assert "2.10 m" in stop.detail
    assert isinstance(node, RowInSightCondition)
    assert node.longest_blind_m == pytest.approx(2.1)


def test_the_turn_and_a_new_row_restart_the_wall_timer(env: Any) -> None:
    bb, ctx, bus, _tf, clock = env
    node = _node(RowInSightCondition, bb, ctx, timeout_s="1.0")
    bus.publish("/row_lines_raw", RowLines(Header(0.0, "local"), WALL, WALL))
    # t (s)  inrow  status: no scan at all after t = 0 (clustering is off in the turn)
    table = [
        (0.0, True, S),
        (0.9, False, S),  # end of row: the condition holds in end-row mode
        (5.0, False, S),
        (5.1, True, S),  # new row: counted from here, not from the wall at 0 s
        (6.1, True, S),
        (6.2, True, F),
    ]
    for t, inrow, status in table:
        clock.advance_to(round(t * 1e9))
        bb.set("inrow", inrow)
        assert _tick(node) is status, t
    assert isinstance(node, RowInSightCondition)
    assert node.longest_loss_s == pytest.approx(1.1)


# ------------------------------------------------------------------ RowLength
def test_no_end_of_row_within_the_row_length_stops_the_robot(env: Any) -> None:
    bb, ctx, bus, tf, _clock = env
    bb.set("max_row_length_m", 10.0)
    node = _node(RowLengthCondition, bb, ctx)
    # x, y of the robot in odom   inrow  status
    table = [
        ((3.0, 1.0), True, S),  # the row's entry
        ((9.0, 1.0), True, S),
        ((13.0, 1.0), True, S),  # 10 m from the entry: not more
        ((2.0, 4.0), False, S),  # a turn: the next row begins at its end
        ((-7.0, 4.0), True, S),  # new entry
        ((-16.9, 4.0), True, S),  # 9.9 m
        ((-17.1, 4.5), True, F),  # hypot(10.1, 0.5) = 10.11 m → lost_row
    ]
    for (x, y), inrow, status in table:
        tf.set_transform("odom", "base_link", Pose2D(x, y, 0.0), 0.0)
        bb.set("inrow", inrow)
        assert _tick(node) is status, (x, y)
    stop = _stop(bus)
    assert stop is not None
    assert (stop.reason, "10.11 m" in stop.detail) == ("lost_row", True)


def test_along_the_path_a_curved_row_counts_its_arc_and_reversing_counts_back(env: Any) -> None:
    # A quarter circle of radius 20/π m: 10 m of arc, 9.003 m of chord (2r·sin(π/4)).
    bb, ctx, bus, tf, _clock = env
    bb.set("max_row_length_m", 9.5)
    along = _node(RowLengthCondition, bb, ctx, along_path="true")
    chord = _node(RowLengthCondition, bb, ctx)
    r = 20.0 / math.pi

    def at(arc_m: float) -> None:  # on the circle about (0, r), heading along it
        a = arc_m / r
        tf.set_transform("odom", "base_link", Pose2D(r * math.sin(a), r - r * math.cos(a), a), 0.0)

    for k in range(96):  # 0 … 9.5 m of arc in 0.1 m steps
        at(0.1 * k)
        assert _tick(along) is S, k
        assert _tick(chord) is S, k
    at(10.0)
    assert _tick(chord) is S  # 9.003 m as the crow flies
    assert _tick(along) is F  # 10.0 m driven (0.5 m steps of arc: chords 0.49997 m)
    stop = _stop(bus)
    assert stop is not None
    assert "10.00 m" in stop.detail

    # straight on: 4 m forward, 3 m backward (the heading unchanged), 4 m forward
    bb.set("max_row_length_m", 6.0)
    bb.set("inrow", False)
    back = _node(RowLengthCondition, bb, ctx, along_path="true")
    _tick(back)
    bb.set("inrow", True)
    for x, status in ((0.0, S), (2.0, S), (4.0, S), (2.5, S), (1.0, S), (3.0, S), (5.0, S)):
        tf.set_transform("odom", "base_link", Pose2D(x, 0.0, 0.0), 0.0)
        assert _tick(back) is status, x  # net 5.0 m at the end, though 11 m were driven
    tf.set_transform("odom", "base_link", Pose2D(7.1, 0.0, 0.0), 0.0)
    assert _tick(back) is F  # net 7.1 m
    # turning on the spot adds nothing
    assert _signed_step_m(Pose2D(1.0, 2.0, 0.0), Pose2D(1.0, 2.0, 1.5)) == 0.0


def test_an_outline_given_row_by_row_knows_each_row_s_length_along_it() -> None:
    bent = [enu_to_geodetic(ORIGIN, x, y) for x, y in ((0.0, 0.0), (3.0, 4.0), (3.0, 10.0))]
    straight = [enu_to_geodetic(ORIGIN, x, 20.0) for x in (0.0, 10.0, 20.0)]
    outline = OutlinePoints.of_rows([bent, straight])
    assert outline.points == (*bent, *straight)
    assert outline.row_lengths_m == pytest.approx((5.0 + 6.0, 20.0), abs=2e-3)


def test_a_bad_row_length_is_an_error_naming_the_node(env: Any) -> None:
    bb, ctx, *_ = env
    bb.set("max_row_length_m", 0.0)
    node = _node(RowLengthCondition, bb, ctx)
    with pytest.raises(TreeError, match="max_row_length_m must be > 0"):
        _tick(node)


def test_the_plan_gives_its_longest_row() -> None:
    assert longest_row_m(_waypoints()) == pytest.approx(20.0, abs=1e-3)
    assert longest_row_m(WaypointList(())) is None


# ------------------------------------------------------------------ geometry
@pytest.mark.parametrize(
    ("point", "expected"),
    [
        ((10.0, 1.0), 0.0),  # inside
        ((0.0, 0.0), 0.0),  # a corner
        ((25.0, 1.0), 5.0),  # beyond the row ends
        ((10.0, -3.0), 3.0),  # beside row 1
        ((23.0, 6.8), 5.0),  # off a corner: the 3-4-5 triangle
    ],
)
def test_distance_outside_the_outline(point: tuple[float, float], expected: float) -> None:
    hull = convex_hull(np.array([[0.0, 0.0], [20.0, 0.0], [20.0, 2.8], [0.0, 2.8], [10.0, 1.0]]))
    assert len(hull) == 4  # the inner point is not on the hull
    assert distance_outside_m(hull, *point) == pytest.approx(expected)


def test_one_row_outlines_a_segment() -> None:
    hull = convex_hull(np.array([[0.0, 0.0], [20.0, 0.0]]))
    assert distance_outside_m(hull, 10.0, 2.0) == pytest.approx(2.0)
    assert distance_outside_m(hull, -3.0, -4.0) == pytest.approx(5.0)


def test_the_outline_is_in_metres_around_the_plan() -> None:
    outline = FieldOutline(_waypoints())
    east, north = outline.enu(*_latlon(24.0, 1.0))
    assert outline.distance_outside_m(east, north) == pytest.approx(4.0, abs=1e-3)
    with pytest.raises(WaypointsError):
        FieldOutline(WaypointList(()))


def test_a_curved_field_s_outline_holds_its_rows_bends() -> None:
    # One 20 m row bent at κ = 0.04 1/m (R = 25 m): its middle lies the sagitta
    # R(1 − cos(L/2R)) = 1.987 m beyond the chord of its ends, the waypoints.
    from vinenav.mission.stack import mission_waypoints
    from vinenav.world import World, WorldConfig

    cfg = {"rows": 1, "row_length_m": 20.0, "curvature_1pm": 0.04}
    world = World.from_config(WorldConfig.model_validate({"vineyard": cfg}))
    plan = mission_waypoints(world, 1)
    ends_only, with_rows = FieldOutline(plan), FieldOutline(plan, world.outline_points())
    sagitta_m = 25.0 * (1.0 - math.cos(10.0 / 25.0))
    apex = max(
        (enu_to_geodetic(world.origin, float(x), float(y)) for x, y in world.row(1).centerline),
        key=lambda p: ends_only.distance_outside_m(*ends_only.enu(p.latitude_deg, p.longitude_deg)),
    )
    east, north = ends_only.enu(apex.latitude_deg, apex.longitude_deg)
    assert ends_only.distance_outside_m(east, north) == pytest.approx(sagitta_m, abs=0.02)
    # the centre line is sampled every 2 m: the hull cuts the arc by a 2 m chord's sagitta
    assert with_rows.distance_outside_m(east, north) <= 25.0 * (1.0 - math.cos(1.0 / 25.0))


# ------------------------------------------------------------------ geofence
def _latlon(x: float, y: float) -> tuple[float, float]:
    p = enu_to_geodetic(ORIGIN, x, y)
    return p.latitude_deg, p.longitude_deg


def _fix(t: float, x: float, y: float, sigma: float = 0.02) -> NavSatFix:
    lat, lon = _latlon(x, y)
    return NavSatFix(
        Header(t, "gps"),
        lat,
        lon,
        240.0,
        status=NavSatStatus.GBAS_FIX,
        position_covariance=np.diag([sigma**2, sigma**2, 0.01]),
        position_covariance_type=CovarianceType.DIAGONAL_KNOWN,
    )


def test_the_geofence_stops_a_fix_heading_out_before_it_crosses(env: Any) -> None:
    bb, ctx, bus, _tf, clock = env
    bb.set("geofence_headland_m", 5.0)
    node = _node(InsideGeofenceCondition, bb, ctx, margin_m="0.1", reaction_s="0.5")
    # A robot leaving the row ends at 1 m/s, a fix every 0.2 s. The fence is 5 m
    # beyond x = 20; with 0.5 s of prediction at 1 m/s and 0.1 m of margin it stops
    # once the fix is more than 5 − 0.1 − 0.5 = 4.4 m out.
    table = [(20.1 + 0.2 * k, S) for k in range(22)]  # up to x = 24.3: 4.3 m out
    table.append((24.5, F))
    for k, (x, status) in enumerate(table):
        t = 0.2 * k
        clock.advance_to(round(t * 1e9))
        bus.publish("/gps/fix", _fix(t, x, 1.0))
        assert _tick(node) is status, x
    stop = _stop(bus)
    assert stop is not None
    assert stop.reason == "geofence"
    assert isinstance(node, InsideGeofenceCondition)
    assert node.least_slack_m < 0.0


def test_a_turn_along_the_fence_is_not_stopped(env: Any) -> None:
    bb, ctx, bus, _tf, clock = env
    bb.set("geofence_headland_m", 5.0)
    node = _node(InsideGeofenceCondition, bb, ctx)
    # An end-row circle of radius 1.4 m centred 3 m beyond the row end: it reaches 4.4 m
    # out, moving along the fence there; the prediction never passes 4.9 m.
    for k in range(40):
        t = 0.2 * k
        a = math.pi * k / 39
        clock.advance_to(round(t * 1e9))
        bus.publish("/gps/fix", _fix(t, 23.0 + 1.4 * math.sin(a), 1.4 - 1.4 * math.cos(a)))
        assert _tick(node) is S, k
    assert isinstance(node, InsideGeofenceCondition)
    assert 0.0 < node.least_slack_m < 0.6


@pytest.mark.parametrize(
    ("sigma", "status", "age_s"),
    [(1.0, NavSatStatus.SBAS_FIX, 0.0), (0.02, NavSatStatus.NO_FIX, 0.0), (0.02, None, 2.0)],
)
def test_without_a_trustworthy_fix_the_fence_cannot_judge(
    env: Any, sigma: float, status: NavSatStatus | None, age_s: float
) -> None:
    bb, ctx, bus, _tf, clock = env
    bb.set("geofence_headland_m", 5.0)
    node = _node(InsideGeofenceCondition, bb, ctx)
    fix = _fix(0.0, 40.0, 1.0, sigma)  # 20 m outside
    if status is not None:
        fix = NavSatFix(
            fix.header,
            fix.latitude_deg,
            fix.longitude_deg,
            fix.altitude_m,
            status=status,
            position_covariance=fix.position_covariance,
        )
    bus.publish("/gps/fix", fix)
    clock.advance_to(round(age_s * 1e9))
    assert _tick(node) is S
    assert _stop(bus) is None


# ------------------------------------------------------------------ trees
@pytest.mark.parametrize(
    ("algorithm", "expected"),
    [
        # Position agnostic never reads GNSS: the lost-row watchdogs only.
        ("lidar", ["RowInSightCondition", "RowLengthCondition"]),
        ("hybrid", ["RowInSightCondition", "RowLengthCondition", "InsideGeofenceCondition"]),
        # The baseline enters its rows up to 1.5 m early (GPSChecker's start radius) and
        # ends them on its waypoints: the geofence.
        ("gnss", ["InsideGeofenceCondition"]),
    ],
)
def test_each_main_tree_shows_its_safety_layer_in_the_root(
    algorithm: str, expected: list[str]
) -> None:
    from vinenav.behaviors import main_tree_path
    from vinenav.bt import load_tree
    from vinenav.mission.nodes import mission_registry

    tree = load_tree(main_tree_path(algorithm), mission_registry())
    safety = {"RowInSightCondition", "RowLengthCondition", "InsideGeofenceCondition"}
    in_root = [c.node_id() for c in tree.root.children if c.node_id() in safety]
    assert in_root == expected
    anywhere = [n.node_id() for n in tree.nodes if n.node_id() in safety]
    assert anywhere == expected  # nowhere else in the tree
    names = [c.name for c in tree.root.children]
    # After the end-of-mission condition (a finished mission is not a stop) and before
    # the navigation, which a stop halts.
    first = names.index(next(c.name for c in tree.root.children if c.node_id() in safety))
    assert names.index("EndOfMission") < first < names.index("Nav")
