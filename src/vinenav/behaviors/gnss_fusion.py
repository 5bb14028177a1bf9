"""GNSS where it is trustworthy, LiDAR otherwise: the hybrid end of row (Chapter 5).

The thesis' conclusion proposes fusing the two algorithms through the BT's
modularity: GNSS end-of-row detection where conditions are favourable, the LiDAR
detection (§3.4.4) elsewhere. Two nodes make that switch in ``main_hybrid.xml``:

- ``GnssFixTrustworthyCondition``: the latest ``/gps/fix`` has a position (status ≥
  FIX), a horizontal σ below ``max_sigma_m``, is fresh
  (:func:`vinenav.localization.gnss.is_trustworthy`), and lies where the robot's
  dead reckoning says it should (:class:`vinenav.localization.fix_guard.FixGuard`:
  a multipath jump with a good covariance is not trusted, docs/faults.md).
- ``GnssEndOfRowAction``: the end of the current row from the fix (eq. 3.5–3.8's
  waypoints), as an along-row test rather than GPSChecker's radius: the row ends
  when the fix is within ``threshold_m`` of the row's ``end`` waypoint *along the
  row* and within ``max_lateral_m`` of it across, so a robot driving a little off the
  waypoint's line still ends the row (docs/decisions.md).
"""

from __future__ import annotations

import math
from typing import ClassVar

from vinenav.behaviors.waypoints import GnssWaypoint, WaypointList, load_waypoints
from vinenav.bt.context import BtContext
from vinenav.bt.node import BtNode, NodeKind, Status
from vinenav.bt.ports import Port, inout_port, input_port
from vinenav.core.bus import Bus
from vinenav.core.geodesy import GeodeticPoint, geodetic_to_enu
from vinenav.core.messages import Imu, NavSatFix
from vinenav.core.tf import TfBuffer
from vinenav.localization.fix_guard import FixGuard, dead_reckoning
from vinenav.localization.gnss import has_fix, is_trustworthy


class GnssFixTrustworthyCondition(BtNode):
    """SUCCESS while the GNSS fix can be trusted for end-of-row detection (Chapter 5).

    Ports:
        fix_topic (in, str, default ``/gps/fix``): NavSatFix topic.
        max_sigma_m (in, float, default 0.1): m, > 0; largest horizontal σ (the fix's
            covariance) trusted: RTK fixes (σ of a few cm) pass, SBAS/single-point
            fixes under canopy (σ ≥ 0.6 m) do not.
        max_age_s (in, float, default 1.0): s, > 0; an older fix (the receiver went
            silent) is not trusted.

    A fix that is not where the dead-reckoned motion since the last trusted fix puts
    it (TF ``map → base_link``, ``/imu/data`` yaw; :class:`FixGuard`) is not trusted.

    Returns SUCCESS when trustworthy, FAILURE otherwise. Services: Bus, Clock, and
    optionally TfBuffer (without it, no dead-reckoning check).
    """

    KIND: ClassVar[NodeKind] = NodeKind.CONDITION
    PORTS: ClassVar[tuple[Port, ...]] = (
        input_port("fix_topic", str, default="/gps/fix", description="NavSatFix topic"),
        input_port("max_sigma_m", float, default=0.1, description="m, largest σ trusted, > 0"),
        input_port("max_age_s", float, default=1.0, description="s, oldest fix trusted, > 0"),
    )

    def on_setup(self, context: BtContext) -> None:
        self._bus = context.require(Bus)
        self._clock = context.clock
        self._tf = context.get(TfBuffer)
        self._guard = FixGuard()

    def update(self) -> Status:
        max_sigma = float(self.get_input("max_sigma_m"))
        max_age = float(self.get_input("max_age_s"))
        if not max_sigma > 0.0:
            raise self.error(f"max_sigma_m must be > 0, got {max_sigma}")
        if not max_age > 0.0:
            raise self.error(f"max_age_s must be > 0, got {max_age}")
        fix = self._bus.latest(str(self.get_input("fix_topic")), NavSatFix)
        fresh = fix is not None and self._clock.now_s - fix.header.stamp_s <= max_age
        pose, enu_yaw = dead_reckoning(self._tf, self._bus.latest("/imu/data", Imu))
        self._guard.position(fix, pose, enu_yaw)
        ok = fresh and is_trustworthy(fix, max_sigma) and self._guard.trusted
        return Status.SUCCESS if ok else Status.FAILURE


def _point(w: GnssWaypoint) -> GeodeticPoint:
    return GeodeticPoint(w.latitude_deg, w.longitude_deg, 0.0)


class GnssEndOfRowAction(BtNode):
    """Ends the current row where the GNSS fix reaches the row's end (§3.3.3, Chapter 5).

    The current row is the ``row_ends``-th row of the waypoint list (the down
    counter's count, so the mission order of the waypoints). With ``d_along`` the
    fix's signed distance past the row's ``end`` waypoint along the row (from its
    ``start`` waypoint) and ``d_across`` its distance from the row's line, the row
    ends when ``d_along ≥ −threshold_m`` and ``|d_across| ≤ max_lateral_m``.

    Ports:
        waypoints_file (in, str, default ""): the YAML of ``vinenav world waypoints``;
            empty = the :class:`WaypointList` service of the context.
        threshold_m (in, float, default 0.3): m, ≥ 0; the row ends this far before the
            end waypoint (the detection lead).
        max_lateral_m (in, float, default 1.0): m, > 0; farther from the row's line the
            fix is not in this row.
        fix_topic (in, str, default ``/gps/fix``): NavSatFix topic.
        row_ends (in, int, default ``{row_ends}``): rows ended so far.
        inrow (inout, bool, default ``{inrow}``): navigation mode; read to act only in
            the row, written ``false`` at its end.

    Returns SUCCESS (also in end-row mode and after the last row); RUNNING while there
    is no usable fix. Services: Bus, WaypointList unless ``waypoints_file``.
    """

    PORTS: ClassVar[tuple[Port, ...]] = (
        input_port("waypoints_file", str, default="", description="waypoint YAML file"),
        input_port("threshold_m", float, default=0.3, description="m, lead before the end, ≥ 0"),
        input_port("max_lateral_m", float, default=1.0, description="m, off the row line, > 0"),
        input_port("fix_topic", str, default="/gps/fix", description="NavSatFix topic"),
        input_port("row_ends", int, default="{row_ends}", description="rows ended so far"),
        inout_port("inrow", bool, default="{inrow}", description="navigation mode key"),
    )

    def on_setup(self, context: BtContext) -> None:
        self._bus = context.require(Bus)
        path = str(self.get_input("waypoints_file"))
        waypoints = load_waypoints(path) if path else context.require(WaypointList)
        starts = {w.row: w for w in waypoints.waypoints if w.kind == "start"}
        self._rows: list[tuple[GeodeticPoint, float, float]] = []
        for end in (w for w in waypoints.waypoints if w.kind == "end"):
            start = starts.get(end.row)
            if start is None:
                raise self.error(f"row {end.row} has an end waypoint but no start waypoint")
            east, north = geodetic_to_enu(_point(end), _point(start))
            length = math.hypot(east, north)
            if length <= 0.0:
                raise self.error(f"row {end.row}: its start and end waypoints coincide")
            # Unit vector along the row (start → end), in the end waypoint's ENU axes.
            self._rows.append((_point(end), -east / length, -north / length))

    def update(self) -> Status:
        threshold = float(self.get_input("threshold_m"))
        lateral = float(self.get_input("max_lateral_m"))
        if not threshold >= 0.0:
            raise self.error(f"threshold_m must be >= 0, got {threshold}")
        if not lateral > 0.0:
            raise self.error(f"max_lateral_m must be > 0, got {lateral}")
        if not bool(self.get_input("inrow")):
            return Status.SUCCESS
        k = int(self.get_input("row_ends"))
        if not 0 <= k < len(self._rows):
            return Status.SUCCESS
        fix = self._bus.latest(str(self.get_input("fix_topic")), NavSatFix)
        if fix is None or not has_fix(fix):
            return Status.RUNNING
        end, ux, uy = self._rows[k]
        east, north = geodetic_to_enu(end, GeodeticPoint(fix.latitude_deg, fix.longitude_deg, 0.0))
        along = east * ux + north * uy
        across = -east * uy + north * ux
        if along >= -threshold and abs(across) <= lateral:
            self.set_output("inrow", False)
        return Status.SUCCESS
