"""The baseline main tree (Fig. 3.8–3.10) tick by tick, on scripted GNSS fixes and lines.

Rows along x in `map`: row 1 at y = 0 (start x = 0, end x = 20), row 2 at y = 2.4
driven back; the waypoints are their entries and exits (§3.3.3). The tree publishes
the `row` frame (a copy of map → base_link at start and at each row entry) and reads
its lines in it; the scripted walls are expressed there.
"""

from __future__ import annotations

import math

import numpy as np

from vinenav.behaviors import GnssWaypoint, WaypointList, main_tree_path
from vinenav.bt import BtContext, Status, load_tree
from vinenav.core.bus import Bus
from vinenav.core.clock import Clock
from vinenav.core.geodesy import GeodeticPoint, enu_to_geodetic
from vinenav.core.geometry import Pose2D
from vinenav.core.messages import Bool, Header, NavSatFix, RowLine, RowLines
from vinenav.core.tf import TfBuffer, TfError
from vinenav.mission.navigator_setup import mission_perception_config
from vinenav.mission.nodes import mission_registry
from vinenav.perception import assign_sides, fit_line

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
            ("first_tf", True),
            ("goal_reached", False),
            ("geofence_headland_m", 5.0),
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
            self._publish_walls(now)
        return self.tree.tick()

    def _publish_walls(self, now: float) -> None:
        """The current row's walls y = row_y ± 1.2 (map) as raw lines in `row`."""
        try:
            T_row_map = self.tf.lookup("row", "map")
        except TfError:
            return  # the tree has not published its frame yet
        row_y = 0.0 if self.robot.y_m < 1.2 else 2.4
        walls: list[RowLine] = []
        for y in (row_y + 1.2, row_y - 1.2):
            line = fit_line(T_row_map.transform_points(np.array([[0.0, y], [20.0, y]])))
            assert line is not None
            walls.append(line)
        left, right = assign_sides(walls, T_row_map @ self.robot)
        self.bus.publish("/row_lines_raw", RowLines(Header(now, "row"), left, right))


def test_waypoints_switch_modes_and_the_last_one_ends_the_mission() -> None:
    w = _World()
    bb = w.tree.blackboard
    # 1. start waypoint within 1.5 m → in-row; `row` = the start pose; lines → goal 2 m
    #    ahead in `row`, client R
    assert w.tick() is R  # `row` published, no lines in it yet: RowLines waits
    assert w.tf.lookup("map", "row") == w.robot
    assert not w.nav.requests
    assert w.tick() is R
    assert (bb.get("inrow"), bb.get("waypoint_index")) == (True, 1)
    goal = w.nav.requests[-1][0]
    assert goal.header.frame_id == "row"
    assert abs(goal.pose.x_m - 2.0) < 1e-6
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
    assert abs((w.tf.lookup("map", "row") @ turn[-1].pose).y_m - 2.4) < 1e-6
    # 4. the turn ends beside the next entry: GPS re-enabled, start waypoint → in-row
    w.robot = Pose2D(19.8, 2.4, 3.1416)
    w.nav.handles[-1].status = _Goal.SUCCEEDED
    assert w.tick() is S  # client S: goal reached
    w.tick()  # Goal Reached branch: `row` moves to the entry, clustering and GPS check on
    assert (bb.get("gps_check"), bb.get("clustering")) == (True, True)
    row = w.tf.lookup("map", "row")
    assert (row.x_m, row.y_m, math.cos(row.yaw_rad)) == (19.8, 2.4, math.cos(3.1416))
    w.tick()  # GPS: the entry of row 2 is 0.2 m away
    assert (bb.get("inrow"), bb.get("waypoint_index")) == (True, 3)
    # 5. row 2 toward −x; at its end the last waypoint → /end_of_mission, tree F
    for x in (15.0, 8.0, 1.0):
        w.robot = Pose2D(x, 2.4, 3.1416)
        w.tick()
        goal_in_map = w.tf.lookup("map", "row") @ w.nav.requests[-1][0].pose
        assert goal_in_map.x_m < x  # 2 m ahead along the row, toward −x of `map`
    w.robot = Pose2D(0.1, 2.4, 3.1416)
    w.tick()
    end = w.bus.latest("/end_of_mission", Bool)
    assert end is not None
    assert end.data is True
    assert w.tick() is F
