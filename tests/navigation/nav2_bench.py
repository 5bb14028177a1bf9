"""A NavigationCore bench for the Nav2 node tests: TF, bus, clock, the test leaves."""

from __future__ import annotations

import numpy as np

from tests.bt.helpers import Flag
from vinenav.bt import BtContext, BtNode, BtTree, load_tree
from vinenav.core.bus import Bus
from vinenav.core.clock import Clock
from vinenav.core.geometry import Pose2D
from vinenav.core.messages import Header, Path, PoseStamped
from vinenav.core.tf import TfBuffer
from vinenav.mission.nodes import mission_registry
from vinenav.navigation import NavigatorConfig
from vinenav.navigation.services import NavigationCore


class Nav2Bench:
    """map → odom (identity) → base_link (settable); a core on a 60 m global costmap."""

    def __init__(self, robot: Pose2D | None = None) -> None:
        self.clock, self.bus, self.tf = Clock(), Bus(), TfBuffer()
        self.tf.set_transform("map", "odom", Pose2D(), 0.0, static=True)
        self.move(robot or Pose2D())
        self.core = NavigationCore(
            self.bus, self.tf, self.clock, NavigatorConfig(), global_frame="map"
        )
        self.core.local_costmap.update_origin(0.0, 0.0)

    def move(self, robot: Pose2D) -> None:
        self.tf.set_transform("odom", "base_link", robot, self.clock.now_s)

    def advance(self, dt_s: float) -> None:
        """Let ``dt_s`` pass with the robot where it is; localization keeps TF fresh."""
        self.clock.advance(dt_s)
        self.move(self.tf.lookup("odom", "base_link"))

    def tree(self, body: str, **blackboard: object) -> BtTree:
        registry = mission_registry()
        registry.register(Flag)
        xml = f'<root BTCPP_format="4"><BehaviorTree ID="T">{body}</BehaviorTree></root>'
        tree = load_tree(xml, registry)
        for key, value in blackboard.items():
            tree.blackboard.set(key, value)
        tree.setup(BtContext.of(self.clock, self.core, blackboard=tree.blackboard))
        return tree


def flag(tree: BtTree, name: str = "child") -> Flag:
    node = tree.find(name)
    assert isinstance(node, Flag)
    return node


def node(tree: BtTree, name: str) -> BtNode:
    found = tree.find(name)
    assert isinstance(found, BtNode)
    return found


def stamped(x: float, y: float, yaw: float = 0.0, stamp_s: float = 0.0) -> PoseStamped:
    return PoseStamped(Header(stamp_s, "map"), Pose2D(x, y, yaw))


def path_of(*poses: tuple[float, float, float], frame: str = "map") -> Path:
    return Path(Header(0.0, frame), np.array(poses, dtype=np.float64).reshape(-1, 3))


def tick(tree: BtTree) -> object:
    """Nav2's ``bt_node_->executeTick()``: tick the root without resetting it after."""
    for _ in tree.root.tick():
        pass
    return tree.root.status
