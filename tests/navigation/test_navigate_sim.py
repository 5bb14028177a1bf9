"""NavigateThroughPoses in the simulator: open ground, rows, U-turn, blocked row, preemption."""

from __future__ import annotations

import itertools

import numpy as np

from tests.navigation.harness import make_rig, pose, wall_cloud_publisher
from vinenav.core.messages import Path, Twist
from vinenav.navigation import ControllerErrorCode, GoalStatus, PlannerErrorCode
from vinenav.navigation.services import NavEvent
from vinenav.world.config import ObstacleConfig, StartConfig, VineyardConfig, WorldConfig
from vinenav.world.model import World

OPEN_GROUND = WorldConfig(
    vineyard=VineyardConfig(rows=1, extra_walls=0, row_length_m=1.0, headland_m=40.0),
    start=StartConfig(distance_into_row_m=-30.0),
)


def test_five_poses_in_open_ground() -> None:
    rig = make_rig(OPEN_GROUND)
    start = rig.sim.ground_truth
    x0, y0 = start.x_m, start.y_m
    goals = [(2.0, 0.0), (4.0, 1.5), (6.0, 1.5), (7.5, -0.5), (9.0, -2.0)]
    poses = [pose(x0 + dx, y0 + dy, 0.0) for dx, dy in goals]
    plans: list[Path] = []
    rig.bus.subscribe("/plan", plans.append)
    handle = rig.nav.navigate_through_poses(poses)
    assert rig.run(handle, timeout_s=60.0)
    assert handle.status is GoalStatus.SUCCEEDED, handle.result
    assert handle.result is not None
    assert handle.result.error_code == 0
    assert rig.sim.collisions == []
    # The first plan passes within 0.1 m of every pose, in order.
    first = plans[0].poses[:, :2]
    idx = []
    for p in poses:
        d = np.hypot(first[:, 0] - p.pose.x_m, first[:, 1] - p.pose.y_m)
        assert d.min() < 0.1, (p.pose, d.min())
        idx.append(int(np.argmin(d)))
    assert idx == sorted(idx)
    # The robot drives by every pose (RPP cuts corners by less than its lookahead)
    # and stops within the goal tolerance of the last one.
    traj = rig.path()
    for p in poses:
        assert np.hypot(traj[:, 1] - p.pose.x_m, traj[:, 2] - p.pose.y_m).min() < 0.35
    end = rig.sim.ground_truth
    assert np.hypot(end.x_m - poses[-1].pose.x_m, end.y_m - poses[-1].pose.y_m) < 0.25
    assert handle.feedback.poses_remaining == 1
    assert handle.feedback.distance_remaining_m < 0.3


def test_row_with_wall_cloud_stays_on_the_centre_line() -> None:
    cfg = WorldConfig(start=StartConfig(lateral_offset_m=0.3, yaw_offset_deg=5.0))
    rig = make_rig(cfg)
    wall_cloud_publisher(rig)
    row = rig.world.row(1)
    ends = [row.start_xy + (row.end_xy - row.start_xy) * f for f in (0.4, 0.7, 0.98)]
    yaw = row.heading_rad
    handle = rig.nav.navigate_through_poses([pose(float(x), float(y), yaw) for x, y in ends])
    assert rig.run(handle, timeout_s=80.0)
    assert handle.status is GoalStatus.SUCCEEDED, handle.result
    assert rig.sim.collisions == []
    traj = rig.path()
    along = np.hypot(traj[:, 1] - row.start_xy[0], traj[:, 2] - row.start_xy[1])
    steady = (along > 9.0) & (along < 19.0)  # after the first goal
    offset = np.abs(row.offset_from_centerline(traj[steady, 1:3]))
    assert steady.sum() > 100
    assert offset.max() < 0.1, offset.max()


def circle_goals(
    x_odom: float, y_odom: float, d0: float, n: int, theta_tot: float = np.pi
) -> list[tuple[float, float, float]]:
    """End-row goals of §3.2.3: G_i on the circle centred (x, y + d0), r = d0, yaw θ_i."""
    a, b = x_odom, y_odom + d0
    x_rel, y_rel = x_odom - a, y_odom - b
    out = []
    for i in range(1, n + 1):
        theta = i * theta_tot / n
        gx = x_rel * np.cos(theta) - y_rel * np.sin(theta) + a
        gy = x_rel * np.sin(theta) + y_rel * np.cos(theta) + b
        out.append((float(gx), float(gy), float(theta)))
    return out


def test_u_turn_through_circle_goals_enters_the_next_row() -> None:
    cfg = WorldConfig(start=StartConfig(distance_into_row_m=19.9))
    rig = make_rig(cfg)
    wall_cloud_publisher(rig)
    row1, row2 = rig.world.row(1), rig.world.row(2)
    start = rig.sim.ground_truth
    d0 = float(np.abs(row1.width_m) / 2.0)  # distance to the left wall (robot centred)
    goals = circle_goals(start.x_m, start.y_m, d0, n=6)
    # position agnostic appends goals that take the robot fully into the next row (§3.4.3)
    last_x, last_y, last_yaw = goals[-1]
    goals.append((last_x - 2.0, last_y, last_yaw))
    handle = rig.nav.navigate_through_poses([pose(*g) for g in goals])
    assert rig.run(handle, timeout_s=90.0)
    assert handle.status is GoalStatus.SUCCEEDED, handle.result
    assert rig.sim.collisions == []
    end = rig.sim.ground_truth
    assert abs(float(row2.offset_from_centerline(np.array([[end.x_m, end.y_m]]))[0])) < 0.3
    assert end.x_m < row2.end_xy[0] - 1.5  # inside row 2
    assert abs(np.cos(end.yaw_rad) + 1.0) < 0.1  # heading back along the rows


#: The RoundRobin children of the default NavBT, in order (what each logs when it runs).
ROUND_ROBIN = ("Clearing", "Spin", "Wait", "BackUp", "DriveOnHeading")


def recovery_sequence(events: list[NavEvent]) -> list[str]:
    """The RoundRobin children that ran, in order, from the navigator's event log."""
    out: list[str] = []
    for e in events:
        if e.kind == "clear" and e.name == "ClearLocalCostmap-Subtree":
            out.append("Clearing")
        elif e.kind == "behavior":
            out.append(e.name)
    return out


def blocked_row(radius_m: float = 1.1) -> tuple[WorldConfig, WorldConfig]:
    """The thesis world with row 1 blocked at 8 m, and the same world unblocked."""
    free = WorldConfig()
    row = World.from_config(free).row(1)
    c = row.start_xy + (row.end_xy - row.start_xy) * 0.4
    obstacle = ObstacleConfig(x_m=float(c[0]), y_m=float(c[1]), radius_m=radius_m)
    return WorldConfig(obstacles=(obstacle,)), free


def test_blocked_row_runs_recoveries_in_round_robin_order_then_aborts() -> None:
    blocked, _ = blocked_row()
    rig = make_rig(blocked)
    wall_cloud_publisher(rig)
    row = rig.world.row(1)
    goal = row.start_xy + (row.end_xy - row.start_xy) * 0.75
    handle = rig.nav.navigate_through_poses([pose(float(goal[0]), float(goal[1]), 0.0)])
    assert rig.run(handle, timeout_s=120.0)
    assert handle.status is GoalStatus.ABORTED
    assert handle.result is not None
    assert handle.result.error_code in (
        ControllerErrorCode.NO_VALID_CONTROL,
        PlannerErrorCode.NO_VALID_PATH,
    )
    assert rig.sim.collisions == []
    ran = recovery_sequence(rig.nav.core.events)
    assert ran[:4] == ["Clearing", "Spin", "Wait", "BackUp"]
    # each recovery is the round robin's next child; only IsStuck may skip DriveOnHeading
    for prev, nxt in itertools.pairwise(ran):
        step = (ROUND_ROBIN.index(nxt) - ROUND_ROBIN.index(prev)) % len(ROUND_ROBIN)
        assert step == 1 or (prev == "BackUp" and nxt == "Clearing"), ran
    behaviors = [name for name in ran if name != "Clearing"]
    # Nav2 Humble counts every costmap clear and every behavior but Wait as a recovery
    clears = sum(1 for e in rig.nav.core.events if e.kind == "clear")
    counted = clears + sum(1 for name in behaviors if name != "Wait")
    assert handle.feedback.number_of_recoveries == counted
    # six retries of the NavigateRecovery node: six successful recoveries, then abort
    succeeded = len(ran) - sum(
        1 for e in rig.nav.core.events if e.kind == "error" and e.name in ROUND_ROBIN
    )
    assert succeeded == 6
    x_obstacle = blocked.obstacles[0].x_m - blocked.obstacles[0].radius_m
    assert rig.path()[:, 1].max() < x_obstacle  # never got past the obstacle


def test_blocked_row_unblocked_in_time_succeeds() -> None:
    blocked, free = blocked_row()
    rig = make_rig(blocked)
    wall_cloud_publisher(rig)
    row = rig.world.row(1)
    goal = row.start_xy + (row.end_xy - row.start_xy) * 0.75
    handle = rig.nav.navigate_through_poses([pose(float(goal[0]), float(goal[1]), 0.0)])
    assert rig.executor.spin_until(
        lambda: any(e.kind == "behavior" for e in rig.nav.core.events), timeout_s=60.0
    )
    rig.replace_world(free)  # the obstacle is taken away during the recoveries
    assert rig.run(handle, timeout_s=90.0)
    assert handle.status is GoalStatus.SUCCEEDED, handle.result
    assert rig.sim.collisions == []
    assert handle.feedback.number_of_recoveries >= 1
    end = rig.sim.ground_truth
    assert np.hypot(end.x_m - goal[0], end.y_m - goal[1]) < 0.25


def test_new_goals_preempt_the_old_ones() -> None:
    rig = make_rig(OPEN_GROUND)
    start = rig.sim.ground_truth
    x0, y0 = start.x_m, start.y_m
    first = rig.nav.navigate_through_poses([pose(x0 + 10.0, y0, 0.0)])
    rig.executor.run_for(4.0)
    assert first.status is GoalStatus.ACTIVE
    second = rig.nav.navigate_through_poses(
        [pose(x0 + 2.0, y0 + 3.0, 1.57), pose(x0 + 1.0, y0 + 5.0, 3.14)]
    )
    assert first.status is GoalStatus.CANCELED
    assert first.result is not None
    assert first.result.error_msg == "preempted"
    rig.executor.run_for(0.1)  # the new goals are planned at once, not after 3 s
    plan = rig.bus.latest("/plan", Path)
    assert plan is not None
    assert np.allclose(plan.poses[-1, :2], [x0 + 1.0, y0 + 5.0])
    assert rig.run(second, timeout_s=60.0)
    assert second.status is GoalStatus.SUCCEEDED, second.result
    end = rig.sim.ground_truth
    assert np.hypot(end.x_m - (x0 + 1.0), end.y_m - (y0 + 5.0)) < 0.25
    assert rig.path()[:, 1].max() < x0 + 5.0  # turned back long before the old goal
    assert rig.sim.collisions == []


def test_cancel_stops_the_robot() -> None:
    rig = make_rig(OPEN_GROUND)
    start = rig.sim.ground_truth
    handle = rig.nav.navigate_through_poses([pose(start.x_m + 10.0, start.y_m, 0.0)])
    rig.executor.run_for(3.0)
    handle.cancel()
    assert handle.status is GoalStatus.CANCELED
    rig.executor.run_for(1.0)
    assert abs(rig.sim.true_twist.linear_x_mps) < 1e-3  # first-order wheel lag decays
    assert rig.bus.latest("/cmd_vel", Twist) == Twist()
