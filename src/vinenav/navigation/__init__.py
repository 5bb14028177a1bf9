"""vinenav.navigation: the Nav2 Humble analog the NavBT drives (§3.2.3, Fig. 3.5).

Costmaps (:mod:`layered_costmap`, :mod:`inflation`, :mod:`layers`), the Smac2D-like
planner (:mod:`planner`), Regulated Pure Pursuit (:mod:`rpp`) with its goal and
progress checkers (:mod:`checkers`), the recovery behaviors (:mod:`behaviors`).
"""

from vinenav.navigation.config import NavigatorConfig
from vinenav.navigation.errors import (
    BehaviorErrorCode,
    ControllerError,
    ControllerErrorCode,
    NavigationError,
    PlannerErrorCode,
    PlanningError,
)

__all__ = [
    "BehaviorErrorCode",
    "ControllerError",
    "ControllerErrorCode",
    "NavigationError",
    "NavigatorConfig",
    "PlannerErrorCode",
    "PlanningError",
]
