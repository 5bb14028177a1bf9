"""The hybrid main tree (Chapter 5's fusion) tick by tick, on scripted inputs.

As ``test_main_lidar_tree``: the robot pose is set in TF, raw row lines are published
as ClusteringNodeAction would, a scripted navigator decides when goals succeed; and
a fix of chosen quality is published on ``/gps/fix`` at the robot's position each
tick. Walls at y = ±1.2 m from x = 0 to 20 m; row 1's waypoints (0, 0) → (20, 0).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from vinenav.behaviors import GnssWaypoint, WaypointList, main_tree_path
from vinenav.bt import BtContext, Status, load_tree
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
)
from vinenav.core.tf import TfBuffer
from vinenav.mission.config import MissionConfig
from vinenav.mission.navigator_setup import mission_perception_config
from vinenav.mission.nodes import mission_registry
from vinenav.mission.stack import initial_blackboard

from .test_nodes import _Navigator

#: Row lines are scripted (no scan): the row ends by §3.4.4's x_max test.
X_MAX = MissionConfig(headland_end_of_row=False)
S, F, R = Status.SUCCESS, Status.FAILURE, Status.RUNNING
ORIGIN = GeodeticPoint(45.0628, 7.6616, 240.0)
RTK = (0.02, NavSatStatus.GBAS_FIX)
CANOPY = (1.0, NavSatStatus.SBAS_FIX)
OUTAGE = (0.0, NavSatStatus.NO_FIX)


def _waypoints() -> WaypointList:
    out = []
    for row, kind, x, y in ((1, "start", 0.0, 0.0), (1, "end", 20.0, 0.0)):
        p = enu_to_geodetic(ORIGIN, x, y)
        out.append(GnssWaypoint(row, kind, p.latitude_deg, p.longitude_deg))  # type: ignore[arg-type]
    for row, kind, x, y in ((2, "start", 20.0, 2.4), (2, "end", 0.0, 2.4)):
        p = enu_to_geodetic(ORIGIN, x, y)
        out.append(GnssWaypoint(row, kind, p.latitude_deg, p.longitude_deg))  # type: ignore[arg-type]
    return WaypointList(tuple(out))


class _World:
    def __init__(self) -> None:
        self.clock, self.bus, self.tf, self.nav = Clock(), Bus(), TfBuffer(), _Navigator()
        self.tf.set_transform("map", "odom", Pose2D(), 0.0, static=True)
        self.robot = Pose2D(0.5, 0.0, 0.0)
        self.fix_quality: tuple[float, NavSatStatus] = RTK
        #: m, lateral error of the fix (a bias the covariance does not show).
        self.fix_offset_y_m = 0.0
        self.tree = load_tree(main_tree_path("hybrid"), mission_registry())
        initial_blackboard(self.tree, 2)
        ctx = BtContext.of(
            self.clock, self.bus, self.tf, self.nav, _waypoints(), mission_perception_config(X_MAX)
        )
        self.tree.setup(ctx)

    def _publish_fix(self, now: float) -> None:
        sigma, status = self.fix_quality
        p = enu_to_geodetic(ORIGIN, self.robot.x_m, self.robot.y_m + self.fix_offset_y_m)
        self.bus.publish(
            "/gps/fix",
            NavSatFix(
                Header(now, "gps"),
                p.latitude_deg if status != NavSatStatus.NO_FIX else float("nan"),
                p.longitude_deg if status != NavSatStatus.NO_FIX else float("nan"),
                240.0,
                status=status,
                position_covariance=np.diag([sigma**2, sigma**2, 0.01]),
                position_covariance_type=CovarianceType.DIAGONAL_KNOWN,
            ),
        )

    def tick(self) -> Status:
        self.clock.advance(0.1)
        now = self.clock.now_s
        self.tf.set_transform("odom", "base_link", self.robot, now)
        self._publish_fix(now)
        if self.tree.blackboard.get("clustering") and self.tf.has_frame("local"):
            local = self.tf.lookup("local", "map")
            a, b = local.transform_point(0.0, 1.2), local.transform_point(20.0, 1.2)
            c, d = local.transform_point(0.0, -1.2), local.transform_point(20.0, -1.2)

            def line(p: tuple[float, float], q: tuple[float, float]) -> RowLine:
                m = (q[1] - p[1]) / (q[0] - p[0])
                return RowLine(m, p[1] - m * p[0], min(p[0], q[0]), max(p[0], q[0]))

            self.bus.publish(
                "/row_lines_raw", RowLines(Header(now, "local"), line(a, b), line(c, d))
            )
        return self.tree.tick()

    @property
    def bb(self) -> Any:
        return self.tree.blackboard

    def drive_to(self, x_m: float, speed_mps: float = 1.0) -> Status:
        """Drive along the row at ``speed_mps`` (a tick per 0.1 s) to ``x_m``; the last status.

        A scripted jump of metres per tick would be a run towards the fence for the
        geofence, which predicts the fix 0.5 s ahead.
        """
        step = speed_mps * 0.1
        while x_m - self.robot.x_m > step:
            self.robot = Pose2D(self.robot.x_m + step, self.robot.y_m, self.robot.yaw_rad)
            assert self.tick() is R
        self.robot = Pose2D(x_m, self.robot.y_m, self.robot.yaw_rad)
        return self.tick()

    def settle_and_drive(self) -> None:
        for _ in range(15):
            assert self.tick() is R  # settling Delay (1.5 s)
        assert self.tick() is R  # in-row goal sent
        assert len(self.nav.requests) == 1


def test_rtk_fix_ends_the_row_at_the_waypoint_not_at_the_lidar_threshold() -> None:
    w = _World()
    w.settle_and_drive()
    # tick  robot x  fix   lidar_end  inrow
    table = [
        (6.0, RTK, False, True),
        (18.0, RTK, False, True),
        (19.5, RTK, False, True),  # within the LiDAR x_max test's 0.6 m, but LiDAR is off
        (19.85, RTK, False, True),  # 0.15 m before the end waypoint: not yet (0.1 m)
        (19.95, RTK, False, False),  # 0.05 m before: GNSS ends the row
    ]
    for i, (x, quality, lidar_end, inrow) in enumerate(table, start=1):
        w.fix_quality = quality
        assert w.drive_to(x) is R, f"row {i}"
        assert (w.bb.get("lidar_end"), w.bb.get("inrow")) == (lidar_end, inrow), f"row {i}"
    # next tick: the down counter counts the row end, EndRow sends the left turn
    assert w.tick() is R
    assert w.bb.get("row_ends") == 1
    turn = w.nav.requests[-1]
    assert len(turn) == 8
    assert turn[-2].pose.y_m > 2.0


def test_untrusted_fix_hands_the_row_end_to_lidar() -> None:
    w = _World()
    w.settle_and_drive()
    # tick  robot x  fix      lidar_end  inrow
    table = [
        (6.0, RTK, False, True),
        (10.0, CANOPY, True, True),  # σ 1 m under canopy: LiDAR's test
        (12.0, OUTAGE, True, True),  # NO_FIX
        (14.0, RTK, False, True),  # RTK again: GNSS
        (18.0, CANOPY, True, True),
        (19.5, CANOPY, True, False),  # LiDAR x_max test (§3.4.4) ends the row
    ]
    for i, (x, quality, lidar_end, inrow) in enumerate(table, start=1):
        w.fix_quality = quality
        assert w.drive_to(x) is R, f"row {i}"
        assert (w.bb.get("lidar_end"), w.bb.get("inrow")) == (lidar_end, inrow), f"row {i}"
    assert w.tick() is R
    assert w.bb.get("row_ends") == 1


def test_a_fix_far_off_the_row_line_does_not_end_the_row() -> None:
    # An RTK-class fix 1.5 m beside the row all along (a bias, or the next row's): it
    # moves as the robot does, so it is trusted, but at the end it is off the row line.
    w = _World()
    w.fix_offset_y_m = 1.5
    w.settle_and_drive()
    assert w.drive_to(19.95) is R
    assert (w.bb.get("lidar_end"), w.bb.get("inrow")) == (False, True)
    w = _World()
    w.fix_offset_y_m = 0.8  # within max_lateral_m = 1 m: the row ends
    w.settle_and_drive()
    assert w.drive_to(19.95) is R
    assert w.bb.get("inrow") is False


def test_a_jump_the_motion_does_not_explain_is_not_trusted() -> None:
    # Multipath (docs/faults.md): the RTK-class fix jumps 1.5 m sideways while the
    # robot is mid-row. It is not where the robot's motion puts it, so LiDAR's test
    # takes the row end over; once the jump is gone, GNSS again.
    w = _World()
    w.settle_and_drive()
    # tick  robot x  offset  lidar_end  inrow
    table = [
        (10.0, 0.0, False, True),
        (10.1, 1.5, True, True),  # the jump: not trusted, and the row does not end
        (10.2, 1.5, True, True),
        (10.3, 0.0, False, True),  # back where the motion says: trusted
    ]
    for i, (x, offset, lidar_end, inrow) in enumerate(table, start=1):
        w.fix_offset_y_m = offset
        assert w.drive_to(x) is R, f"row {i}"
        assert (w.bb.get("lidar_end"), w.bb.get("inrow")) == (lidar_end, inrow), f"row {i}"
