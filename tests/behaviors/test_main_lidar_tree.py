"""The position-agnostic main tree (Fig. 3.12–3.14) tick by tick, on scripted inputs.

The robot pose is set in TF, the raw row lines are published as ClusteringNodeAction
would (no scan, so clustering itself does nothing), and a scripted navigator decides
when goals succeed. 10 Hz ticks, sim clock.
"""

from __future__ import annotations

from typing import Any

import pytest

from vinenav.behaviors import main_tree_path
from vinenav.bt import BtContext, Status, load_tree
from vinenav.core.bus import Bus
from vinenav.core.clock import Clock
from vinenav.core.geometry import Pose2D
from vinenav.core.messages import Bool, Header, RowLine, RowLines
from vinenav.core.tf import TfBuffer
from vinenav.mission.config import MissionConfig
from vinenav.mission.navigator_setup import mission_perception_config
from vinenav.mission.nodes import mission_registry

from .test_nodes import _Goal, _Navigator

#: Row lines are scripted (no scan): the row ends by §3.4.4's x_max test.
X_MAX = MissionConfig(headland_end_of_row=False)
S, F, R = Status.SUCCESS, Status.FAILURE, Status.RUNNING


class _World:
    def __init__(self) -> None:
        self.clock, self.bus, self.tf, self.nav = Clock(), Bus(), TfBuffer(), _Navigator()
        self.tf.set_transform("map", "odom", Pose2D(), 0.0, static=True)
        self.robot = Pose2D(0.5, 0.0, 0.0)
        self.tree = load_tree(main_tree_path("lidar"), mission_registry())
        for key, value in (
            ("rows", 2),
            ("row_ends", 0),
            ("inrow", True),
            ("clustering", True),
            ("settling", True),
            ("first_tf", True),
            ("goal_reached", False),
            ("rows_done", False),
            ("max_row_length_m", 200.0),
            ("row_length_along_path", False),
        ):
            self.tree.blackboard.set(key, value)
        ctx = BtContext.of(
            self.clock, self.bus, self.tf, self.nav, mission_perception_config(X_MAX)
        )
        self.tree.setup(ctx)

    def tick(self, x_end_m: float = 20.0) -> Status:
        self.clock.advance(0.1)
        now = self.clock.now_s
        self.tf.set_transform("odom", "base_link", self.robot, now)
        if self.tree.blackboard.get("clustering") and self.tf.has_frame("local"):
            local = self.tf.lookup("local", "map")
            # Walls at y = ±1.2 in map, from x = 0 to x_end, seen in `local`.
            a = local.transform_point(0.0, 1.2)
            b = local.transform_point(x_end_m, 1.2)
            c = local.transform_point(0.0, -1.2)
            d = local.transform_point(x_end_m, -1.2)

            def line(p: tuple[float, float], q: tuple[float, float]) -> RowLine:
                m = (q[1] - p[1]) / (q[0] - p[0])
                return RowLine(m, p[1] - m * p[0], min(p[0], q[0]), max(p[0], q[0]))

            left, right = line(a, b), line(c, d)
            if abs(self.robot.yaw_rad) > 1.6:
                left, right = right, left
            self.bus.publish("/row_lines_raw", RowLines(Header(now, "local"), left, right))
        return self.tree.tick()

    @property
    def bb(self) -> Any:
        return self.tree.blackboard


def test_settle_drive_detect_turn_and_finish() -> None:
    w = _World()
    # tick  1–15: settling Delay (1.5 s) → root R, nothing sent; `local` = start pose
    for _ in range(15):
        assert w.tick() is R
    assert w.nav.requests == []
    assert w.tf.lookup("map", "local").x_m == 0.5
    # tick 16: settling done → InRow: lines averaged, in-row goal sent, client R
    assert w.tick() is R
    assert w.bb.get("settling") is False
    assert len(w.nav.requests) == 1
    (goal,) = w.nav.requests[0]
    assert goal.header.frame_id == "local"
    assert goal.pose.x_m - w.tf.lookup("local", "base_link").x_m == 2.0
    # driving along the row: still in-row, the goal follows the robot
    for x in (2.0, 6.0, 12.0, 18.0):
        w.robot = Pose2D(x, 0.0, 0.0)
        assert w.tick() is R
        assert w.bb.get("inrow") is True
    # robot within 0.6 m of x_max (20 m in map, 19.5 m in local) → end of row (§3.4.4)
    w.robot = Pose2D(19.5, 0.0, 0.0)
    w.tick()
    assert w.bb.get("inrow") is False
    # next tick: down counter 2 → 1, EndRow sends exit + 6 circle + entry goals
    assert w.tick() is R
    assert w.bb.get("row_ends") == 1
    assert w.bb.get("rows_remaining") == 1
    assert w.bb.get("clustering") is False
    turn = w.nav.requests[-1]
    assert len(turn) == 8
    assert turn[-2].pose.y_m > 2.0  # a left turn into the next row
    # the turn is driven: client R until the navigator reports success
    w.robot = Pose2D(20.0, 1.2, 1.57)
    assert w.tick() is R
    w.nav.handles[-1].status = _Goal.SUCCEEDED
    w.robot = Pose2D(18.5, 2.4, 3.1416)
    # goal reached → client S → Goal Reached branch on the following tick
    w.tick()
    w.tick()
    assert w.bb.get("inrow") is True
    assert w.bb.get("settling") is True
    assert w.bb.get("clustering") is True
    assert abs(w.tf.lookup("map", "local").yaw_rad) > 3.0  # `local` now faces back along row 2
    # settle again, then drive row 2 toward −x in map (+x in local) to its end
    for _ in range(16):
        w.tick()
    assert w.bb.get("settling") is False
    before = len(w.nav.requests)
    for x in (15.0, 8.0, 2.0):
        w.robot = Pose2D(x, 2.4, 3.1416)
        w.tick()
    assert len(w.nav.requests) > before
    w.robot = Pose2D(0.4, 2.4, 3.1416)  # the walls start at x = 0 in map: the row end
    w.tick()
    assert w.bb.get("inrow") is False
    # second row end → counter 0: no turn, one goal out to the row's end along the row
    assert w.tick() is R
    assert w.bb.get("rows_remaining") == 0
    assert w.bus.latest("/end_of_mission", Bool) == Bool(False)
    (exit_goal,) = w.nav.requests[-1]
    out = w.tf.lookup("map", "local").compose(exit_goal.pose)
    # no TurnPlan service here: the thesis' exit goal, exit_distance_m (1 m) ahead of the
    # robot at x = 0.4 along row 2's line, facing −x (the TurnPlan's exit: test_turn_exit)
    assert (out.x_m, out.y_m, abs(out.yaw_rad)) == pytest.approx((-0.6, 2.4, 3.1416), abs=1e-3)
    # driven: /end_of_mission true → the tree fails: mission over
    w.nav.handles[-1].status = _Goal.SUCCEEDED
    w.robot = out
    statuses = [w.tick() for _ in range(3)]
    assert statuses[-1] is F
    end = w.bus.latest("/end_of_mission", Bool)
    assert end is not None
    assert end.data is True


def test_a_failed_drive_out_of_the_last_row_still_ends_the_mission_where_it_stands() -> None:
    w = _World()
    w.bb.set("rows", 1)
    for _ in range(16):
        w.tick()
    w.robot = Pose2D(19.5, 0.0, 0.0)  # within 0.6 m of the walls' end at x = 20
    w.tick()
    assert w.bb.get("inrow") is False
    assert w.tick() is R
    (exit_goal,) = w.nav.requests[-1]
    assert exit_goal.pose.x_m == pytest.approx(20.0)  # 1 m ahead (`local` starts at x = 0.5)
    w.nav.handles[-1].status = _Goal.ABORTED
    statuses = [w.tick() for _ in range(3)]
    assert statuses[-1] is F
    assert w.bus.latest("/end_of_mission", Bool) == Bool(True)
    assert w.nav.requests[-1] == [exit_goal]  # no turn was sent after the failed goal
