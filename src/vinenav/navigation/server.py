"""Nav2's bt_navigator: NavigateThroughPoses and NavigateToPose; goals in, NavBT ticks,
``/cmd_vel`` out (§3.2.3).

The thesis' ``Nav2ClientAction`` sends the goals together with the XML of its
NavBT; :meth:`Navigator.navigate_through_poses` takes both, and keeps them on the
tree's blackboard as ``goals``. :meth:`Navigator.navigate_to_pose` is Nav2's second
navigator: one pose, kept as ``goal``, with Nav2's default tree
``navigate_to_pose_w_replanning_and_recovery`` (``default_nav_to_pose_bt_xml``).
As in Nav2, one navigator runs at a time: a request to the other while one is
active is refused. Goals may be in any
frame: they are transformed into the global frame when received. A request while
another is active preempts it, as Nav2's bt_navigator does: with the same tree
the tree gets the new ``goals`` on its blackboard and is re-entered (so it plans
at once; ``GoalUpdated`` notices the change at its next tick), with another tree
the old one is halted and the new one loaded; either way the old handle ends
CANCELED with the message ``preempted``.

Executor tasks (docs/architecture.md): ``navigation.costmaps`` (priority 30)
folds each new scan into the local costmap and, at the global costmap's
``update_frequency_hz``, into the global one; ``navigation.server`` (priority 40,
``controller_frequency``) ticks the NavBT, publishes feedback and ends the goal.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path as FsPath

import numpy as np

from vinenav.bt import BtContext, BtTree, Status, TreeError, default_registry, load_tree
from vinenav.bt.registry import NodeRegistry
from vinenav.core.bus import Bus
from vinenav.core.clock import Clock
from vinenav.core.executor import Executor
from vinenav.core.messages import Header, LaserScan, PointCloud2, PoseStamped
from vinenav.core.tf import TfBuffer, TfError
from vinenav.navigation.action import (
    GoalHandle,
    GoalStatus,
    NavigateToPoseFeedback,
    NavigationFeedback,
    NavigationResult,
    NavigatorKind,
)
from vinenav.navigation.bt_nodes import register_nodes
from vinenav.navigation.config import NavigatorConfig
from vinenav.navigation.errors import NavigatorRequestError
from vinenav.navigation.layered_costmap import LayeredCostmap
from vinenav.navigation.services import NavigationCore

__all__ = [
    "DEFAULT_NAV_TO_POSE_TREE",
    "DEFAULT_NAV_TREE",
    "GoalHandle",
    "GoalStatus",
    "NavigateToPoseFeedback",
    "NavigationFeedback",
    "NavigationResult",
    "Navigator",
    "NavigatorKind",
]

#: The packaged default NavBT (§3.2.3, Fig. 3.5).
DEFAULT_NAV_TREE = FsPath(__file__).parent / "trees" / "nav_through_poses.xml"
#: Nav2 Humble's default NavigateToPose tree, shipped unchanged.
DEFAULT_NAV_TO_POSE_TREE = (
    FsPath(__file__).parent / "trees" / "navigate_to_pose_w_replanning_and_recovery.xml"
)


class Navigator:
    """Nav2's bt_navigator, planner, controller and behavior servers in one object."""

    def __init__(
        self,
        bus: Bus,
        tf: TfBuffer,
        clock: Clock,
        config: NavigatorConfig | None = None,
        *,
        global_frame: str = "map",
    ) -> None:
        self.bus = bus
        self.tf = tf
        self.clock = clock
        self.config = config or NavigatorConfig()
        self.global_frame = global_frame
        self.core = NavigationCore(bus, tf, clock, self.config, global_frame=global_frame)
        self.registry: NodeRegistry = default_registry()
        register_nodes(self.registry)
        self.tree: BtTree | None = None
        self._tree_source: str | None = None
        self._handle: GoalHandle | None = None
        self._pending_scans: list[LaserScan] = []
        self._latest_scan: LaserScan | None = None
        self._pending_cloud: PointCloud2 | None = None
        self._last_global_update_s = -math.inf
        self._last_local_update_s = -math.inf
        bus.subscribe(self.config.local_costmap.obstacle_layer.topic, self._on_scan)
        bus.subscribe(self.config.local_costmap.point_cloud_layer.topic, self._on_cloud)

    # -- wiring ----------------------------------------------------------------------------
    def attach(self, executor: Executor) -> None:
        """Register the costmap task (priority 30) and the server task (priority 40)."""
        rate = self.config.controller_frequency
        executor.add_task("navigation.costmaps", rate, self.update_costmaps, priority=30)
        executor.add_task("navigation.server", rate, self.spin_once, priority=40)

    def _on_scan(self, scan: LaserScan) -> None:
        self._pending_scans.append(scan)
        self._latest_scan = scan

    def _on_cloud(self, cloud: PointCloud2) -> None:
        self._pending_cloud = cloud

    # -- costmaps ----------------------------------------------------------------------------
    def update_costmaps(self, now_s: float) -> None:
        """Fold the newest wall cloud in, and at each costmap's ``update_frequency_hz``
        the scans received since its last update (Nav2's map update loop)."""
        core = self.core
        if self._pending_cloud is not None:
            core.update_cloud(self._pending_cloud)
            self._pending_cloud = None
        local = core.local_costmap
        local_period = 1.0 / local.config.update_frequency_hz
        if now_s - self._last_local_update_s >= local_period - 1e-9:
            self._last_local_update_s = now_s
            robot_local = core.robot_pose(local.frame)
            scans, self._pending_scans = self._pending_scans, []
            if local.was_reset and not scans and self._latest_scan is not None:
                scans = [self._latest_scan]  # Nav2 re-marks its buffer's newest scan
            if robot_local is not None:
                if local.config.rolling_window:
                    local.update_origin(robot_local.x_m, robot_local.y_m)
                for scan in scans:
                    self._fold_scan(local, scan)
                local.update_costs()
        period = 1.0 / core.global_costmap.config.update_frequency_hz
        if now_s - self._last_global_update_s >= period - 1e-9:
            self._last_global_update_s = now_s
            if core.global_costmap.recentres:  # a TF lookup only for a drifting frame
                robot_global = core.robot_pose(core.global_costmap.frame)
                if robot_global is not None:
                    core.global_costmap.recentre_near_edge(robot_global.x_m, robot_global.y_m)
            if self._latest_scan is not None:
                self._fold_scan(core.global_costmap, self._latest_scan)
            core.global_costmap.update_costs()

    def _fold_scan(self, layered: LayeredCostmap, scan: LaserScan) -> None:
        try:
            T = self.tf.lookup(layered.frame, scan.header.frame_id)
        except TfError:
            return
        layered.update_scan(scan, T)

    # -- action server -------------------------------------------------------------------------
    @property
    def active_goal(self) -> GoalHandle | None:
        """The ACTIVE goal, if any."""
        return self._handle

    def navigate_through_poses(
        self, poses: list[PoseStamped], behavior_tree: str | None = None
    ) -> GoalHandle:
        """Start navigating through ``poses`` in order with the NavBT ``behavior_tree``.

        ``behavior_tree``: XML text, a file path, or a packaged tree's name; None or
        "" = the default NavBT. Raises NavigatorRequestError for an empty request, a
        pose TF cannot place in the global frame, a tree that does not load, or a
        NavigateToPose goal still active.
        """
        if not poses:
            raise NavigatorRequestError("NavigateThroughPoses needs at least one pose")
        return self._navigate(NavigatorKind.NAVIGATE_THROUGH_POSES, poses, behavior_tree)

    def navigate_to_pose(self, pose: PoseStamped, behavior_tree: str | None = None) -> GoalHandle:
        """Start navigating to ``pose`` with ``behavior_tree`` (None or "": Nav2's
        ``navigate_to_pose_w_replanning_and_recovery``, or ``default_nav_to_pose_bt_xml``).

        The pose is the blackboard's ``goal``. Raises NavigatorRequestError as
        :meth:`navigate_through_poses` does.
        """
        return self._navigate(NavigatorKind.NAVIGATE_TO_POSE, [pose], behavior_tree)

    def _navigate(
        self, kind: NavigatorKind, poses: list[PoseStamped], behavior_tree: str | None
    ) -> GoalHandle:
        old = self._handle
        if old is not None and old.kind is not kind:
            raise NavigatorRequestError(
                f"{kind.value} requested while {old.kind.value} is processing; rejected"
            )
        goals = [self._to_global(p) for p in poses]
        source = self._resolve_tree(behavior_tree, kind)
        now_s = self.clock.now_s
        if old is not None and self.tree is not None and source == self._tree_source:
            # Same NavBT: keep the tree (RoundRobin position, GoalUpdated's memory) but
            # re-enter it, so the new goals are planned at once instead of after the
            # RateController period. The robot keeps its last command until the next
            # cycle, as Nav2's controller server does when a new path preempts
            # FollowPath: the halt's zero /cmd_vel would stop it at every new goal.
            with self.core.commands_held():
                self.tree.halt()
            old._finish(GoalStatus.CANCELED, 0, "preempted")
        else:
            if old is not None:
                self._cancel(old, "preempted")
            self.tree = self._load(source)
            self._tree_source = source
        handle = GoalHandle(self, goals, now_s, kind)
        self._handle = handle
        tree = self.tree
        if tree is None:  # pragma: no cover - both branches above set it
            raise NavigatorRequestError("no NavBT loaded")
        if kind is NavigatorKind.NAVIGATE_TO_POSE:
            tree.blackboard.set("goal", goals[0])
        else:
            tree.blackboard.set("goals", list(goals))
        core = self.core
        core.number_of_recoveries = 0
        core.last_error = (0, "")
        core.reset_pose_window()
        return handle

    def _resolve_tree(self, behavior_tree: str | None, kind: NavigatorKind) -> str:
        if behavior_tree is None or behavior_tree == "":
            if kind is NavigatorKind.NAVIGATE_TO_POSE:
                return self.config.default_nav_to_pose_bt_xml or str(DEFAULT_NAV_TO_POSE_TREE)
            return self.config.default_nav_through_poses_bt_xml or str(DEFAULT_NAV_TREE)
        if "<" not in behavior_tree and not FsPath(behavior_tree).exists():
            packaged = (
                FsPath(__file__).parent / "trees" / f"{behavior_tree.removesuffix('.xml')}.xml"
            )
            if packaged.exists():
                return str(packaged)
        return behavior_tree

    def _load(self, source: str) -> BtTree:
        try:
            tree = load_tree(
                source if source.lstrip().startswith("<") else FsPath(source), self.registry
            )
        except TreeError as err:
            raise NavigatorRequestError(f"NavBT does not load: {err}") from err
        tree.setup(BtContext.of(self.clock, self.core, blackboard=tree.blackboard))
        for note in tree.notes:
            self.core.record("note", tree.name, 0, note)
        return tree

    def _to_global(self, pose: PoseStamped) -> PoseStamped:
        frame = pose.header.frame_id
        if frame == self.global_frame:
            return pose
        try:
            T = self.tf.lookup(self.global_frame, frame)
        except TfError as err:
            raise NavigatorRequestError(
                f"cannot transform a goal from {frame!r} to {self.global_frame!r}: {err}"
            ) from err
        return PoseStamped(Header(pose.header.stamp_s, self.global_frame), T.compose(pose.pose))

    def _cancel(self, handle: GoalHandle, message: str) -> None:
        if handle is not self._handle or handle.done:
            return
        if self.tree is not None:
            self.tree.halt()
        self.core.stop_robot()
        handle._finish(GoalStatus.CANCELED, 0, message)
        self._handle = None

    def spin_once(self, now_s: float) -> None:
        """One server cycle: tick the NavBT of the active goal, update its feedback."""
        handle = self._handle
        tree = self.tree
        if handle is None or tree is None:
            return
        core = self.core
        core.observe_pose(now_s)
        status = tree.tick()
        handle._feedback_of = self._feedback(handle, now_s)
        if status is Status.SUCCESS:
            core.stop_robot()
            handle._finish(GoalStatus.SUCCEEDED, 0, "")
            self._handle = None
        elif status is Status.FAILURE:
            core.stop_robot()
            code, message = core.last_error
            handle._finish(GoalStatus.ABORTED, code, message or "navigation failed")
            self._handle = None

    def _feedback(self, handle: GoalHandle, now_s: float) -> Callable[[], NavigationFeedback]:
        """This cycle's feedback, computed from what the cycle saw when it is read."""
        core = self.core
        if handle.kind is NavigatorKind.NAVIGATE_TO_POSE:
            n_goals = 1
        else:
            goals = self.tree.blackboard.get("goals", []) if self.tree is not None else []
            n_goals = len(goals)
        path = core.current_path
        robot = core.robot_pose(self.global_frame)
        header = Header(now_s, self.global_frame)
        speed = abs(core.robot_speed().linear_x_mps)
        recoveries = core.number_of_recoveries
        elapsed_s = now_s - handle.start_s

        def feedback() -> NavigationFeedback:
            remaining = 0.0
            if path is not None and robot is not None and len(path.poses):
                xy = path.poses[:, :2]
                d = np.hypot(xy[:, 0] - robot.x_m, xy[:, 1] - robot.y_m)
                rest = xy[int(np.argmin(d)) :]
                if len(rest) > 1:
                    remaining = float(np.hypot(*np.diff(rest, axis=0).T).sum())
            return NavigationFeedback(
                distance_remaining_m=remaining,
                poses_remaining=n_goals,
                number_of_recoveries=recoveries,
                estimated_time_remaining_s=remaining / speed if speed > 0.01 else 0.0,
                navigation_time_s=elapsed_s,
                current_pose=None if robot is None else PoseStamped(header, robot),
            )

        return feedback
