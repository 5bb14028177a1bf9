"""Path leaves and their pure helpers: TruncatePath, TruncatePathLocal,
PathLongerOnApproach (nav2_behavior_tree Humble; ``nav2_util/geometry_utils.hpp``).

=========================  ====================================================
node                       returns
=========================  ====================================================
TruncatePath               SUCCESS with the path cut ``distance`` before its end
TruncatePathLocal          SUCCESS with the part of the path around the robot;
                           FAILURE when the robot pose is unknown
PathLongerOnApproach       (decorator) ticks its child when, within
                           ``prox_len`` of the goal, a new path to the same goal
                           is ``length_factor`` times longer; else SUCCESS
=========================  ====================================================
"""

from __future__ import annotations

import math
from typing import ClassVar

import numpy as np
from numpy.typing import NDArray

from vinenav.bt import BtDecorator, BtNode, Port, Status, input_port, output_port
from vinenav.bt.controls import TickGen
from vinenav.core.geometry import wrap_angle
from vinenav.core.messages import Path, PoseStamped
from vinenav.core.tf import TfError
from vinenav.navigation.bt_nodes.base import NavLeaf

FloatArray = NDArray[np.float64]


def path_length(poses: FloatArray, start_index: int = 0) -> float:
    """``calculate_path_length``: summed xy distance between consecutive poses."""
    xy = poses[start_index:, :2]
    if len(xy) < 2:
        return 0.0
    d = np.diff(xy, axis=0)
    return float(np.hypot(d[:, 0], d[:, 1]).sum())


def first_after_integrated_distance(xy: FloatArray, begin: int, end: int, dist: float) -> int:
    """Index of the first pose in ``[begin, end)`` whose distance along the path from
    ``begin`` exceeds ``dist``; ``end`` when none does (``geometry_utils.hpp``)."""
    if begin >= end:
        return end
    total = 0.0
    for i in range(begin, end - 1):
        total += math.hypot(xy[i + 1, 0] - xy[i, 0], xy[i + 1, 1] - xy[i, 1])
        if total > dist:
            return i + 1
    return end


def truncate_path(poses: FloatArray, distance_m: float) -> FloatArray:
    """Nav2 TruncatePath: drop end poses nearer than ``distance_m`` to the final pose
    (keeping at least 2); the new last pose faces the final one (yaw 0 if on it)."""
    if len(poses) == 0:
        return poses
    final = poses[-1, :2]
    n = len(poses)
    while math.hypot(*(poses[n - 1, :2] - final)) < distance_m and n > 2:
        n -= 1
    out = poses[:n].copy()
    dx, dy = final - out[-1, :2]
    out[-1, 2] = math.atan2(dy, dx)
    return out


def truncate_path_local(
    poses: FloatArray,
    robot: tuple[float, float, float],
    *,
    begin: int,
    search_end: int,
    distance_forward_m: float,
    distance_backward_m: float,
    angular_distance_weight: float,
) -> tuple[FloatArray, int]:
    """Nav2 TruncatePathLocal on (N, 3) poses: the poses from ``distance_backward_m``
    behind to ``distance_forward_m`` ahead of the pose nearest the robot, searched in
    ``[begin, search_end)``; also returns that nearest index."""
    x, y, yaw = robot
    window = poses[begin:search_end]
    da = angular_distance_weight * np.abs(wrap_angle(window[:, 2] - yaw))
    d = np.sqrt((window[:, 0] - x) ** 2 + (window[:, 1] - y) ** 2 + da**2)
    current = begin + int(np.argmin(d))
    forward = first_after_integrated_distance(poses, current, len(poses), distance_forward_m)
    reverse = poses[current::-1]
    back = first_after_integrated_distance(reverse, 0, len(reverse), distance_backward_m)
    start = 0 if back == len(reverse) else current - back + 1
    return poses[start:forward], current


class TruncatePath(BtNode):
    """Cut ``input_path`` ``distance`` (m) before its end (Nav2 ``TruncatePath``); SUCCESS."""

    PORTS: ClassVar[tuple[Port, ...]] = (
        input_port("input_path", Path, description="original path"),
        output_port("output_path", Path, description="path truncated by distance"),
        input_port("distance", float, default=1.0, description="m, cut before the goal"),
    )

    def update(self) -> Status:
        path: Path = self.get_input("input_path")
        poses = truncate_path(path.poses, float(self.get_input("distance")))
        self.set_output("output_path", Path(path.header, poses))
        return Status.SUCCESS


class TruncatePathLocal(NavLeaf):
    """The part of ``input_path`` around the robot (Nav2 ``TruncatePathLocal``).

    The robot pose is ``pose`` if given, else TF of ``robot_frame`` in the path frame.
    With a finite ``max_robot_pose_search_dist`` the nearest pose is searched from the
    last one found, that far along the path (reset when the path changes).
    SUCCESS with ``output_path``; FAILURE when the robot pose is unknown.
    """

    PORTS: ClassVar[tuple[Port, ...]] = (
        input_port("input_path", Path, description="original path"),
        output_port("output_path", Path, description="path around the robot"),
        input_port("distance_forward", float, default=8.0, description="m ahead"),
        input_port("distance_backward", float, default=4.0, description="m behind"),
        input_port("robot_frame", str, default="base_link", description="robot base frame"),
        input_port("transform_tolerance", float, default=0.2, description="s (TF is exact)"),
        input_port("pose", PoseStamped, default=None, description="robot pose override"),
        input_port("angular_distance_weight", float, default=0.0, description="m per rad"),
        input_port(
            "max_robot_pose_search_dist", float, default=math.inf, description="m, inf = all"
        ),
    )

    def __init__(self, name: str = "") -> None:
        super().__init__(name)
        self._path: Path | None = None
        self._begin = 0

    def update(self) -> Status:
        path: Path = self.get_input("input_path")
        search_m = float(self.get_input("max_robot_pose_search_dist"))
        pruning = math.isfinite(search_m)
        if not pruning or not same_path(path, self._path):
            self._path = path
            self._begin = 0
        pose_msg: PoseStamped | None = self.get_input("pose")
        if pose_msg is not None:
            pose = pose_msg.pose
        else:
            try:
                pose = self.core.tf.lookup(path.header.frame_id, str(self.get_input("robot_frame")))
            except TfError:
                return Status.FAILURE
        poses = path.poses
        if len(poses) == 0:
            self.set_output("output_path", path)
            return Status.SUCCESS
        end = len(poses)
        if pruning:
            end = first_after_integrated_distance(poses, self._begin, len(poses), search_m)
        out, current = truncate_path_local(
            poses,
            (pose.x_m, pose.y_m, pose.yaw_rad),
            begin=self._begin,
            search_end=end,
            distance_forward_m=float(self.get_input("distance_forward")),
            distance_backward_m=float(self.get_input("distance_backward")),
            angular_distance_weight=float(self.get_input("angular_distance_weight")),
        )
        if pruning:
            self._begin = current
        self.set_output("output_path", Path(path.header, out))
        return Status.SUCCESS


def same_path(a: Path | None, b: Path | None) -> bool:
    """Equal paths: same object, or the same frame, stamp and poses."""
    if a is b:
        return True
    if a is None or b is None:
        return False
    return a.header == b.header and np.array_equal(a.poses, b.poses)


class PathLongerOnApproach(BtDecorator):
    """Tick the child when a new path to the same goal is much longer near the goal.

    Nav2 ``PathLongerOnApproach``: with the previous path shorter than ``prox_len``
    (m), a new path (another pose count, same final position) longer than
    ``length_factor`` times it ticks the child and returns its status; otherwise
    SUCCESS. The first path after a goal change never triggers.
    """

    PORTS: ClassVar[tuple[Port, ...]] = (
        input_port("path", Path, description="planned path"),
        input_port("prox_len", float, default=3.0, description="m, goal proximity"),
        input_port("length_factor", float, default=2.0, description="how much longer"),
    )

    def __init__(self, name: str = "") -> None:
        super().__init__(name)
        self._old: FloatArray = np.zeros((0, 3))
        self._first_time = True

    def tick_children(self) -> TickGen:
        new = self.get_input("path").poses
        old = self._old
        if not self._first_time and (
            len(old) == 0 or len(new) == 0 or not np.array_equal(old[-1], new[-1])
        ):
            self._first_time = True
        updated = (
            len(old) != 0
            and len(new) != 0
            and len(new) != len(old)
            and np.array_equal(old[-1, :2], new[-1, :2])
        )
        near = path_length(old) < float(self.get_input("prox_len"))
        longer = path_length(new) > float(self.get_input("length_factor")) * path_length(old)
        if updated and near and longer and not self._first_time:
            child = self.children[0]
            yield from child.tick()
            status: Status = child.status
            if status is not Status.RUNNING:
                self._old = new
            return status
        self._old = new
        self._first_time = False
        return Status.SUCCESS
