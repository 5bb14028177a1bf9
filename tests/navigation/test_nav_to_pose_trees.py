"""Nav2 Humble's NavigateToPose trees, unchanged, drive the thesis world (issue acceptance).

Every ``navigate_to_pose*`` default tree drives from the row 1 start to a goal in the
far headland and, with an obstacle in the way, to a goal behind it, with no
collision. One run per tree and goal, shared by the checks (module fixture).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from tests.navigation.harness import make_rig, pose
from tests.navigation.test_navigate_sim import OPEN_GROUND
from vinenav.bt import BtContext, Status, load_tree
from vinenav.core.geometry import Pose2D
from vinenav.mission.goto import GotoOutcome, GotoResult, goto_goal, goto_metrics, run_goto
from vinenav.mission.nodes import mission_registry, resolve_tree
from vinenav.navigation import GoalStatus
from vinenav.navigation.errors import NavigatorRequestError
from vinenav.world.config import ObstacleConfig, WorldConfig
from vinenav.world.model import World

TO_POSE_TREES = (
    "navigate_to_pose_w_replanning_and_recovery",
    "navigate_to_pose_w_replanning_goal_patience_and_recovery",
    "nav_to_pose_with_consistent_replanning_and_if_path_becomes_invalid",
)
#: In the far headland (rows end at x = 20 m), between rows 1 and 2.
HEADLAND_GOAL = (23.0, 1.4)
#: An obstacle where row 1 leaves into the headland, and the goal right behind it.
OBSTACLE = ObstacleConfig(x_m=22.0, y_m=0.0, radius_m=0.5)
BEHIND_GOAL = (24.0, 0.0)


@pytest.fixture(scope="module")
def runs() -> dict[tuple[str, str], GotoResult]:
    out: dict[tuple[str, str], GotoResult] = {}
    for case, config, xy in (
        ("headland", WorldConfig(), HEADLAND_GOAL),
        ("behind_obstacle", WorldConfig(obstacles=(OBSTACLE,)), BEHIND_GOAL),
    ):
        world = World.from_config(config)
        goal = goto_goal(world, *xy, 0.0)
        for name in TO_POSE_TREES:
            out[(name, case)] = run_goto(world, goal, tree=str(resolve_tree(name)))
    return out


@pytest.mark.parametrize("case", ["headland", "behind_obstacle"])
@pytest.mark.parametrize("name", TO_POSE_TREES)
def test_nav2_to_pose_tree_reaches_the_goal_without_collision(
    runs: dict[tuple[str, str], GotoResult], name: str, case: str
) -> None:
    result = runs[(name, case)]
    metrics = goto_metrics(result)
    assert result.outcome is GotoOutcome.SUCCEEDED, metrics
    assert metrics["collisions"] == 0
    goal = result.goal
    end = result.record.true_pose[-1]
    # Nav2's goal checker: 0.25 m and 0.25 rad (SimpleGoalChecker defaults)
    assert math.hypot(end[0] - goal.x_m, end[1] - goal.y_m) <= 0.25 + 0.02
    assert abs(math.remainder(end[2] - goal.yaw_rad, math.tau)) <= 0.25 + 0.02
    xy = result.record.true_pose[:, :2]
    straight = math.hypot(goal.x_m - xy[0, 0], goal.y_m - xy[0, 1])
    assert straight <= metrics["path_length_m"] < 1.3 * straight
    if case == "behind_obstacle":
        # the footprint's half-width is 0.2159 m: the centre kept clear of the obstacle
        gap = np.hypot(xy[:, 0] - OBSTACLE.x_m, xy[:, 1] - OBSTACLE.y_m) - OBSTACLE.radius_m
        assert gap.min() > 0.2159


def test_navigate_to_pose_feedback_and_preemption() -> None:
    rig = make_rig(OPEN_GROUND)
    start = rig.sim.ground_truth
    handle = rig.nav.navigate_to_pose(pose(start.x_m + 3.0, start.y_m, 0.0))
    rig.executor.run_for(2.0)
    fb = handle.to_pose_feedback
    assert fb.current_pose is not None
    assert fb.current_pose.pose.distance_to(rig.sim.ground_truth) < 0.05
    assert 0.5 < fb.distance_remaining_m < 3.0
    assert fb.navigation_time_s == pytest.approx(2.0, abs=0.1)
    with pytest.raises(NavigatorRequestError, match="navigate_to_pose is processing"):
        rig.nav.navigate_through_poses([pose(start.x_m, start.y_m + 2.0)])
    second = rig.nav.navigate_to_pose(pose(start.x_m + 1.0, start.y_m + 1.0, math.pi / 2))
    assert handle.status is GoalStatus.CANCELED
    assert rig.run(second, timeout_s=30.0)
    assert second.status is GoalStatus.SUCCEEDED
    assert rig.nav.tree is not None
    assert rig.nav.tree.blackboard.get("goal").pose == Pose2D(
        start.x_m + 1.0, start.y_m + 1.0, math.pi / 2
    )


def test_navigate_to_pose_as_a_bt_action_of_a_mission_tree() -> None:
    """Nav2's ``NavigateToPose`` BT node: RUNNING while the navigator drives, then SUCCESS;
    a halt cancels the goal."""
    rig = make_rig(OPEN_GROUND)
    start = rig.sim.ground_truth
    tree = load_tree(
        "<root><BehaviorTree ID='M'><NavigateToPose goal='{g}'/></BehaviorTree></root>",
        mission_registry(),
    )
    tree.blackboard.set("g", pose(start.x_m + 2.0, start.y_m, 0.0))
    tree.setup(BtContext.of(rig.clock, rig.nav, blackboard=tree.blackboard))
    statuses: list[Status] = []
    rig.executor.add_task(
        "test.main_bt", 10.0, lambda _t: statuses.append(tree.tick()), priority=50
    )
    rig.executor.spin_until(
        lambda: bool(statuses) and statuses[-1] is not Status.RUNNING, timeout_s=30.0
    )
    assert statuses[-1] is Status.SUCCESS
    assert set(statuses[:-1]) == {Status.RUNNING}
    assert rig.sim.ground_truth.distance_to(Pose2D(start.x_m + 2.0, start.y_m, 0.0)) < 0.3
    tree.blackboard.set("g", pose(start.x_m + 6.0, start.y_m, 0.0))
    rig.executor.run_for(1.0)
    handle = rig.nav.active_goal
    assert handle is not None
    tree.halt()
    assert handle.status is GoalStatus.CANCELED


def test_navigate_through_poses_as_a_bt_action() -> None:
    """Nav2's ``NavigateThroughPoses`` BT node drives through its ``goals``; a request
    the navigator refuses (no poses) is FAILURE."""
    rig = make_rig(OPEN_GROUND)
    start = rig.sim.ground_truth
    tree = load_tree(
        "<root><BehaviorTree ID='M'><NavigateThroughPoses goals='{gs}'/></BehaviorTree></root>",
        mission_registry(),
    )
    goals = [pose(start.x_m + 1.5, start.y_m + 0.5), pose(start.x_m + 3.0, start.y_m)]
    tree.blackboard.set("gs", goals)
    tree.setup(BtContext.of(rig.clock, rig.nav, blackboard=tree.blackboard))
    statuses: list[Status] = []
    rig.executor.add_task(
        "test.main_bt", 10.0, lambda _t: statuses.append(tree.tick()), priority=50
    )
    rig.executor.spin_until(
        lambda: bool(statuses) and statuses[-1] is not Status.RUNNING, timeout_s=40.0
    )
    assert statuses[-1] is Status.SUCCESS
    traj = rig.path()
    assert np.hypot(traj[:, 1] - goals[0].pose.x_m, traj[:, 2] - goals[0].pose.y_m).min() < 0.4
    tree.blackboard.set("gs", [])
    assert tree.tick() is Status.FAILURE
