"""The GNSS geofence: the field outline from the waypoints, grown by the headland (issue 12).

The plan (the waypoints file of ``vinenav world waypoints``: every row's entry and
exit) outlines the field: its convex hull in a local east/north plane. The robot
may be anywhere within ``headland_m`` of it — the headland the turns use beyond the
row ends, the same growth at the sides — and never beyond. Where a trustworthy fix
says the robot would cross that line, :class:`InsideGeofenceCondition` stops it
(``geofence``; the stop itself is :mod:`vinenav.behaviors.safety`'s)::

        fence: everything within headland_m of the hull
      +-----------------------------------------+
      |    x------------------------------x     |   x  waypoints (row entries/exits)
      |    |  rows                        |     |
      |    x------------------------------x   p |   p  the fix, p + v·reaction_s
      +-----------------------------------------+      must stay margin_m inside

Curved rows bulge beyond the hull of their end points by their sagitta L²κ/8
(20 m rows at κ = 0.05 1/m: 2.5 m; 100 m rows at 0.01 1/m: 12.5 m). Where the
field file is known, the mission adds its rows' centre lines to the outline
(:class:`OutlinePoints`, a context service) so the hull follows the bends.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from itertools import pairwise
from typing import ClassVar

import numpy as np
from numpy.typing import NDArray

from vinenav.behaviors.safety import GEOFENCE, publish_stop, stop_topic_port
from vinenav.behaviors.waypoints import WaypointList, WaypointsError, load_waypoints
from vinenav.bt.context import BtContext
from vinenav.bt.node import BtNode, NodeKind, Status
from vinenav.bt.ports import Port, input_port
from vinenav.core.bus import Bus
from vinenav.core.geodesy import GeodeticPoint, geodetic_to_enu, haversine_m
from vinenav.core.messages import Imu, NavSatFix
from vinenav.core.tf import TfBuffer
from vinenav.localization.fix_guard import FixGuard, dead_reckoning
from vinenav.localization.gnss import is_trustworthy

FloatArray = NDArray[np.float64]


def convex_hull(points: FloatArray) -> FloatArray:
    """The convex hull of (N, 2) points, counter-clockwise, without repeats (monotone chain).

    Fewer than three distinct or collinear points give their extreme points (one or
    two rows: a segment).
    """
    pts = sorted({(float(x), float(y)) for x, y in np.asarray(points).reshape(-1, 2)})
    if len(pts) <= 2:
        return np.array(pts, dtype=np.float64).reshape(-1, 2)

    def cross(o: tuple[float, float], a: tuple[float, float], b: tuple[float, float]) -> float:
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower: list[tuple[float, float]] = []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 1e-12:
            lower.pop()
        lower.append(p)
    upper: list[tuple[float, float]] = []
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 1e-12:
            upper.pop()
        upper.append(p)
    return np.array(lower[:-1] + upper[:-1], dtype=np.float64)


def distance_outside_m(hull: FloatArray, x_m: float, y_m: float) -> float:
    """Distance (m) from (x, y) to the convex polygon ``hull`` (CCW); 0 inside it."""
    n = len(hull)
    if n == 0:
        raise ValueError("empty hull")
    if n == 1:
        return math.hypot(x_m - hull[0, 0], y_m - hull[0, 1])
    a = hull
    b = np.roll(hull, -1, axis=0) if n > 2 else hull[::-1]
    ab = b - a
    ap = np.array([x_m, y_m]) - a
    if n > 2 and bool(np.all(ab[:, 0] * ap[:, 1] - ab[:, 1] * ap[:, 0] >= 0.0)):
        return 0.0
    t = np.clip(np.sum(ap * ab, axis=1) / np.sum(ab * ab, axis=1), 0.0, 1.0)
    d = ap - t[:, None] * ab
    return float(np.min(np.hypot(d[:, 0], d[:, 1])))


@dataclass(frozen=True, slots=True)
class OutlinePoints:
    """Points of the field beyond its waypoints (WGS84): the rows' centre lines.

    A context service (``World.outline_rows``): the bends of curved rows, which
    the row ends alone do not outline. ``row_lengths_m``: each row's length along
    its centre line (empty when the points do not come row by row).
    """

    points: tuple[GeodeticPoint, ...]
    row_lengths_m: tuple[float, ...] = ()

    @classmethod
    def of_rows(cls, rows: Sequence[Sequence[GeodeticPoint]]) -> OutlinePoints:
        """The outline of rows given point by point along their centre lines."""
        lengths = tuple(
            sum(
                haversine_m(a.latitude_deg, a.longitude_deg, b.latitude_deg, b.longitude_deg)
                for a, b in pairwise(row)
            )
            for row in rows
        )
        return cls(tuple(p for row in rows for p in row), lengths)


class FieldOutline:
    """The convex hull of a plan's waypoints (and ``extra`` points of the field) in the
    east/north plane of its first waypoint."""

    def __init__(self, waypoints: WaypointList, extra: Sequence[GeodeticPoint] = ()) -> None:
        if not waypoints.waypoints:
            raise WaypointsError("the geofence needs waypoints (the field outline)")
        first = waypoints.waypoints[0]
        self.anchor = GeodeticPoint(first.latitude_deg, first.longitude_deg, 0.0)
        enu = [self.enu(w.latitude_deg, w.longitude_deg) for w in waypoints.waypoints]
        enu += [self.enu(p.latitude_deg, p.longitude_deg) for p in extra]
        self.hull = convex_hull(np.array(enu, dtype=np.float64))

    def enu(self, latitude_deg: float, longitude_deg: float) -> tuple[float, float]:
        """(east_m, north_m) of a WGS84 position around the outline's anchor."""
        return geodetic_to_enu(self.anchor, GeodeticPoint(latitude_deg, longitude_deg, 0.0))

    def distance_outside_m(self, east_m: float, north_m: float) -> float:
        """Distance (m) of an east/north point outside the outline; 0 inside."""
        return distance_outside_m(self.hull, east_m, north_m)


class InsideGeofenceCondition(BtNode):
    """SUCCESS while a trustworthy fix keeps the robot inside the geofence (issue 12).

    The fence is everything within ``headland_m`` of the field outline
    (:class:`FieldOutline`). With the fix's east/north position p and its velocity v
    from the previous fix (fixes up to ``max_age_s`` apart), the condition fails when
    p or p + v·``reaction_s`` lies more than ``headland_m − margin_m`` outside the
    outline: the robot stops before its ``base_link`` crosses the fence, including
    the distance it covers until the stop takes hold (the fix period, the tree's
    tick, the wheels' response). Without a trustworthy fix (status ≥ FIX, σ ≤
    ``max_sigma_m``, ≤ ``max_age_s`` old, as ``GnssFixTrustworthyCondition``, and
    where the robot's motion puts it: :class:`~vinenav.localization.fix_guard.FixGuard`
    on TF ``map → base_link`` and ``/imu/data``, so that a multipath jump is not read
    as a run towards the fence) the fence cannot be judged and the condition holds;
    the row watchdogs of
    :mod:`vinenav.behaviors.safety` do not need the fix.

    Ports:
        waypoints_file (in, str, default ""): the YAML of ``vinenav world waypoints``;
            empty = the :class:`WaypointList` service of the context.
        headland_m (in, float, default ``{geofence_headland_m}``): m, > 0; the growth
            of the outline (``MissionConfig.geofence_headland_m``: by default the
            world file's headland, less where a neighbouring block is nearer).
        margin_m (in, float, default 0.1): m, ≥ 0; kept between the fence and the
            predicted position.
        reaction_s (in, float, default 0.5): s, ≥ 0; the prediction horizon.
        fix_topic (in, str, default ``/gps/fix``): NavSatFix topic.
        max_sigma_m (in, float, default 0.1), max_age_s (in, float, default 1.0): the
            trust test.
        stop_topic (in, str, default ``/safety_stop``).

    Returns SUCCESS, or FAILURE after publishing a ``geofence`` stop. Services: Bus,
    Clock, WaypointList unless ``waypoints_file``, optionally TfBuffer and
    :class:`OutlinePoints` (added to the outline). ``least_slack_m`` keeps the
    smallest distance between the fence less its margin and the predicted position.
    """

    KIND: ClassVar[NodeKind] = NodeKind.CONDITION
    PORTS: ClassVar[tuple[Port, ...]] = (
        input_port("waypoints_file", str, default="", description="waypoint YAML file"),
        input_port(
            "headland_m",
            float,
            default="{geofence_headland_m}",
            description="m, the outline's growth, > 0",
        ),
        input_port("margin_m", float, default=0.1, description="m, kept inside the fence, ≥ 0"),
        input_port("reaction_s", float, default=0.5, description="s, prediction horizon, ≥ 0"),
        input_port("fix_topic", str, default="/gps/fix", description="NavSatFix topic"),
        input_port("max_sigma_m", float, default=0.1, description="m, largest σ trusted, > 0"),
        input_port("max_age_s", float, default=1.0, description="s, oldest fix trusted, > 0"),
        stop_topic_port(),
    )

    def on_setup(self, context: BtContext) -> None:
        self._bus = context.require(Bus)
        self._clock = context.clock
        self._tf = context.get(TfBuffer)
        self._guard = FixGuard()
        path = str(self.get_input("waypoints_file"))
        waypoints = load_waypoints(path) if path else context.require(WaypointList)
        try:
            extra = context.get(OutlinePoints)
            self.outline = FieldOutline(waypoints, extra.points if extra is not None else ())
        except WaypointsError as err:
            raise self.error(str(err)) from err
        self._last: tuple[float, float, float] | None = None  # stamp, east, north
        self._velocity = (0.0, 0.0)
        #: m, the smallest slack (fence − margin − predicted distance outside) so far.
        self.least_slack_m = math.inf

    def _inputs(self) -> tuple[float, float, float, float, float]:
        values = tuple(
            float(self.get_input(name))
            for name in ("headland_m", "margin_m", "reaction_s", "max_sigma_m", "max_age_s")
        )
        headland, margin, reaction, sigma, age = values
        for name, value, ok in (
            ("headland_m", headland, headland > 0.0),
            ("margin_m", margin, margin >= 0.0),
            ("reaction_s", reaction, reaction >= 0.0),
            ("max_sigma_m", sigma, sigma > 0.0),
            ("max_age_s", age, age > 0.0),
        ):
            if not ok:
                raise self.error(f"{name} out of range, got {value}")
        return headland, margin, reaction, sigma, age

    def update(self) -> Status:
        headland, margin, reaction, max_sigma, max_age = self._inputs()
        fix = self._bus.latest(str(self.get_input("fix_topic")), NavSatFix)
        now = self._clock.now_s
        if fix is None or now - fix.header.stamp_s > max_age or not is_trustworthy(fix, max_sigma):
            self._last = None
            return Status.SUCCESS
        pose, enu_yaw = dead_reckoning(self._tf, self._bus.latest("/imu/data", Imu))
        self._guard.position(fix, pose, enu_yaw)
        if not self._guard.trusted:  # a jump the motion does not explain (multipath)
            self._last = None
            return Status.SUCCESS
        stamp = fix.header.stamp_s
        if self._last is None or stamp != self._last[0]:
            east, north = self.outline.enu(fix.latitude_deg, fix.longitude_deg)
            last = self._last
            dt = stamp - last[0] if last is not None else 0.0
            if last is not None and 0.0 < dt <= max_age:
                self._velocity = ((east - last[1]) / dt, (north - last[2]) / dt)
            else:
                self._velocity = (0.0, 0.0)
            self._last = (stamp, east, north)
        _stamp, east, north = self._last
        ahead = reaction + max(0.0, now - stamp)
        outside = max(
            self.outline.distance_outside_m(east, north),
            self.outline.distance_outside_m(
                east + self._velocity[0] * ahead, north + self._velocity[1] * ahead
            ),
        )
        slack = headland - margin - outside
        self.least_slack_m = min(self.least_slack_m, slack)
        if slack >= 0.0:
            return Status.SUCCESS
        publish_stop(
            self,
            self._bus,
            GEOFENCE,
            f"the fix heads {outside:.2f} m beyond the field outline, the fence is at "
            f"{headland:g} m (margin_m {margin:g})",
        )
        return Status.FAILURE
