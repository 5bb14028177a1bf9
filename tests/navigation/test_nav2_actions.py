"""Nav2 Humble action and service leaves, tick by tick, after Nav2's own tests
(nav2_behavior_tree/test/plugins/action/*, condition/test_is_path_valid.cpp), with the
servers they talk to being vinenav's own (NavigationCore) instead of Nav2's mocks.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from pathlib import Path as FsPath

import numpy as np
import pytest

from tests.bt.helpers import F, R, S
from tests.navigation.nav2_bench import Nav2Bench, path_of, stamped, tick
from vinenav.bt import load_tree
from vinenav.bt.ports import PortDirection
from vinenav.core.geometry import Pose2D
from vinenav.core.messages import Bool, Header, LaserScan, String, Twist
from vinenav.mission.nodes import mission_registry, packaged_trees
from vinenav.navigation.costmap import LETHAL_OBSTACLE
from vinenav.navigation.errors import BehaviorErrorCode, SmootherErrorCode

NAV2_NODES = FsPath(__file__).parent / "data" / "nav2_tree_nodes_humble.xml"
NAV2_TREES = (
    "follow_point",
    "nav_to_pose_with_consistent_replanning_and_if_path_becomes_invalid",
    "navigate_through_poses_w_replanning_and_recovery",
    "navigate_to_pose_w_replanning_and_recovery",
    "navigate_to_pose_w_replanning_goal_patience_and_recovery",
    "navigate_w_recovery_and_replanning_only_if_path_becomes_invalid",
    "navigate_w_replanning_distance",
    "navigate_w_replanning_only_if_goal_is_updated",
    "navigate_w_replanning_only_if_path_becomes_invalid",
    "navigate_w_replanning_speed",
    "navigate_w_replanning_time",
    "odometry_calibration",
)


def test_every_node_of_nav2_tree_nodes_xml_is_registered_with_its_ports() -> None:
    registry = mission_registry()
    model = ET.parse(NAV2_NODES).getroot().find("TreeNodesModel")
    assert model is not None
    nodes = list(model)
    assert len(nodes) == 51
    for element in nodes:
        cls = registry.get(element.attrib["ID"])
        assert cls is not None, element.attrib["ID"]
        assert cls.KIND.value == element.tag, element.attrib["ID"]
        ports = cls.port_map()
        for port in element:
            declared = ports.get(port.attrib["name"])
            assert declared is not None, (element.attrib["ID"], port.attrib["name"])
            is_output = port.tag == "output_port"
            assert (declared.direction is PortDirection.OUTPUT) == is_output
    models = ET.fromstring(registry.models_xml()).find("TreeNodesModel")
    assert models is not None
    listed = {e.attrib["ID"] for e in models}
    assert {e.attrib["ID"] for e in nodes} <= listed


@pytest.mark.parametrize("name", NAV2_TREES)
def test_nav2_default_trees_ship_and_load_unchanged(name: str) -> None:
    path = packaged_trees()[name]
    text = path.read_text(encoding="utf-8")
    assert "BTCPP_format" not in text  # Nav2 Humble's v3 files, as they are
    tree = load_tree(path, mission_registry())
    assert tree.name == "MainTree"
    expected = ["SequenceStar"] if "goal_patience" in name else []
    assert [n.split(": ")[1].split()[0] for n in tree.notes] == expected


def test_sequence_star_loads_as_sequence_with_memory() -> None:
    tree = load_tree(
        "<root><BehaviorTree ID='T'><SequenceStar><AlwaysSuccess/></SequenceStar>"
        "</BehaviorTree></root>",
        mission_registry(),
    )
    assert type(tree.root).__name__ == "SequenceWithMemory"
    assert tree.notes == (
        "<string>:1: SequenceStar is deprecated (BT.CPP 3); loaded as SequenceWithMemory",
    )


def test_compute_path_to_pose_plans_to_the_goal() -> None:
    bench = Nav2Bench()
    tree = bench.tree("<ComputePathToPose goal='{goal}' path='{path}'/>", goal=stamped(3.0, 1.0))
    assert tick(tree) is S
    path = tree.blackboard.get("path")
    assert np.allclose(path.poses[0, :2], [0.0, 0.0])
    assert np.allclose(path.poses[-1, :2], [3.0, 1.0])
    wrong = bench.tree(
        "<ComputePathToPose goal='{goal}' path='{path}' planner_id='RRT'/>", goal=stamped(3.0, 1.0)
    )
    assert tick(wrong) is F


def _block(bench: Nav2Bench, x_m: float, y_m: float) -> None:
    cm = bench.core.global_costmap.costmap
    ix = int((x_m - cm.origin_x_m) / cm.resolution_m)
    iy = int((y_m - cm.origin_y_m) / cm.resolution_m)
    cm.costs[iy - 2 : iy + 3, ix - 2 : ix + 3] = LETHAL_OBSTACLE


def test_is_path_valid_until_an_obstacle_lands_ahead_not_behind() -> None:
    bench = Nav2Bench(Pose2D(2.0, 0.0, 0.0))
    straight = path_of(*((0.25 * i, 0.0, 0.0) for i in range(17)))
    tree = bench.tree("<IsPathValid path='{path}'/>", path=straight)
    assert tick(tree) is S
    _block(bench, 0.5, 0.0)  # behind the robot: passed already
    assert tick(tree) is S
    _block(bench, 3.0, 0.0)
    assert tick(tree) is F
    empty = bench.tree("<IsPathValid path='{path}'/>", path=path_of())
    assert tick(empty) is F


def test_smooth_path_keeps_the_ends_and_shortens_a_zigzag() -> None:
    bench = Nav2Bench()
    zigzag = path_of(*((0.2 * i, 0.1 * (i % 2), 0.0) for i in range(11)))
    tree = bench.tree(
        "<SmoothPath unsmoothed_path='{raw}' smoothed_path='{smooth}' "
        "was_completed='{done}' smoothing_duration='{dt}' error_code_id='{code}'/>",
        raw=zigzag,
    )
    assert tick(tree) is S
    smooth = tree.blackboard.get("smooth").poses
    assert np.allclose(smooth[[0, -1], :2], zigzag.poses[[0, -1], :2])
    length = lambda p: float(np.hypot(*np.diff(p[:, :2], axis=0).T).sum())  # noqa: E731
    assert length(smooth) < length(zigzag.poses)
    assert tree.blackboard.get("done") is True
    assert tree.blackboard.get("dt") == 0.0
    _block(bench, 1.0, 0.05)
    checked = bench.tree(
        "<SmoothPath unsmoothed_path='{raw}' check_for_collisions='true' error_code_id='{code}'/>",
        raw=zigzag,
    )
    assert tick(checked) is F
    assert checked.blackboard.get("code") == SmootherErrorCode.SMOOTHED_PATH_IN_COLLISION


def test_truncate_path() -> None:
    """test_truncate_path_action.cpp: 4 poses, distance 1 -> 2 poses, yaw 0.463."""
    bench = Nav2Bench()
    path = path_of((0.0, 0.0, 0.0), (0.5, 0.0, 0.0), (0.9, 0.0, 0.0), (1.5, 0.5, 0.0))
    tree = bench.tree(
        "<TruncatePath distance='1.0' input_path='{path}' output_path='{out}'/>", path=path
    )
    assert tick(tree) is S
    out = tree.blackboard.get("out").poses
    assert len(out) == 2
    assert out[-1, 2] == pytest.approx(math.atan2(0.5, 1.0), abs=1e-3)  # 0.463


LOOP = (
    (-0.3, -1.2, -math.pi * 3 / 2),
    (-0.3, 0.0, -math.pi * 3 / 2),
    (-0.5, 1.0, -math.pi),
    (-1.5, 1.0, -math.pi / 2),
    (-1.5, 0.0, 0.0),
    (-0.5, 0.0, 0.0),
    (0.4, 0.0, 0.0),
    (1.5, 0.0, 0.0),
    (1.5, 1.0, math.pi / 2),
    (0.5, 1.0, math.pi),
    (0.3, 0.0, math.pi * 3 / 2),
    (0.3, -1.0, math.pi * 3 / 2),
)


@pytest.mark.parametrize(
    ("yaw", "first", "last", "count"),
    [
        (0.0, (-0.5, 0.0), (1.5, 0.0), 3),
        (math.pi / 2, (-0.3, 0.0), (-0.5, 1.0), 2),
        (-math.pi / 2, (0.3, 0.0), (0.3, -1.0), 2),
    ],
)
def test_truncate_path_local_on_nav2s_loop_path(
    yaw: float, first: tuple[float, float], last: tuple[float, float], count: int
) -> None:
    """test_truncate_path_local_action.cpp: the heading picks the right branch of a loop."""
    bench = Nav2Bench()
    tree = bench.tree(
        "<TruncatePathLocal distance_forward='2.0' distance_backward='1.0' "
        "angular_distance_weight='0.2' pose='{pose}' input_path='{path}' "
        "output_path='{out}'/>",
        path=path_of(*LOOP),
        pose=stamped(0.0, 0.0, yaw),
    )
    assert tick(tree) is S
    out = tree.blackboard.get("out").poses
    assert len(out) == count
    assert np.allclose(out[0, :2], first)
    assert np.allclose(out[-1, :2], last)


@pytest.mark.parametrize(
    ("published", "default", "expected", "status"),
    [(None, "DWB", "DWB", S), ("DWC", "DWB", "DWC", S), (None, "", None, F), ("RPP", "", "RPP", S)],
)
def test_selectors_default_topic_and_required_mode(
    published: str | None, default: str, expected: str | None, status: object
) -> None:
    """test_controller_selector_node.cpp (and the other four selectors alike)."""
    for what in ("controller", "planner", "smoother", "goal_checker", "progress_checker"):
        bench = Nav2Bench()
        name = "".join(part.title() for part in what.split("_")) + "Selector"
        if published is not None:
            bench.bus.publish(f"/{what}_selector_custom", String(published))
        tree = bench.tree(
            f"<{name} selected_{what}='{{out}}' default_{what}='{default}' "
            f"topic_name='{what}_selector_custom'/>"
        )
        assert tick(tree) is status, what
        assert tree.blackboard.get("out", None) == expected, what


def test_cancel_control_cancels_the_running_follow_path() -> None:
    """test_controller_cancel_node.cpp: the goal is canceled; FollowPath then SUCCEEDS."""
    bench = Nav2Bench()
    bench.core.local_costmap.update_costs()
    path = path_of(*((0.1 * i, 0.0, 0.0) for i in range(60)))
    follow = bench.tree("<FollowPath path='{path}'/>", path=path)
    cancel = bench.tree("<CancelControl name='ControlCancel'/>")
    assert tick(follow) is R
    assert bench.core.action_goals.active("follow_path")
    assert tick(cancel) is S
    assert bench.bus.latest("/cmd_vel", Twist) == Twist()
    assert tick(follow) is S  # Nav2 BtActionNode::on_cancelled
    assert not bench.core.action_goals.active("follow_path")
    assert tick(cancel) is S  # nothing to cancel: still SUCCESS
    wrong = bench.tree("<CancelControl server_name='/robot1/spin_server'/>")
    assert tick(wrong) is F


@pytest.mark.parametrize(
    ("action", "cancel"),
    [
        ("<Wait wait_duration='5'/>", "CancelWait"),
        ("<Spin spin_dist='1.57'/>", "CancelSpin"),
        ("<BackUp backup_dist='0.3' backup_speed='0.05'/>", "CancelBackUp"),
        ("<DriveOnHeading dist_to_travel='0.3' speed='0.05'/>", "CancelDriveOnHeading"),
        ("<AssistedTeleop/>", "CancelAssistedTeleop"),
    ],
)
def test_cancel_behaviors(action: str, cancel: str) -> None:
    """test_*_cancel_node.cpp: only the matching server's goal is canceled."""
    bench = Nav2Bench()
    bench.core.local_costmap.update_costs()
    running = bench.tree(action)
    other = "CancelWait" if cancel != "CancelWait" else "CancelSpin"
    assert tick(running) is R
    assert tick(bench.tree(f"<{other}/>")) is S
    assert tick(running) is R  # another server's cancel leaves it running
    assert tick(bench.tree(f"<{cancel}/>")) is S
    assert tick(running) is S


def test_assisted_teleop_scales_before_obstacles_and_ends_on_preempt() -> None:
    bench = Nav2Bench()
    cm = bench.core.local_costmap
    cm.update_costs()
    tree = bench.tree("<AssistedTeleop time_allowance='5' is_recovery='true'/>")
    bench.bus.publish("/cmd_vel_teleop", Twist(linear_x_mps=0.5))
    assert tick(tree) is R
    assert bench.bus.latest("/cmd_vel", Twist) == Twist(linear_x_mps=0.5)  # free ahead
    # a wall 0.6 m ahead: the footprint (front at 0.254 m) meets it after ~0.35 m = 0.7 s
    cells = np.arange(-10, 11)
    x = np.full(len(cells), 0.6)
    cm.costmap.costs[*cm.costmap.world_to_map(np.column_stack([x, cells * 0.05]))[:2][::-1]] = (
        LETHAL_OBSTACLE
    )
    assert tick(tree) is R
    scaled = bench.bus.latest("/cmd_vel", Twist)
    assert scaled is not None
    assert 0.0 < scaled.linear_x_mps < 0.5
    assert scaled.linear_x_mps == pytest.approx(0.5 * 0.7, abs=0.5 * 0.1 + 1e-9)
    bench.bus.publish("/preempt_teleop", Bool(True))
    assert tick(tree) is S
    timed = bench.tree("<AssistedTeleop time_allowance='1' is_recovery='true'/>")
    not_recovery = bench.tree("<AssistedTeleop time_allowance='1'/>")
    assert [tick(timed), tick(not_recovery)] == [R, R]
    bench.advance(1.5)
    assert [tick(timed), tick(not_recovery)] == [F, S]  # Nav2 on_aborted
    assert bench.core.events[-1].code == BehaviorErrorCode.TIMEOUT


def _mark(bench: Nav2Bench, points: list[tuple[float, float]]) -> None:
    """Mark obstacles on the local costmap with a 1° scan from the robot at (0, 0)."""
    angles = np.radians(np.arange(-180.0, 180.0, 1.0))
    ranges = np.full(len(angles), np.inf)
    for x, y in points:
        ranges[int(np.argmin(np.abs(angles - math.atan2(y, x))))] = math.hypot(x, y)
    scan = LaserScan(
        Header(0.0, "base_link"),
        -math.pi,
        angles[-1],
        math.radians(1.0),
        0.0,
        0.1,
        0.1,
        30.0,
        ranges,
    )
    bench.core.local_costmap.update_scan(scan, Pose2D())
    bench.core.local_costmap.update_costs()


@pytest.mark.parametrize(
    ("node", "near_kept", "far_kept"),
    [("ClearCostmapAroundRobot", False, True), ("ClearCostmapExceptRegion", True, False)],
)
def test_clear_costmap_regions(node: str, near_kept: bool, far_kept: bool) -> None:
    bench = Nav2Bench()
    _mark(bench, [(0.8, 0.0), (0.0, 2.4)])
    lethal = bench.core.local_costmap.lethal
    cm = bench.core.local_costmap.costmap

    def marked(x: float, y: float) -> bool:
        ix, iy, _ = cm.world_to_map(np.array([[x, y]]))
        return bool(lethal[iy[0], ix[0]])

    assert marked(0.8, 0.0)
    assert marked(0.0, 2.4)
    tree = bench.tree(f"<{node} service_name='local_costmap/x' reset_distance='3.0'/>")
    assert tick(tree) is S
    lethal = bench.core.local_costmap.lethal
    assert (marked(0.8, 0.0), marked(0.0, 2.4)) == (near_kept, far_kept)
    assert bench.core.number_of_recoveries == 1


def test_reinitialize_global_localization_needs_its_service() -> None:
    bench = Nav2Bench()
    tree = bench.tree("<ReinitializeGlobalLocalization/>")
    assert tick(tree) is F  # no localization package provides it
    calls: list[int] = []
    bench.core.services["reinitialize_global_localization"] = lambda: calls.append(1) is None
    assert tick(tree) is S
    assert calls == [1]
