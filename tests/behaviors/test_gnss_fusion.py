"""The hybrid's GNSS nodes tick by tick: trust of the fix, end of row along the row.

Tables read ``tick. input → status - outputs``, as in py_trees' tests.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from vinenav.behaviors import GnssEndOfRowAction, GnssFixTrustworthyCondition, GnssWaypoint
from vinenav.behaviors.waypoints import WaypointList
from vinenav.bt import Blackboard, BtContext, BtNode, Status
from vinenav.bt.errors import TreeError
from vinenav.core.bus import Bus
from vinenav.core.clock import Clock
from vinenav.core.geodesy import GeodeticPoint, enu_to_geodetic
from vinenav.core.messages import CovarianceType, Header, NavSatFix, NavSatStatus
from vinenav.core.tf import TfBuffer

S, F, R = Status.SUCCESS, Status.FAILURE, Status.RUNNING
ORIGIN = GeodeticPoint(45.0628, 7.6616, 240.0)


def _node(cls: type[BtNode], bb: Blackboard, ctx: BtContext, **attrs: str) -> BtNode:
    node = cls()
    node.bind(bb, attrs)
    node.setup(context=ctx)
    return node


def _tick(node: BtNode) -> Status:
    for _ in node.tick():
        pass
    return node.status


def _fix(
    clock: Clock,
    x_m: float,
    y_m: float = 0.0,
    *,
    sigma_m: float = 0.02,
    status: NavSatStatus = NavSatStatus.GBAS_FIX,
    stamp_s: float | None = None,
) -> NavSatFix:
    p = enu_to_geodetic(ORIGIN, x_m, y_m)
    return NavSatFix(
        Header(clock.now_s if stamp_s is None else stamp_s, "gps"),
        p.latitude_deg,
        p.longitude_deg,
        240.0,
        status=status,
        position_covariance=np.diag([sigma_m**2, sigma_m**2, 0.01]),
        position_covariance_type=CovarianceType.DIAGONAL_KNOWN,
    )


def test_fix_trust_per_tick() -> None:
    clock, bus = Clock(), Bus()
    bb = Blackboard()
    ctx = BtContext.of(clock, bus, TfBuffer(), blackboard=bb)
    node = _node(GnssFixTrustworthyCondition, bb, ctx, max_sigma_m="0.1", max_age_s="1.0")
    rtk, sbas, no_fix = NavSatStatus.GBAS_FIX, NavSatStatus.SBAS_FIX, NavSatStatus.NO_FIX
    # tick  fix published before the tick (σ m, status, age s)   status
    table: list[tuple[tuple[float, NavSatStatus, float] | None, Status]] = [
        (None, F),  # 1. no fix yet
        ((0.02, rtk, 0.0), S),  # 2. RTK, σ 2 cm
        ((0.6, sbas, 0.0), F),  # 3. under canopy: SBAS, σ 0.6 m
        ((0.09, rtk, 0.0), S),  # 4. just below the port's 0.1 m
        ((0.02, no_fix, 0.0), F),  # 5. outage
        ((0.02, rtk, 1.5), F),  # 6. 1.5 s old: the receiver went silent
        ((0.02, rtk, 0.5), S),  # 7. 0.5 s old: fresh enough
    ]
    for i, (fix, status) in enumerate(table, start=1):
        clock.advance(2.0)
        if fix is not None:
            sigma, st, age = fix
            msg = _fix(clock, 1.0, sigma_m=sigma, status=st, stamp_s=clock.now_s - age)
            bus.publish("/gps/fix", msg)
        assert _tick(node) is status, f"tick {i}"
    clock.advance(2.0)
    assert _tick(node) is F  # 8. no new fix: the last one is 2 s old
    bus.publish("/gps/fix", NavSatFix(Header(clock.now_s, "gps"), math.nan, math.nan, 0.0))
    assert _tick(node) is F  # 9. status FIX without a position


def test_fix_trust_rejects_bad_ports() -> None:
    clock, bus = Clock(), Bus()
    bb = Blackboard()
    ctx = BtContext.of(clock, bus, TfBuffer(), blackboard=bb)
    node = _node(GnssFixTrustworthyCondition, bb, ctx, max_sigma_m="0")
    with pytest.raises(TreeError, match="max_sigma_m"):
        _tick(node)


def _two_rows() -> WaypointList:
    """Row 1 along +x from (0, 0) to (20, 0); row 2 back from (20, 2.8) to (0, 2.8)."""

    def wp(row: int, kind: str, x: float, y: float) -> GnssWaypoint:
        p = enu_to_geodetic(ORIGIN, x, y)
        return GnssWaypoint(row, kind, p.latitude_deg, p.longitude_deg)  # type: ignore[arg-type]

    return WaypointList(
        (wp(1, "start", 0, 0), wp(1, "end", 20, 0), wp(2, "start", 20, 2.8), wp(2, "end", 0, 2.8))
    )


def test_end_of_row_along_the_row_per_tick() -> None:
    clock, bus = Clock(), Bus()
    bb = Blackboard({"inrow": True, "row_ends": 0})
    ctx = BtContext.of(clock, bus, TfBuffer(), _two_rows(), blackboard=bb)
    node = _node(GnssEndOfRowAction, bb, ctx, threshold_m="0.1", max_lateral_m="1.0")
    # tick  fix (x, y)   row_ends  inrow before → status  inrow after
    assert _tick(node) is R  # 0. no fix yet
    table = [
        ((10.0, 0.0), 0, True, S, True),  # 1. mid row 1
        ((19.85, 0.0), 0, True, S, True),  # 2. 0.15 m before the end: not yet (0.1 m)
        ((19.95, 0.6), 0, True, S, False),  # 3. 0.05 m before, 0.6 m off the line → end
        ((20.5, 1.0), 0, False, S, False),  # 4. end-row mode: nothing to do
        ((20.5, 2.8), 1, True, S, True),  # 5. row 2 entered (counter at 1), runs −x
        ((0.5, 2.8), 1, True, S, True),  # 6. 0.5 m before row 2's end
        ((-0.2, 4.0), 1, True, S, True),  # 7. past the end but 1.2 m off the line
        ((-0.05, 2.9), 1, True, S, False),  # 8. past the end on the line → end
        ((-1.0, 2.8), 2, True, S, True),  # 9. after the last row: nothing to do
    ]
    for i, ((x, y), ends, inrow_before, status, inrow_after) in enumerate(table, start=1):
        clock.advance(1.0)
        bb.set("row_ends", ends)
        bb.set("inrow", inrow_before)
        bus.publish("/gps/fix", _fix(clock, x, y))
        assert _tick(node) is status, f"tick {i}"
        assert bb.get("inrow") is inrow_after, f"tick {i}"
    bus.publish("/gps/fix", _fix(clock, 0.0, 2.8, status=NavSatStatus.NO_FIX))
    bb.set("row_ends", 1)
    assert _tick(node) is R  # an outage: wait


def test_end_of_row_needs_both_waypoints_of_a_row() -> None:
    p = enu_to_geodetic(ORIGIN, 20.0, 0.0)
    only_end = WaypointList((GnssWaypoint(1, "end", p.latitude_deg, p.longitude_deg),))
    clock = Clock()
    bb = Blackboard({"inrow": True, "row_ends": 0})
    ctx = BtContext.of(clock, Bus(), TfBuffer(), only_end, blackboard=bb)
    with pytest.raises(TreeError, match="no start waypoint"):
        _node(GnssEndOfRowAction, bb, ctx)
