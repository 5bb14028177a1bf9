"""``GPSCheckerNodeAction``: end of row from GNSS waypoints (§3.3.3, eq. 3.5–3.8).

At each tick, the haversine distance between the latest fix and the next waypoint
is compared with a threshold; below it, the navigation mode switches (``start``
waypoint → in-row, ``end`` → end-row) and the reference waypoint advances. After the
last waypoint the mission is over: ``Bool(true)`` on ``/end_of_mission``.

With ``pass_radius_m`` > 0 an ``end`` waypoint is also reached when the robot passes
it: the fix came within ``pass_radius_m`` and then moved ``pass_hysteresis_m``
farther away than its closest approach. The thesis' radius alone (0.3 m in the
mission) lets a robot that runs 0.5 m beside the row's end — a curved row, missing
plants near the end — drive on into the headland and beyond; the pass test needs
no row direction, which a curved row's chord would get wrong.

Where the fix cannot be used — NO_FIX (an outage), or a position the robot's fused
motion contradicts (multipath with a good covariance, which the map EKF's gate also
rejects) — the position is the fused dead reckoning from the last trusted fix
(:class:`~vinenav.localization.fix_guard.FixGuard`, docs/faults.md): a row end in
an outage is still reached, and a jump does not end a row early. With RTK fixes
every fix is trusted and the thesis' test is unchanged.
"""

from __future__ import annotations

import math
from typing import ClassVar

from vinenav.behaviors.topic_nodes import END_OF_MISSION_TOPIC
from vinenav.behaviors.waypoints import WaypointList, load_waypoints
from vinenav.bt.context import BtContext
from vinenav.bt.node import BtNode, Status
from vinenav.bt.ports import Port, input_port, output_port
from vinenav.core.bus import Bus
from vinenav.core.geodesy import haversine_m
from vinenav.core.messages import Bool, Imu, NavSatFix
from vinenav.core.tf import TfBuffer
from vinenav.localization.fix_guard import FixGuard, dead_reckoning


class GPSCheckerNodeAction(BtNode):
    """Switches the navigation mode at the GNSS row waypoints (§3.3.3).

    Ports:
        waypoints_file (in, str, default ""): the YAML of ``vinenav world waypoints``;
            empty = the :class:`WaypointList` service of the context.
        threshold_m (in, float, default 1.0): haversine distance that reaches a waypoint.
        start_threshold_m (in, float, default 0 = ``threshold_m``): the distance for row
            entries (``start``), which the end-row circle reaches from beside rather
            than through (docs/decisions.md).
        pass_radius_m (in, float, default 0 = off): an ``end`` waypoint the fix came
            this near is reached once the fix moves away again.
        pass_hysteresis_m (in, float, default 0.2): how much farther than the closest
            approach "moving away" is (above the fix noise).
        fix_topic (in, str, default ``/gps/fix``), end_topic (in, default ``/end_of_mission``).
        inrow (out, bool, default ``{inrow}``): navigation mode key.
        waypoint_index (out, int, default ``{waypoint_index}``): next waypoint.
        row_ends (out, int, default ``{row_ends}``): ``end`` waypoints reached so far.

    Returns SUCCESS; RUNNING until the first valid fix arrives. Services: Bus, and
    optionally TfBuffer (the fused ``map → base_link`` for dead reckoning).
    """

    PORTS: ClassVar[tuple[Port, ...]] = (
        input_port("waypoints_file", str, default="", description="waypoint YAML file"),
        input_port("threshold_m", float, default=1.0, description="m, waypoint reached, > 0"),
        input_port("start_threshold_m", float, default=0.0, description="m, for start waypoints"),
        input_port("pass_radius_m", float, default=0.0, description="m, end passed within"),
        input_port("pass_hysteresis_m", float, default=0.2, description="m, moving away"),
        input_port("fix_topic", str, default="/gps/fix", description="NavSatFix topic"),
        input_port("end_topic", str, default=END_OF_MISSION_TOPIC, description="Bool topic"),
        output_port("inrow", bool, default="{inrow}", description="navigation mode key"),
        output_port("waypoint_index", int, default="{waypoint_index}", description="next one"),
        output_port("row_ends", int, default="{row_ends}", description="end waypoints reached"),
    )

    def on_setup(self, context: BtContext) -> None:
        self._bus = context.require(Bus)
        self._tf = context.get(TfBuffer)
        self._guard = FixGuard()
        path = str(self.get_input("waypoints_file"))
        self._waypoints = load_waypoints(path) if path else context.require(WaypointList)
        self._index = 0
        self._ends = 0
        self._closest_m = math.inf

    def update(self) -> Status:
        threshold = float(self.get_input("threshold_m"))
        if not threshold > 0.0:
            raise self.error(f"threshold_m must be > 0, got {threshold}")
        end_topic = str(self.get_input("end_topic"))
        fix = self._bus.latest(str(self.get_input("fix_topic")), NavSatFix)
        pose, enu_yaw = dead_reckoning(self._tf, self._bus.latest("/imu/data", Imu))
        here = self._guard.position(fix, pose, enu_yaw)
        if here is None:
            return Status.RUNNING
        wps = self._waypoints.waypoints
        if self._index < len(wps):
            wp = wps[self._index]
            d = haversine_m(
                here.latitude_deg, here.longitude_deg, wp.latitude_deg, wp.longitude_deg
            )
            start_threshold = float(self.get_input("start_threshold_m"))
            limit = start_threshold if wp.kind == "start" and start_threshold > 0.0 else threshold
            if d < limit or (wp.kind == "end" and self._passed(d)):
                self.set_output("inrow", wp.kind == "start")
                if wp.kind == "end":
                    self._ends += 1
                self._index += 1
                self._closest_m = math.inf
        self.set_output("waypoint_index", self._index)
        self.set_output("row_ends", self._ends)
        self._bus.publish(end_topic, Bool(self._index >= len(wps)))
        return Status.SUCCESS

    def _passed(self, d_m: float) -> bool:
        """True when the fix came within ``pass_radius_m`` and now moves away."""
        radius = float(self.get_input("pass_radius_m"))
        if not radius > 0.0:
            return False
        if d_m < radius:
            self._closest_m = min(self._closest_m, d_m)
        return d_m > self._closest_m + float(self.get_input("pass_hysteresis_m"))
