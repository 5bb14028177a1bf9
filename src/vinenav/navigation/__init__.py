"""vinenav.navigation: the Nav2 Humble analog the NavBT drives (§3.2.3, Fig. 3.5).

Costmaps (:mod:`layered_costmap`, :mod:`inflation`, :mod:`layers`), the Smac2D-like
planner (:mod:`planner`), Regulated Pure Pursuit (:mod:`rpp`) with its goal and
progress checkers (:mod:`checkers`), the recovery behaviors (:mod:`behaviors`), the
NavBT nodes (:mod:`bt_nodes`: every node of Nav2 Humble's ``nav2_tree_nodes.xml``) and
the NavigateThroughPoses / NavigateToPose server (:mod:`server`)::


    nav = Navigator(bus, tf, clock, NavigatorConfig(), global_frame="map")
    nav.attach(executor)
    handle = nav.navigate_through_poses(poses)          # default NavBT
    executor.spin_until(lambda: handle.done, timeout_s=120.0)
    handle.status, handle.result, handle.feedback
    handle = nav.navigate_to_pose(pose, "navigate_to_pose_w_replanning_and_recovery")
"""

from vinenav.navigation.bt_nodes import register_nodes
from vinenav.navigation.config import NavigatorConfig
from vinenav.navigation.errors import (
    BehaviorErrorCode,
    ControllerError,
    ControllerErrorCode,
    NavigationError,
    PlannerErrorCode,
    PlanningError,
)
from vinenav.navigation.server import (
    DEFAULT_NAV_TO_POSE_TREE,
    DEFAULT_NAV_TREE,
    GoalHandle,
    GoalStatus,
    NavigateToPoseFeedback,
    NavigationFeedback,
    NavigationResult,
    Navigator,
    NavigatorKind,
)

__all__ = [
    "DEFAULT_NAV_TO_POSE_TREE",
    "DEFAULT_NAV_TREE",
    "BehaviorErrorCode",
    "ControllerError",
    "ControllerErrorCode",
    "GoalHandle",
    "GoalStatus",
    "NavigateToPoseFeedback",
    "NavigationError",
    "NavigationFeedback",
    "NavigationResult",
    "Navigator",
    "NavigatorConfig",
    "NavigatorKind",
    "PlannerErrorCode",
    "PlanningError",
    "register_nodes",
]
