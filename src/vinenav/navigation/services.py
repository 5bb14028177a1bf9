"""What the NavBT leaves act on: costmaps, planner, controller, TF, topics, events.

:class:`NavigationCore` stands for Nav2's servers (planner_server,
controller_server, behavior_server, the two costmaps) as seen by the BT nodes of
the NavBT; the leaves fetch it with ``context.require(NavigationCore)``. It also
keeps what the action's feedback and result report: the recoveries run, the last
error code, and a window of robot poses for ``IsStuck``.

Besides the servers it stands for, it holds which BT node owns the goal of each
action server (:class:`ActionGoals`, for the ``Cancel*`` nodes) and the services
other packages provide by Nav2 name (``reinitialize_global_localization``).
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from vinenav.core.bus import Bus
from vinenav.core.clock import Clock
from vinenav.core.geometry import Pose2D
from vinenav.core.messages import Header, Odometry, Path, PointCloud2, Twist
from vinenav.core.tf import TfBuffer, TfError
from vinenav.navigation.checkers import SimpleGoalChecker, SimpleProgressChecker
from vinenav.navigation.config import NavigatorConfig
from vinenav.navigation.costmap import LETHAL_OBSTACLE
from vinenav.navigation.errors import PlannerErrorCode, PlanningError
from vinenav.navigation.layered_costmap import LayeredCostmap
from vinenav.navigation.planner import path_yaws, plan_through_poses, smooth_path
from vinenav.navigation.rpp import RegulatedPurePursuit

FloatArray = NDArray[np.float64]


@dataclass(frozen=True, slots=True)
class NavEvent:
    """Something the NavBT did: a behavior started, a server failed (sim time)."""

    t_s: float
    kind: str
    name: str
    code: int = 0
    message: str = ""


class ActionGoals:
    """The BT node holding the goal of each action server, and the canceled goals.

    Nav2's action servers take one goal at a time; a ``Cancel*`` node cancels it
    (``BtCancelActionNode``), and the node that sent it sees CANCELED next tick.
    """

    def __init__(self) -> None:
        self._owners: dict[str, object] = {}
        self._canceled: set[str] = set()

    def accept(self, server: str, owner: object) -> None:
        """``owner`` sent a new goal to ``server`` (preempting any older one)."""
        self._owners[server] = owner
        self._canceled.discard(server)

    def release(self, server: str, owner: object) -> None:
        """``owner``'s goal ended (done or halted)."""
        if self._owners.get(server) is owner:
            del self._owners[server]
            self._canceled.discard(server)

    def cancel(self, server: str) -> bool:
        """Cancel the goal of ``server``; True if one was active."""
        if server not in self._owners:
            return False
        self._canceled.add(server)
        return True

    def is_canceled(self, server: str, owner: object) -> bool:
        """True when ``owner``'s goal on ``server`` was canceled."""
        return self._owners.get(server) is owner and server in self._canceled

    def active(self, server: str) -> bool:
        """True while a goal of ``server`` is being worked on."""
        return server in self._owners


class NavigationCore:
    """The navigation servers behind the NavBT leaves; see the module docstring."""

    def __init__(
        self, bus: Bus, tf: TfBuffer, clock: Clock, config: NavigatorConfig, *, global_frame: str
    ) -> None:
        self.bus = bus
        self.tf = tf
        self.clock = clock
        self.config = config
        self.global_frame = global_frame
        self.base_frame = config.robot_base_frame
        global_cfg = config.global_costmap
        if global_cfg.global_frame != global_frame:
            global_cfg = global_cfg.model_copy(update={"global_frame": global_frame})
        self.global_costmap = LayeredCostmap(global_cfg)
        self.local_costmap = LayeredCostmap(config.local_costmap)
        self.controller = RegulatedPurePursuit(
            config.controller, xy_goal_tolerance_m=config.goal_checker.xy_goal_tolerance
        )
        self.goal_checker = SimpleGoalChecker(config.goal_checker)
        self.progress_checker = SimpleProgressChecker(config.progress_checker)
        self.events: list[NavEvent] = []
        self.number_of_recoveries = 0
        self.last_error: tuple[int, str] = (0, "")
        self.current_path: Path | None = None
        self.action_goals = ActionGoals()
        #: Services by Nav2 name provided by other packages: ``name -> call() -> ok``.
        self.services: dict[str, Callable[[], bool]] = {}
        self._pose_window: deque[tuple[float, Pose2D]] = deque()
        self._hold_commands = False

    # -- robot state -----------------------------------------------------------------
    def robot_pose(self, frame: str) -> Pose2D | None:
        """Pose of the robot base in ``frame``, or None if TF cannot tell.

        TF older than ``controller.transform_tolerance`` cannot tell either (Nav2's
        ``getCurrentPose``): a localization that stopped publishing must not be
        driven on; the servers treat it as a lost pose (FollowPath fails).
        """
        try:
            pose = self.tf.lookup(frame, self.base_frame)
            age_s = self.clock.now_s - self.tf.oldest_stamp_s(frame, self.base_frame)
        except TfError:
            return None
        if age_s > self.config.controller.transform_tolerance + 1e-9:
            return None
        return pose

    def robot_speed(self) -> Twist:
        """Body twist of the latest ``/odom`` (zero before any)."""
        odom = self.bus.latest("/odom", Odometry)
        return odom.twist if odom is not None else Twist()

    def transform_xy(self, points: FloatArray, target: str, source: str) -> FloatArray | None:
        """(N, 2+) points from ``source`` into ``target``, or None without TF."""
        try:
            return self.tf.lookup(target, source).transform_points(points)
        except TfError:
            return None

    # -- commands and outputs ------------------------------------------------------------
    def publish_cmd(self, cmd: Twist) -> None:
        """Publish ``/cmd_vel``."""
        self.bus.publish("/cmd_vel", cmd)

    def stop_robot(self) -> None:
        """Publish a zero ``/cmd_vel`` (not while :meth:`commands_held`)."""
        if not self._hold_commands:
            self.bus.publish("/cmd_vel", Twist())

    @contextmanager
    def commands_held(self) -> Iterator[None]:
        """No stop command inside: a preempted goal's halt leaves the last command in
        force until the next controller cycle (Nav2 controller_server preemption)."""
        self._hold_commands = True
        try:
            yield
        finally:
            self._hold_commands = False

    def plan(self, goals: FloatArray, start: Pose2D | None = None) -> Path:
        """Plan through (N, 3) goals in the global frame from ``start`` (default: robot)."""
        if start is None:
            start = self.robot_pose(self.global_frame)
        if start is None:
            raise PlanningError(PlannerErrorCode.TF_ERROR, "no robot pose in the global frame")
        poses, _ = plan_through_poses(
            self.global_costmap.costmap,
            np.array([start.x_m, start.y_m]),
            goals,
            self.config.planner,
        )
        path = Path(Header(self.clock.now_s, self.global_frame), poses)
        self.current_path = path
        self.bus.publish("/plan", path)
        return path

    def path_is_valid(self, path: Path) -> bool:
        """nav2_planner ``isPathValid`` (Humble 1.1.20): no footprint pose from the one
        nearest the robot on meets a lethal cell of the global costmap; an empty path
        is invalid."""
        poses = path.poses
        if len(poses) == 0:
            return False
        start = 0
        robot = self.robot_pose(path.header.frame_id or self.global_frame)
        if robot is not None:
            d = np.hypot(poses[:, 0] - robot.x_m, poses[:, 1] - robot.y_m)
            start = int(np.argmin(d))
        layered = self.global_costmap
        rest = poses[start:]
        c, s = np.cos(rest[:, 2]), np.sin(rest[:, 2])
        ox, oy = layered.outline_m[:, 0], layered.outline_m[:, 1]
        x = rest[:, 0:1] + c[:, None] * ox[None, :] - s[:, None] * oy[None, :]
        y = rest[:, 1:2] + s[:, None] * ox[None, :] + c[:, None] * oy[None, :]
        return not bool((layered.costmap.cost_at_xy(x, y) == LETHAL_OBSTACLE).any())

    def smooth(self, path: Path, *, check_for_collisions: bool) -> Path | None:
        """nav2_smoother ``SimpleSmoother`` run to convergence (endpoints and final yaw
        kept); None when ``check_for_collisions`` finds a lethal cell on the result."""
        cfg = self.config.smoother
        xy = smooth_path(path.poses[:, :2], w_smooth=cfg.w_smooth, w_data=cfg.w_data)
        poses = np.column_stack([xy, path_yaws(xy, float(path.poses[-1, 2]))])
        if check_for_collisions:
            cost = self.global_costmap.costmap.cost_at(xy)
            if bool((cost == LETHAL_OBSTACLE).any()):
                return None
        return Path(path.header, poses)

    def costmap_for(self, service_name: str) -> list[LayeredCostmap]:
        """The costmaps a ClearEntireCostmap ``service_name`` addresses."""
        name = service_name.lower()
        maps = []
        if "local" in name:
            maps.append(self.local_costmap)
        if "global" in name:
            maps.append(self.global_costmap)
        return maps

    # -- bookkeeping ---------------------------------------------------------------------
    def record(self, kind: str, name: str, code: int = 0, message: str = "") -> None:
        """Append a :class:`NavEvent`; errors also become ``last_error``."""
        self.events.append(NavEvent(self.clock.now_s, kind, name, int(code), message))
        if kind == "error":
            self.last_error = (int(code), message)

    def observe_pose(self, now_s: float) -> None:
        """Keep the robot poses of the last ``movement_time_allowance`` (IsStuck)."""
        pose = self.robot_pose(self.global_frame)
        if pose is None:
            return
        window = self._pose_window
        window.append((now_s, pose))
        horizon = self.config.progress_checker.movement_time_allowance
        while len(window) > 1 and now_s - window[1][0] >= horizon:
            window.popleft()

    def reset_pose_window(self) -> None:
        """Forget the pose history (new navigation)."""
        self._pose_window.clear()

    def is_stuck(self) -> bool:
        """True when the robot stayed within the progress radius over the whole window."""
        window = self._pose_window
        horizon = self.config.progress_checker.movement_time_allowance
        if len(window) < 2 or window[-1][0] - window[0][0] < horizon - 1e-9:
            return False
        xy = np.array([[p.x_m, p.y_m] for _, p in window])
        spread = np.hypot(*(xy - xy[-1]).T).max()
        return bool(spread < self.config.progress_checker.required_movement_radius)

    # -- costmap inputs -------------------------------------------------------------------
    def update_cloud(self, cloud: PointCloud2) -> None:
        """Hand the artificial walls to both costmaps, each in its own frame."""
        pts = np.asarray(cloud.points, dtype=np.float64).reshape(-1, 3)
        for layered in (self.local_costmap, self.global_costmap):
            layer = layered.config.point_cloud_layer
            keep = (pts[:, 2] >= layer.min_obstacle_height_m) & (
                pts[:, 2] <= layer.max_obstacle_height_m
            )
            xy = self.transform_xy(pts[keep, :2], layered.frame, cloud.header.frame_id)
            robot = self.robot_pose(layered.frame)
            if xy is None or robot is None:
                continue
            near = np.hypot(xy[:, 0] - robot.x_m, xy[:, 1] - robot.y_m)
            layered.update_cloud(xy[near <= layer.obstacle_max_range_m])
