"""The NavBT nodes: every node of Nav2 Humble's ``nav2_tree_nodes.xml`` (§3.2.3, Fig. 3.5).

One module per Nav2 server family, with the Humble IDs, ports and defaults:

==============  ==========================================================
module          nodes
==============  ==========================================================
planner         ComputePathToPose, ComputePathThroughPoses, IsPathValid,
                SmoothPath
controller      FollowPath, CancelControl
behavior        Spin, BackUp, DriveOnHeading, Wait, AssistedTeleop and
                their Cancel* nodes
costmap         ClearEntireCostmap, ClearCostmapExceptRegion,
                ClearCostmapAroundRobot
selectors       Controller-, Planner-, Smoother-, GoalChecker-,
                ProgressCheckerSelector
goals           GoalReached, GoalUpdated, GlobalUpdatedGoal,
                RemovePassedGoals, GoalUpdater, GoalUpdatedController
paths           TruncatePath, TruncatePathLocal, PathLongerOnApproach
conditions      IsStuck, DistanceTraveled, TimeExpired, PathExpiringTimer,
                InitialPoseReceived, TransformAvailable, IsBatteryLow,
                IsBatteryCharging
decorators      DistanceController, SpeedController, SingleTrigger
navigators      NavigateToPose, NavigateThroughPoses,
                ReinitializeGlobalLocalization
==============  ==========================================================

PipelineSequence, RecoveryNode, RoundRobin and RateController are BT engine
nodes (:mod:`vinenav.bt`). Every leaf acts on the
:class:`~vinenav.navigation.services.NavigationCore` of the context; blackboard keys
of the navigators: ``goal`` (NavigateToPose), ``goals`` (NavigateThroughPoses),
``path``.
"""

from __future__ import annotations

from vinenav.bt import BtNode
from vinenav.bt.registry import NodeRegistry
from vinenav.navigation.bt_nodes.behavior import (
    AssistedTeleop,
    BackUp,
    CancelAssistedTeleop,
    CancelBackUp,
    CancelDriveOnHeading,
    CancelSpin,
    CancelWait,
    DriveOnHeading,
    Spin,
    Wait,
)
from vinenav.navigation.bt_nodes.conditions import (
    DistanceTraveled,
    InitialPoseReceived,
    IsBatteryCharging,
    IsBatteryLow,
    IsStuck,
    PathExpiringTimer,
    TimeExpired,
    TransformAvailable,
)
from vinenav.navigation.bt_nodes.controller import CancelControl, FollowPath
from vinenav.navigation.bt_nodes.costmap import (
    ClearCostmapAroundRobot,
    ClearCostmapExceptRegion,
    ClearEntireCostmap,
)
from vinenav.navigation.bt_nodes.decorators import (
    DistanceController,
    SingleTrigger,
    SpeedController,
)
from vinenav.navigation.bt_nodes.goals import (
    GlobalUpdatedGoal,
    GoalReached,
    GoalUpdated,
    GoalUpdatedController,
    GoalUpdater,
    RemovePassedGoals,
)
from vinenav.navigation.bt_nodes.navigators import (
    NavigateThroughPoses,
    NavigateToPose,
    ReinitializeGlobalLocalization,
)
from vinenav.navigation.bt_nodes.paths import PathLongerOnApproach, TruncatePath, TruncatePathLocal
from vinenav.navigation.bt_nodes.planner import (
    ComputePathThroughPoses,
    ComputePathToPose,
    IsPathValid,
    SmoothPath,
)
from vinenav.navigation.bt_nodes.selectors import (
    ControllerSelector,
    GoalCheckerSelector,
    PlannerSelector,
    ProgressCheckerSelector,
    SmootherSelector,
)

#: Every NavBT node class, registered under its Nav2 ID (the class name).
NAV_NODES: tuple[type[BtNode], ...] = (
    ComputePathToPose,
    ComputePathThroughPoses,
    IsPathValid,
    SmoothPath,
    FollowPath,
    CancelControl,
    Spin,
    BackUp,
    DriveOnHeading,
    Wait,
    AssistedTeleop,
    CancelSpin,
    CancelBackUp,
    CancelDriveOnHeading,
    CancelWait,
    CancelAssistedTeleop,
    ClearEntireCostmap,
    ClearCostmapExceptRegion,
    ClearCostmapAroundRobot,
    ControllerSelector,
    PlannerSelector,
    SmootherSelector,
    GoalCheckerSelector,
    ProgressCheckerSelector,
    GoalReached,
    GoalUpdated,
    GlobalUpdatedGoal,
    RemovePassedGoals,
    GoalUpdater,
    GoalUpdatedController,
    TruncatePath,
    TruncatePathLocal,
    PathLongerOnApproach,
    IsStuck,
    DistanceTraveled,
    TimeExpired,
    PathExpiringTimer,
    InitialPoseReceived,
    TransformAvailable,
    IsBatteryLow,
    IsBatteryCharging,
    DistanceController,
    SpeedController,
    SingleTrigger,
    NavigateToPose,
    NavigateThroughPoses,
    ReinitializeGlobalLocalization,
)


def register_nodes(registry: NodeRegistry) -> None:
    """Register the NavBT nodes under their Nav2 IDs."""
    for cls in NAV_NODES:
        registry.register(cls)


__all__ = ["NAV_NODES", "register_nodes"] + [cls.__name__ for cls in NAV_NODES]
