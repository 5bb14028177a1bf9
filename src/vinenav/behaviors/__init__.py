"""The thesis' custom BT nodes (Table 3.1, §3.3.3, §3.4.1) and the main trees.

=================================  ==========  =============================================
node                               kind        what it does
=================================  ==========  =============================================
``ClusteringNodeAction``           Action      scan → EM clusters → row line equations
``RowLinesNodeAction``             Action      EMA lines, wall PointCloud2, end of row (§3.4.4)
``CustomGoalUpdaterAction``        Action      in-row (eq. 3.3–3.4) / end-row circle goals
``FixedFramePubNodeAction``        Action      copies map → base_link, publishes ``local``
``Nav2ClientAction``               Action      NavigateThroughPoses client with the NavBT
``GPSCheckerNodeAction``           Action      haversine waypoint check, switches the mode
``setBlackboardBoolAction``        Action      sets a Bool key
``RowsDownCounterAction``          Action      down counter of row ends → ``/end_of_mission``
``BlackboardBoolCondition``        Condition   a Bool key as status
``RosTopicCondition``              Condition   a Bool topic as status
``GnssFixTrustworthyCondition``    Condition   fix status, σ and age good enough (Ch. 5)
``GnssEndOfRowAction``             Action      end of row from the fix, along the row (Ch. 5)
``RowInSightCondition``            Condition   a wall seen in-row within ``timeout_s``, else
                                               ``lost_row`` (issue 12)
``RowLengthCondition``             Condition   in-row displacement ≤ ``max_row_length_m``,
                                               else ``lost_row`` (issue 12)
``InsideGeofenceCondition``        Condition   a trustworthy fix stays inside the outline
                                               grown by the headland, else ``geofence``
``GiveWayAction``                  Action      RUNNING while an object stands in the row
                                               ahead, ``max_wait_s`` at most; then
                                               ``blocked_row`` without room (issue 13)
=================================  ==========  =============================================

``RowInSightCondition``, ``RowLengthCondition`` and ``InsideGeofenceCondition`` are
the safety layer (:mod:`~vinenav.behaviors.safety`,
:mod:`~vinenav.behaviors.geofence`): a stopping node publishes its reason on
``/safety_stop`` and fails, and the mission ends the run with the robot at rest.
``GiveWayAction`` stops a run the same way but keeps holding the robot (RUNNING).

Trees (package data, BT.CPP v4 XML): ``trees/main_gnss.xml`` (baseline, Fig.
3.8–3.10), ``trees/main_lidar.xml`` (position agnostic, Fig. 3.12–3.14) and
``trees/main_hybrid.xml`` (position agnostic with GNSS end of row while the fix is
trustworthy, the fusion of Chapter 5's conclusion); see
:func:`main_tree_path`. The NavBT (Fig. 3.5) lives in :mod:`vinenav.navigation`.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

from vinenav.behaviors.blackboard_nodes import BlackboardBoolCondition, SetBlackboardBoolAction
from vinenav.behaviors.clustering import ClusteringNodeAction
from vinenav.behaviors.fixed_frame import FixedFramePubNodeAction
from vinenav.behaviors.geofence import FieldOutline, InsideGeofenceCondition, OutlinePoints
from vinenav.behaviors.give_way import GiveWayAction
from vinenav.behaviors.gnss_fusion import GnssEndOfRowAction, GnssFixTrustworthyCondition
from vinenav.behaviors.goal_updater import CustomGoalUpdaterAction
from vinenav.behaviors.gps_checker import GPSCheckerNodeAction
from vinenav.behaviors.nav2_client import Nav2ClientAction
from vinenav.behaviors.row_lines import RowLinesNodeAction
from vinenav.behaviors.safety import (
    SAFETY_REASONS,
    SAFETY_STOP_TOPIC,
    RowInSightCondition,
    RowLengthCondition,
    SafetyStop,
)
from vinenav.behaviors.services import GoalHandleLike, NavigationClient
from vinenav.behaviors.topic_nodes import (
    END_OF_MISSION_TOPIC,
    RosTopicCondition,
    RowsDownCounterAction,
)
from vinenav.behaviors.waypoints import (
    GnssWaypoint,
    WaypointList,
    WaypointsError,
    load_waypoints,
    waypoints_from_document,
)
from vinenav.bt.node import BtNode
from vinenav.bt.registry import NodeRegistry

#: Every node class of this package, in Table 3.1 order.
NODE_CLASSES: tuple[type[BtNode], ...] = (
    ClusteringNodeAction,
    CustomGoalUpdaterAction,
    FixedFramePubNodeAction,
    Nav2ClientAction,
    RowLinesNodeAction,
    SetBlackboardBoolAction,
    BlackboardBoolCondition,
    RosTopicCondition,
    GPSCheckerNodeAction,
    RowsDownCounterAction,
    GnssFixTrustworthyCondition,
    GnssEndOfRowAction,
    RowInSightCondition,
    RowLengthCondition,
    InsideGeofenceCondition,
    GiveWayAction,
)

#: Algorithm name → main tree file name.
MAIN_TREES: dict[str, str] = {
    "gnss": "main_gnss.xml",
    "lidar": "main_lidar.xml",
    "hybrid": "main_hybrid.xml",
}


def register_nodes(registry: NodeRegistry) -> None:
    """Register every custom node of the thesis in ``registry``."""
    for cls in NODE_CLASSES:
        registry.register(cls)


def main_tree_path(algorithm: str) -> Path:
    """The packaged main tree of ``algorithm`` (``gnss``, ``lidar`` or ``hybrid``)."""
    name = MAIN_TREES.get(algorithm)
    if name is None:
        raise KeyError(f"no main tree for algorithm {algorithm!r} (known: {sorted(MAIN_TREES)})")
    return Path(str(resources.files("vinenav.behaviors") / "trees" / name))


__all__ = [
    "END_OF_MISSION_TOPIC",
    "MAIN_TREES",
    "NODE_CLASSES",
    "SAFETY_REASONS",
    "SAFETY_STOP_TOPIC",
    "BlackboardBoolCondition",
    "ClusteringNodeAction",
    "CustomGoalUpdaterAction",
    "FieldOutline",
    "FixedFramePubNodeAction",
    "GPSCheckerNodeAction",
    "GiveWayAction",
    "GnssEndOfRowAction",
    "GnssFixTrustworthyCondition",
    "GnssWaypoint",
    "GoalHandleLike",
    "InsideGeofenceCondition",
    "Nav2ClientAction",
    "NavigationClient",
    "OutlinePoints",
    "RosTopicCondition",
    "RowInSightCondition",
    "RowLengthCondition",
    "RowLinesNodeAction",
    "RowsDownCounterAction",
    "SafetyStop",
    "SetBlackboardBoolAction",
    "WaypointList",
    "WaypointsError",
    "load_waypoints",
    "main_tree_path",
    "register_nodes",
    "waypoints_from_document",
]
