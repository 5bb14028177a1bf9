"""vinenav.navigation: the Nav2 Humble analog the NavBT drives (§3.2.3, Fig. 3.5).

Costmaps (:mod:`layered_costmap`, :mod:`inflation`, :mod:`layers`), the Smac2D-like
planner (:mod:`planner`), Regulated Pure Pursuit (:mod:`rpp`) with its goal and
progress checkers (:mod:`checkers`), the recovery behaviors (:mod:`behaviors`), the
NavBT leaves (:mod:`bt_nodes`) and the NavigateThroughPoses server (:mod:`server`)::


    nav = Navigator(bus, tf, clock, NavigatorConfig(), global_frame="map")
    nav.attach(executor)
    handle = nav.navigate_through_poses(poses)          # default NavBT
    executor.spin_until(lambda: handle.done, timeout_s=120.0)
    handle.status, handle.result, handle.feedback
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
    DEFAULT_NAV_TREE,
    GoalHandle,
    GoalStatus,
    NavigationFeedback,
    NavigationResult,
    Navigator,
)

__all__ = [
    "DEFAULT_NAV_TREE",
    "BehaviorErrorCode",
    "ControllerError",
    "ControllerErrorCode",
    "GoalHandle",
    "GoalStatus",
    "NavigationError",
    "NavigationFeedback",
    "NavigationResult",
    "Navigator",
    "NavigatorConfig",
    "PlannerErrorCode",
    "PlanningError",
    "register_nodes",
]
