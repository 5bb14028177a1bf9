"""The NavBT leaves tick by tick, on a NavigationCore without a simulator."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vinenav.bt import BtContext, BtTree, Status, default_registry, load_tree
from vinenav.core.bus import Bus
from vinenav.core.clock import Clock
from vinenav.core.geometry import Pose2D
from vinenav.core.messages import Header, PoseStamped, String
from vinenav.core.tf import TfBuffer
from vinenav.navigation import DEFAULT_NAV_TREE, NavigatorConfig, PlannerErrorCode, register_nodes
from vinenav.navigation.costmap import LETHAL_OBSTACLE
from vinenav.navigation.services import NavigationCore

S, F, R = Status.SUCCESS, Status.FAILURE, Status.RUNNING


class Bench:
    """Clock, TF (map → odom → base_link), bus and a core the leaves act on."""

    def __init__(self, robot: Pose2D | None = None) -> None:
        self.clock, self.bus, self.tf = Clock(), Bus(), TfBuffer()
        self.tf.set_transform("map", "odom", Pose2D(), 0.0, static=True)
        self.move(robot or Pose2D())
        self.core = NavigationCore(
            self.bus, self.tf, self.clock, NavigatorConfig(), global_frame="map"
        )
        self.core.local_costmap.update_origin(0.0, 0.0)  # the rolling window around the robot
        self._updated_s: dict[str, float] = {}

    def move(self, robot: Pose2D) -> None:
        self.tf.set_transform("odom", "base_link", robot, self.clock.now_s)

    def advance(self, dt_s: float) -> None:
        """Let ``dt_s`` pass with the robot where it is; localization keeps TF fresh."""
        self.clock.advance(dt_s)
        self.move(self.tf.lookup("odom", "base_link"))

    def update_maps(self) -> None:
        """Each costmap's update at its ``update_frequency_hz`` (Nav2's map update loop)."""
        for layered in (self.core.local_costmap, self.core.global_costmap):
            period_s = 1.0 / layered.config.update_frequency_hz
            last_s = self._updated_s.get(layered.frame, -math.inf)
            if self.clock.now_s - last_s >= period_s - 1e-9:
                self._updated_s[layered.frame] = self.clock.now_s
                layered.update_costs()

    def tree(self, body: str) -> BtTree:
        registry = default_registry()
        register_nodes(registry)
        xml = f'<root BTCPP_format="4"><BehaviorTree ID="T">{body}</BehaviorTree></root>'
        tree = load_tree(xml, registry)
        tree.setup(BtContext.of(self.clock, self.core, blackboard=tree.blackboard))
        return tree


def goals(*xy: tuple[float, float]) -> list[PoseStamped]:
    return [PoseStamped(Header(0.0, "map"), Pose2D(x, y, 0.0)) for x, y in xy]


def test_default_tree_loads_with_every_nav2_leaf() -> None:
    bench = Bench()
    registry = default_registry()
    register_nodes(registry)
    tree = load_tree(DEFAULT_NAV_TREE, registry)
    ids = {type(n).node_id() for n in tree.nodes}
    assert {
        "RecoveryNode",
        "PipelineSequence",
        "RateController",
        "ReactiveFallback",
        "RoundRobin",
        "ControllerSelector",
        "PlannerSelector",
        "RemovePassedGoals",
        "ComputePathThroughPoses",
        "FollowPath",
        "ClearEntireCostmap",
        "GoalUpdated",
        "Spin",
        "Wait",
        "BackUp",
        "IsStuck",
        "DriveOnHeading",
    } <= ids
    assert bench.core.global_frame == "map"


def test_remove_passed_goals_keeps_the_last_one() -> None:
    bench = Bench(Pose2D(0.5, 0.0))
    tree = bench.tree(
        '<RemovePassedGoals input_goals="{goals}" output_goals="{goals}" radius="0.7"/>'
    )
    tree.blackboard.set("goals", goals((0.8, 0.0), (1.0, 0.2), (3.0, 0.0)))
    assert tree.tick() is S
    assert [g.pose.x_m for g in tree.blackboard.get("goals")] == [3.0]
    bench.move(Pose2D(3.0, 0.1))
    assert tree.tick() is S
    assert [g.pose.x_m for g in tree.blackboard.get("goals")] == [3.0]


def test_goal_updated_per_tick() -> None:
    bench = Bench()
    tree = bench.tree("<GoalUpdated/>")
    tree.blackboard.set("goals", goals((1.0, 0.0)))
    # tick  goals            status
    # 1.    [(1,0)]          F  (first look)
    # 2.    [(1,0)] (copy)   F  (same values)
    # 3.    [(2,0)]          S
    # 4.    [(2,0)]          F
    assert tree.tick() is F
    tree.blackboard.set("goals", goals((1.0, 0.0)))
    assert tree.tick() is F
    tree.blackboard.set("goals", goals((2.0, 0.0)))
    assert tree.tick() is S
    assert tree.tick() is F


def test_wait_runs_on_the_sim_clock() -> None:
    bench = Bench()
    tree = bench.tree('<Wait wait_duration="0.25"/>')
    # t (s)  status
    # 0.0    R
    # 0.1    R
    # 0.2    R
    # 0.3    S
    statuses = []
    for _ in range(4):
        statuses.append(tree.tick())
        bench.advance(0.1)
    assert statuses == [R, R, R, S]
    assert bench.core.number_of_recoveries == 0  # Humble: Wait is no recovery


def test_clear_entire_costmap_clears_only_the_named_map() -> None:
    bench = Bench()
    bench.core.local_costmap.costmap.costs[10, 10] = LETHAL_OBSTACLE
    bench.core.global_costmap.costmap.costs[10, 10] = LETHAL_OBSTACLE
    tree = bench.tree(
        '<ClearEntireCostmap service_name="local_costmap/clear_entirely_local_costmap"/>'
    )
    assert tree.tick() is S
    assert not bench.core.local_costmap.costmap.costs.any()
    assert bench.core.global_costmap.costmap.costs[10, 10] == LETHAL_OBSTACLE


def test_compute_path_through_poses_success_then_goal_occupied() -> None:
    bench = Bench()
    tree = bench.tree(
        '<ComputePathThroughPoses goals="{goals}" path="{path}" error_code_id="{code}"/>'
    )
    tree.blackboard.set("goals", goals((2.0, 0.0), (2.0, 2.0)))
    assert tree.tick() is S
    path = tree.blackboard.get("path")
    assert path.header.frame_id == "map"
    assert np.allclose(path.poses[-1, :2], [2.0, 2.0])
    assert bench.bus.latest("/plan", type(path)) is path
    gc = bench.core.global_costmap.costmap
    ix, iy, _ = gc.world_to_map(np.array([[2.0, 2.0]]))
    gc.costs[iy[0], ix[0]] = LETHAL_OBSTACLE
    assert tree.tick() is F
    assert tree.blackboard.get("code") == PlannerErrorCode.GOAL_OCCUPIED
    assert bench.core.last_error[0] == PlannerErrorCode.GOAL_OCCUPIED


@pytest.mark.parametrize(("published", "expected"), [(None, "GridBased"), ("Other", "Other")])
def test_planner_selector(published: str | None, expected: str) -> None:
    bench = Bench()
    if published is not None:
        bench.bus.publish("/planner_selector", String(published))
    tree = bench.tree('<PlannerSelector selected_planner="{p}" default_planner="GridBased"/>')
    assert tree.tick() is S
    assert tree.blackboard.get("p") == expected


def test_is_stuck_after_the_progress_window() -> None:
    bench = Bench()
    tree = bench.tree("<IsStuck/>")
    # t (s)   moved     status
    # 0..9    0.1 m     F  (window not full yet)
    # 10      0.1 m     S  (less than 0.5 m in 10 s)
    # 11      +0.6 m    F
    for k in range(10):
        bench.move(Pose2D(0.01 * k, 0.0))
        bench.core.observe_pose(bench.clock.now_s)
        assert tree.tick() is F
        bench.advance(1.0)
    bench.core.observe_pose(bench.clock.now_s)
    assert tree.tick() is S
    bench.advance(1.0)
    bench.move(Pose2D(0.7, 0.0))
    bench.core.observe_pose(bench.clock.now_s)
    assert tree.tick() is F


def test_default_navbt_recovers_six_times_then_fails() -> None:
    """A goal outside the global costmap: planning can never succeed.

    Per recovery round (robot standing still, no simulator; the costmaps updated at
    their rates; "plan …" after a global clearing waits for that map's next update)::

        t (s)   root  what runs
        0.00    R     plan F, ClearGlobal-Context, plan … F → Clearing S (retry 1),
                      plan … F → Spin R
        10.0x   R     Spin F (timeout) → Wait R          (same tick)
        15.0x   R     Wait S (retry 2) → plan F → BackUp R
        25.1x   R     BackUp F → IsStuck F → Clearing S (retry 3) → plan F → Spin R
        ...                 (Spin, Wait, BackUp, Clearing, Spin, Wait: retry 6)
        65.xx   F     plan F, no retries left (+ the waits for the map)
    """
    bench = Bench()
    registry = default_registry()
    register_nodes(registry)
    tree = load_tree(DEFAULT_NAV_TREE, registry)
    tree.setup(BtContext.of(bench.clock, bench.core, blackboard=tree.blackboard))
    tree.blackboard.set("goals", goals((500.0, 0.0)))
    statuses = []
    for _ in range(2000):
        statuses.append(tree.tick())
        if statuses[-1] is not R:
            break
        bench.advance(0.05)
        bench.update_maps()
    assert statuses[-1] is F
    assert set(statuses[:-1]) == {R}
    ran = [
        "Clearing" if e.name == "ClearLocalCostmap-Subtree" else e.name
        for e in bench.core.events
        if e.kind == "behavior" or e.name == "ClearLocalCostmap-Subtree"
    ]
    assert ran == ["Clearing", "Spin", "Wait", "BackUp"] * 2 + ["Clearing", "Spin", "Wait"]
    assert bench.core.last_error[0] == PlannerErrorCode.GOAL_OUTSIDE_MAP
    # Nav2 Humble counts every costmap clear (7 context + 3 x 2 subtree), Spin (3)
    # and BackUp (2) as a recovery, not Wait.
    assert bench.core.number_of_recoveries == 7 + 3 * 2 + 3 + 2
    # After each of the 10 global clearings the planner waits for that map's next
    # update (1 Hz) before it plans again (planner_server waitForCostmap).
    events = bench.core.events
    waits = []
    for i, e in enumerate(events):
        if e.kind == "clear" and e.name.startswith("ClearGlobalCostmap"):
            plan = next(p for p in events[i:] if p.name == "ComputePathThroughPoses")
            waits.append(plan.t_s - e.t_s)
    assert len(waits) == 7 + 3
    assert all(0.0 < w <= 1.0 + 1e-9 for w in waits)
    t_end = bench.clock.now_s
    assert t_end == pytest.approx(3 * 10.0 + 3 * 5.0 + 2 * 10.0 + sum(waits), abs=0.5)
