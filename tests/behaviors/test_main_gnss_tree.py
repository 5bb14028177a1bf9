"""The baseline main tree (Fig. 3.8–3.10) tick by tick, on scripted GNSS fixes and lines.

Rows along x in `map`: row 1 at y = 0 (start x = 0, end x = 20), row 2 at y = 2.4
driven back; the waypoints are their entries and exits (§3.3.3).
"""

from __future__ import annotations

from vinenav.behaviors import GnssWaypoint, WaypointList, main_tree_path
from vinenav.bt import BtContext, Status, load_tree
from vinenav.core.bus import Bus
from vinenav.core.clock import Clock
from vinenav.core.geodesy import GeodeticPoint, enu_to_geodetic
from vinenav.core.geometry import Pose2D
from vinenav.core.messages import Bool, Header, NavSatFix, RowLine, RowLines
from vinenav.core.tf import TfBuffer
from vinenav.mission.nodes import mission_registry
from vinenav.mission.stack import mission_perception_config

from .test_nodes import _Goal, _Navigator

S, F, R = Status.SUCCESS, Status.FAILURE, Status.RUNNING
ORIGIN = GeodeticPoint(45.0628, 7.6616, 240.0)


def _waypoints() -> WaypointList:
    pts = [
        (1, "start", 0.0, 0.0),
        (1, "end", 20.0, 0.0),
        (2, "start", 20.0, 2.4),
        (2, "end", 0.0, 2.4),
    ]
    out = []
    for row, kind, x, y in pts:
        p = enu_to_geodetic(ORIGIN, x, y)
        out.append(GnssWaypoint(row, kind, p.latitude_deg, p.longitude_deg))  # type: ignore[arg-type]
    return WaypointList(tuple(out))


class _World:
    def __init__(self) -> None:
        self.clock, self.bus, self.tf, self.nav = Clock(), Bus(), TfBuffer(), _Navigator()
        self.tf.set_transform("map", "odom", Pose2D(), 0.0, static=True)
        self.robot = Pose2D(0.5, 0.0, 0.0)
        self.tree = load_tree(main_tree_path("gnss"), mission_registry())
        for key, value in (
            ("row_ends", 0),
            ("inrow", True),
            ("clustering", True),
            ("gps_check", True),
            ("goal_reached", False),
        ):
            self.tree.blackboard.set(key, value)
        ctx = BtContext.of(
            self.clock, self.bus, self.tf, self.nav, _waypoints(), mission_perception_config()
        )
        self.tree.setup(ctx)

    def tick(self) -> Status:
        self.clock.advance(0.1)
        now = self.clock.now_s
        self.tf.set_transform("odom", "base_link", self.robot, now)
        p = enu_to_geodetic(ORIGIN, self.robot.x_m, self.robot.y_m)
        self.bus.publish(
            "/gps/fix", NavSatFix(Header(now, "gps"), p.latitude_deg, p.longitude_deg, 240.0)
        )
        if self.tree.blackboard.get("clustering"):
            row_y = 0.0 if self.robot.y_m < 1.2 else 2.4
            up, down = RowLine(0.0, row_y + 1.2, 0.0, 20.0), RowLine(0.0, row_y - 1.2, 0.0, 20.0)
            left, right = (up, down) if abs(self.robot.yaw_rad) < 1.6 else (down, up)
            self.bus.publish("/row_lines_raw", RowLines(Header(now, "map"), left, right))
        return self.tree.tick()


def test_waypoints_switch_modes_and_the_last_one_ends_the_mission() -> None:
    w = _World()
    bb = w.tree.blackboard
    # 1. start waypoint within 1.5 m → in-row; lines → goal 2 m ahead in `map`, client R
    assert w.tick() is R
    assert (bb.get("inrow"), bb.get("waypoint_index")) == (True, 1)
    assert w.nav.requests[-1][0].header.frame_id == "map"
    # 2. along the row, 0.5 m from the end: still in-row (threshold 0.3 m)
    for x in (5.0, 12.0, 19.5):
        w.robot = Pose2D(x, 0.0, 0.0)
        assert w.tick() is R
        assert bb.get("inrow") is True
    # 3. 0.2 m from the end waypoint → end-row in the same tick: GPS check and
    #    clustering off, the 6 circle goals sent (a left turn: y up to 2·d0 = 2.4)
    w.robot = Pose2D(19.8, 0.0, 0.0)
    assert w.tick() is R
    assert (bb.get("inrow"), bb.get("row_ends")) == (False, 1)
    assert (bb.get("gps_check"), bb.get("clustering")) == (False, False)
    turn = w.nav.requests[-1]
    assert len(turn) == 6
    assert abs(turn[-1].pose.y_m - 2.4) < 1e-6
    # 4. the turn ends beside the next entry: GPS re-enabled, start waypoint → in-row
    w.robot = Pose2D(19.8, 2.4, 3.1416)
    w.nav.handles[-1].status = _Goal.SUCCEEDED
    assert w.tick() is S  # client S: goal reached
    w.tick()  # Goal Reached branch: clustering and GPS check back on
    assert (bb.get("gps_check"), bb.get("clustering")) == (True, True)
    w.tick()  # GPS: the entry of row 2 is 0.2 m away
    assert (bb.get("inrow"), bb.get("waypoint_index")) == (True, 3)
    # 5. row 2 toward −x; at its end the last waypoint → /end_of_mission, tree F
    for x in (15.0, 8.0, 1.0):
        w.robot = Pose2D(x, 2.4, 3.1416)
        w.tick()
        assert w.nav.requests[-1][0].pose.x_m < x  # Δx < 0 (eq. 3.4)
    w.robot = Pose2D(0.1, 2.4, 3.1416)
    w.tick()
    end = w.bus.latest("/end_of_mission", Bool)
    assert end is not None
    assert end.data is True
    assert w.tick() is F
