"""After a whole clearing of the local costmap the controller waits for the next map
update, which marks the newest scan and wall cloud again (Nav2 Humble:
``ObstacleLayer::reset`` makes the map not current and keeps its buffers;
controller_server waits for ``isCurrent``)."""

from __future__ import annotations

import math

import numpy as np

from vinenav.core.bus import Bus
from vinenav.core.clock import Clock
from vinenav.core.geometry import Pose2D
from vinenav.core.messages import Header, LaserScan, PointCloud2, PoseStamped, Twist
from vinenav.core.tf import TfBuffer
from vinenav.navigation import Navigator, NavigatorConfig

N_BEAMS = 271
FOLLOW = (
    '<root BTCPP_format="4"><BehaviorTree ID="T"><Sequence>'
    '<ComputePathThroughPoses goals="{goals}" path="{path}"/>'
    '<FollowPath path="{path}"/></Sequence></BehaviorTree></root>'
)


def _scan(stamp_s: float) -> LaserScan:
    """A post 0.8 m to the robot's left, nothing else in range."""
    ranges = np.full(N_BEAMS, np.inf)
    ranges[N_BEAMS // 2 + 45] = 0.8  # +90° of a 270° scan in 1° steps
    return LaserScan(
        Header(stamp_s, "base_link"),
        -math.radians(135),
        math.radians(135),
        math.radians(1),
        0.0,
        0.1,
        0.02,
        30.0,
        ranges,
    )


def test_after_a_whole_clearing_the_robot_waits_for_the_next_map_update() -> None:
    clock, bus, tf = Clock(), Bus(), TfBuffer()
    tf.set_transform("map", "odom", Pose2D(), 0.0, static=True)
    tf.set_transform("odom", "base_link", Pose2D(), 0.0)
    nav = Navigator(bus, tf, clock, NavigatorConfig())
    local = nav.core.local_costmap
    bus.publish(nav.config.local_costmap.obstacle_layer.topic, _scan(0.0))
    wall = np.column_stack([np.linspace(-1.0, 2.0, 31), np.full(31, -0.8), np.zeros(31)])
    bus.publish(
        nav.config.local_costmap.point_cloud_layer.topic, PointCloud2(Header(0.0, "odom"), wall)
    )
    nav.update_costmaps(0.0)
    marked = local.lethal.copy()
    assert marked.sum() == 1 + 31  # the post, from the one scan, and the wall's points

    commands: list[Twist] = []
    bus.subscribe("/cmd_vel", commands.append)
    nav.navigate_through_poses([PoseStamped(Header(0.0, "map"), Pose2D(3.0, 0.0))], FOLLOW)
    nav.spin_once(0.0)
    assert commands[-1].linear_x_mps > 0.0  # a free lane: the robot drives

    local.clear_entirely()  # the NavBT's ClearEntireCostmap(local)
    assert not local.lethal.any()
    assert not local.is_current(0.0)
    commands.clear()
    clock.advance(0.05)
    tf.set_transform("odom", "base_link", Pose2D(), clock.now_s)
    nav.spin_once(clock.now_s)  # before the next map update: no command but a stop
    assert commands
    assert all(c.linear_x_mps == 0.0 for c in commands)
    assert nav.active_goal is not None  # the goal stays active, waiting

    clock.advance(0.05)
    tf.set_transform("odom", "base_link", Pose2D(), clock.now_s)
    nav.update_costmaps(clock.now_s)  # nothing new came: the newest scan and cloud again
    np.testing.assert_array_equal(local.lethal, marked)
    assert local.is_current(clock.now_s)
    commands.clear()
    nav.spin_once(clock.now_s)
    assert commands[-1].linear_x_mps > 0.0


def test_a_cleared_global_costmap_marks_its_newest_wall_cloud_at_its_next_update() -> None:
    from vinenav.navigation.config import CostmapConfig
    from vinenav.navigation.layered_costmap import LayeredCostmap

    cfg = CostmapConfig(global_frame="map", rolling_window=False, width_m=8, height_m=8)
    layered = LayeredCostmap(cfg)
    wall = np.column_stack([np.linspace(1.0, 7.0, 61), np.full(61, 4.0)])
    layered.update_cloud(wall)
    layered.update_costs()
    marked, costs = layered.lethal.copy(), layered.costmap.costs.copy()
    assert marked.sum() == 61

    layered.clear_entirely()  # ClearEntireCostmap(global)
    assert not layered.is_current(0.0)
    assert not layered.costmap.costs.any()
    layered.update_costs()  # the map's next update, no new cloud
    assert layered.is_current(0.0)
    np.testing.assert_array_equal(layered.lethal, marked)
    np.testing.assert_array_equal(layered.costmap.costs, costs)
