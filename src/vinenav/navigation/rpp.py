"""Regulated Pure Pursuit (nav2_regulated_pure_pursuit_controller, Humble).

The controller of the NavBT's ``FollowPath`` (§3.2.3). Per cycle:

1. prune the path to the pose nearest the robot (searched up to
   ``max_robot_pose_search_dist`` along the path), keep the poses from there until the
   first one farther from the robot than half the local costmap's larger side, and
   express them in ``base_link`` (Nav2 ``transformGlobalPlan``; none kept: FAILURE);
2. lookahead ``L`` = ``lookahead_dist``, or speed · ``lookahead_time`` clamped to
   [min, max] when velocity scaled; the carrot is where the path leaves the circle
   of radius ``L`` (interpolated), or the path end;
3. curvature ``κ = 2·y_c / (x_c² + y_c²)`` of the arc through the carrot;
4. rotate in place toward the goal heading when the carrot is within the xy goal
   tolerance, or toward the carrot when its bearing exceeds
   ``rotate_to_heading_min_angle`` (within ``max_angular_accel``, and never faster than
   ``sqrt(2·max_angular_accel·|θ|)``, the speed that can still stop at the heading:
   Humble 1.1.20); otherwise regulate the speed (curvature, cost,
   approach) and command ``ω = v·κ``;
5. project the command forward (up to ``max_allowed_time_to_collision_up_to_carrot``
   and never past the carrot) and refuse it if the footprint meets a lethal cell.

The regulation heuristics are the pure functions below, named after Nav2's.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from vinenav.core.geometry import Pose2D, wrap_angle
from vinenav.core.messages import Twist
from vinenav.navigation.config import RegulatedPurePursuitConfig
from vinenav.navigation.costmap import (
    FREE_SPACE,
    INSCRIBED_INFLATED_OBSTACLE,
    LETHAL_OBSTACLE,
    NO_INFORMATION,
    Costmap2D,
    footprint_cost,
)
from vinenav.navigation.errors import ControllerError, ControllerErrorCode

FloatArray = NDArray[np.float64]


def lookahead_distance(speed_mps: float, config: RegulatedPurePursuitConfig) -> float:
    """Nav2 ``getLookAheadDistance``: fixed, or speed × lookahead_time clamped."""
    if not config.use_velocity_scaled_lookahead_dist:
        return config.lookahead_dist
    scaled = abs(speed_mps) * config.lookahead_time
    return min(max(scaled, config.min_lookahead_dist), config.max_lookahead_dist)


def curvature_constraint(raw_linear_vel: float, curvature: float, min_radius: float) -> float:
    """Slow down on arcs tighter than ``min_radius``: v · (1 − |r − r_min| / r_min)."""
    radius = abs(1.0 / curvature) if curvature != 0.0 else math.inf
    if radius < min_radius:
        return raw_linear_vel * (1.0 - abs(radius - min_radius) / min_radius)
    return raw_linear_vel


def cost_constraint(
    raw_linear_vel: float,
    pose_cost: float,
    inscribed_radius_m: float,
    config: RegulatedPurePursuitConfig,
) -> float:
    """Slow down near obstacles: invert the inflation formula for the obstacle distance.

    ``d = −ln(cost / 252) / k + r_inscribed``; below ``cost_scaling_dist`` the speed
    is scaled by ``cost_scaling_gain · d / cost_scaling_dist``.
    """
    if pose_cost in (NO_INFORMATION, FREE_SPACE) or pose_cost <= 0.0:
        return raw_linear_vel
    ratio = min(pose_cost, INSCRIBED_INFLATED_OBSTACLE - 1) / (INSCRIBED_INFLATED_OBSTACLE - 1)
    distance_m = (-1.0 / config.inflation_cost_scaling_factor) * math.log(ratio)
    distance_m += inscribed_radius_m
    if distance_m < config.cost_scaling_dist:
        return raw_linear_vel * config.cost_scaling_gain * distance_m / config.cost_scaling_dist
    return raw_linear_vel


def approach_velocity_scaling_factor(
    path_in_robot: FloatArray, approach_velocity_scaling_dist: float
) -> float:
    """1 far from the path end; distance-to-end / scaling distance within it."""
    if len(path_in_robot) == 0:
        return 1.0
    xy = path_in_robot[:, :2]
    steps = xy[1:] - xy[:-1]  # np.diff(axis=0), without its wrapping
    remaining = float(np.hypot(steps[:, 0], steps[:, 1]).sum()) if len(steps) else 0.0
    if remaining >= approach_velocity_scaling_dist:
        return 1.0
    last = path_in_robot[-1]
    return math.hypot(float(last[0]), float(last[1])) / max(approach_velocity_scaling_dist, 1e-9)


def apply_approach_velocity_scaling(
    path_in_robot: FloatArray, linear_vel: float, config: RegulatedPurePursuitConfig
) -> float:
    """Scale the speed down to ``min_approach_linear_velocity`` near the path end."""
    factor = approach_velocity_scaling_factor(path_in_robot, config.approach_velocity_scaling_dist)
    approach_vel = linear_vel * factor
    if approach_vel < config.min_approach_linear_velocity:
        approach_vel = config.min_approach_linear_velocity
    return min(linear_vel, approach_vel)


def apply_constraints(
    curvature: float,
    pose_cost: float,
    path_in_robot: FloatArray,
    inscribed_radius_m: float,
    config: RegulatedPurePursuitConfig,
) -> float:
    """Nav2 ``applyConstraints``: min of curvature and cost limits, floored, then approach."""
    linear_vel = config.desired_linear_vel
    curvature_vel = linear_vel
    cost_vel = linear_vel
    if config.use_regulated_linear_velocity_scaling:
        curvature_vel = curvature_constraint(
            linear_vel, curvature, config.regulated_linear_scaling_min_radius
        )
    if config.use_cost_regulated_linear_velocity_scaling:
        cost_vel = cost_constraint(linear_vel, pose_cost, inscribed_radius_m, config)
    linear_vel = min(curvature_vel, cost_vel)
    linear_vel = max(linear_vel, config.regulated_linear_scaling_min_speed)
    linear_vel = apply_approach_velocity_scaling(path_in_robot, linear_vel, config)
    return min(max(linear_vel, 0.0), config.desired_linear_vel)


def rotate_to_heading(
    angle_to_path_rad: float,
    current_angular_vel_radps: float,
    control_duration_s: float,
    config: RegulatedPurePursuitConfig,
) -> float:
    """Angular speed toward ``angle_to_path_rad``, within ``max_angular_accel``, slowed to
    ``sqrt(2·max_angular_accel·|θ|)`` so that it can stop at the heading (Humble 1.1.20)."""
    sign = 1.0 if angle_to_path_rad > 0.0 else -1.0
    angular_vel = sign * config.rotate_to_heading_angular_vel
    dw = config.max_angular_accel * control_duration_s
    angular_vel = min(
        max(angular_vel, current_angular_vel_radps - dw), current_angular_vel_radps + dw
    )
    max_vel_to_stop = math.sqrt(2.0 * config.max_angular_accel * abs(angle_to_path_rad))
    if abs(angular_vel) > max_vel_to_stop:
        angular_vel = sign * max_vel_to_stop
    return angular_vel


def lookahead_point(path_in_robot: FloatArray, lookahead_m: float) -> FloatArray:
    """Carrot (x, y, yaw) in ``base_link``: the path's exit from the lookahead circle.

    Interpolated on the segment that crosses the circle (Nav2 ``use_interpolation``);
    the path end when the whole path lies inside the circle.
    """
    dist = np.hypot(path_in_robot[:, 0], path_in_robot[:, 1])
    beyond = np.flatnonzero(dist >= lookahead_m)
    if len(beyond) == 0 or beyond[0] == 0:
        out: FloatArray = path_in_robot[-1 if len(beyond) == 0 else 0].copy()
        return out
    i = int(beyond[0])
    p, q = path_in_robot[i - 1, :2], path_in_robot[i, :2]
    d = q - p
    a = float(d @ d)
    b = 2.0 * float(p @ d)
    c = float(p @ p) - lookahead_m**2
    disc = max(b * b - 4.0 * a * c, 0.0)
    t = (-b + math.sqrt(disc)) / (2.0 * a) if a > 0.0 else 1.0
    t = min(max(t, 0.0), 1.0)
    xy = p + t * d
    return np.array([xy[0], xy[1], path_in_robot[i, 2]])


def prune_path(path: FloatArray, robot: Pose2D, search_dist_m: float) -> tuple[FloatArray, int]:
    """Index of the pose nearest the robot within ``search_dist_m`` of path length."""
    if len(path) == 0:
        return path, 0
    # The arc length is non-decreasing: a prefix whose length passes the search
    # distance holds the whole window (cumsum is sequential, so the same values).
    n = min(len(path), 128)
    while True:
        head = path[:n, :2]
        d = head[1:] - head[:-1]  # np.diff(axis=0); empty for a single pose
        steps = np.hypot(d[:, 0], d[:, 1])
        along = np.concatenate([[0.0], np.cumsum(steps)])
        if n == len(path) or along[-1] > search_dist_m:
            break
        n = min(len(path), 4 * n)
    window = np.flatnonzero(along <= search_dist_m)
    candidates = path[window]
    d = np.hypot(candidates[:, 0] - robot.x_m, candidates[:, 1] - robot.y_m)
    nearest = int(window[int(np.argmin(d))])
    return path[nearest:], nearest


def costmap_max_extent_m(costmap: Costmap2D) -> float:
    """Half the larger side of the costmap (Nav2 ``getCostmapMaxExtent``), m."""
    return max(costmap.size_x, costmap.size_y) * costmap.resolution_m / 2.0


def transform_global_plan(
    path: FloatArray, robot: Pose2D, *, search_dist_m: float, max_extent_m: float
) -> tuple[FloatArray, FloatArray]:
    """Nav2 ``transformGlobalPlan``: ``(pruned path, local plan in base_link)``.

    The pruned path starts at the pose nearest the robot (within ``search_dist_m``
    along the path); the local plan holds its poses up to, not including, the first
    one farther than ``max_extent_m`` from the robot.

    Raises:
        ControllerError: INVALID_PATH when the path is empty or no pose is inside.
    """
    if len(path) == 0:
        raise ControllerError(ControllerErrorCode.INVALID_PATH, "Received plan with zero length")
    pruned, _ = prune_path(path, robot, search_dist_m)
    end = _first_farther(pruned, robot, max_extent_m)
    if end == 0:
        raise ControllerError(ControllerErrorCode.INVALID_PATH, "Resulting plan has 0 poses in it.")
    return pruned, to_robot_frame(pruned[:end], robot)


def _first_farther(path: FloatArray, robot: Pose2D, distance_m: float) -> int:
    """Index of the first pose farther than ``distance_m`` from the robot (len if none).

    Read in growing prefixes: a long plan's first pose outside the local costmap is
    usually among its first hundred.
    """
    start, n = 0, 128
    while start < len(path):
        head = path[start : start + n]
        outside = np.flatnonzero(
            np.hypot(head[:, 0] - robot.x_m, head[:, 1] - robot.y_m) > distance_m
        )
        if len(outside):
            return start + int(outside[0])
        start, n = start + n, 4 * n
    return len(path)


def to_robot_frame(path: FloatArray, robot: Pose2D) -> FloatArray:
    """(M, 3) poses of the path frame expressed in ``base_link``."""
    inv = robot.inverse()
    out = inv.transform_points(path[:, :2])
    yaw = wrap_angle(path[:, 2] - robot.yaw_rad)
    return np.column_stack([out, yaw])


def projected_poses(
    robot: Pose2D,
    linear_vel: float,
    angular_vel: float,
    carrot_dist_m: float,
    *,
    resolution_m: float,
    max_time_s: float,
) -> FloatArray:
    """Poses along the commanded arc, one per cell of travel (Nav2 ``isCollisionImminent``)."""
    if abs(linear_vel) < 0.01 and abs(angular_vel) > 0.01:
        dt = resolution_m / abs(angular_vel)
    else:
        dt = resolution_m / max(abs(linear_vel), 1e-3)
    n = max(1, math.ceil(max_time_s / dt))
    t = dt * np.arange(1, n + 1, dtype=np.float64)
    theta = robot.yaw_rad + angular_vel * t
    if abs(angular_vel) > 1e-9:
        r = linear_vel / angular_vel
        x = robot.x_m + r * (np.sin(theta) - math.sin(robot.yaw_rad))
        y = robot.y_m - r * (np.cos(theta) - math.cos(robot.yaw_rad))
    else:
        x = robot.x_m + linear_vel * t * math.cos(robot.yaw_rad)
        y = robot.y_m + linear_vel * t * math.sin(robot.yaw_rad)
    travelled = np.hypot(x - robot.x_m, y - robot.y_m)
    keep = travelled <= carrot_dist_m
    keep[0] = True
    return np.column_stack([x[keep], y[keep], theta[keep]])


def is_collision_imminent(
    costmap: Costmap2D,
    outline_m: FloatArray,
    robot: Pose2D,
    linear_vel: float,
    angular_vel: float,
    carrot_dist_m: float,
    max_time_s: float,
) -> bool:
    """True if the footprint is lethal now or along the projected command."""
    now = np.array([[robot.x_m, robot.y_m, robot.yaw_rad]])
    poses = projected_poses(
        robot,
        linear_vel,
        angular_vel,
        carrot_dist_m,
        resolution_m=costmap.resolution_m,
        max_time_s=max_time_s,
    )
    # The pose now and the projected ones, checked in one pass.
    return bool(_in_collision(costmap, outline_m, np.concatenate([now, poses])).any())


def _in_collision(
    costmap: Costmap2D, outline_m: FloatArray, poses: FloatArray
) -> NDArray[np.bool_]:
    cost = footprint_cost(costmap, outline_m, poses)
    # Outside the rolling window is unknown: not a collision (track_unknown_space false).
    out: NDArray[np.bool_] = (cost >= LETHAL_OBSTACLE) & (cost != NO_INFORMATION)
    return out


class RegulatedPurePursuit:
    """The controller's state: the pruned path and the config; see the module docstring."""

    def __init__(self, config: RegulatedPurePursuitConfig, *, xy_goal_tolerance_m: float) -> None:
        self.config = config
        self.goal_dist_tol_m = xy_goal_tolerance_m
        self.path: FloatArray = np.zeros((0, 3))
        self.last_carrot: FloatArray = np.zeros(3)

    def set_plan(self, path: FloatArray) -> None:
        """Follow a new (M, 3) path, in the frame of the robot pose given to compute."""
        if len(path) == 0:
            raise ControllerError(ControllerErrorCode.INVALID_PATH, "the path is empty")
        self.path = np.asarray(path, dtype=np.float64).copy()

    def compute_velocity_commands(
        self,
        robot_in_path: Pose2D,
        robot_in_costmap: Pose2D,
        speed: Twist,
        costmap: Costmap2D,
        *,
        outline_m: FloatArray,
        inscribed_radius_m: float,
        control_duration_s: float,
    ) -> Twist:
        """One control cycle; raises ControllerError: NO_VALID_CONTROL before a collision,
        INVALID_PATH when no pose of the path lies within the costmap's extent."""
        cfg = self.config
        if len(self.path) == 0:
            raise ControllerError(ControllerErrorCode.INVALID_PATH, "no path to follow")
        self.path, local = transform_global_plan(
            self.path,
            robot_in_path,
            search_dist_m=cfg.max_robot_pose_search_dist,
            max_extent_m=costmap_max_extent_m(costmap),
        )
        lookahead = lookahead_distance(speed.linear_x_mps, cfg)
        carrot = lookahead_point(local, lookahead)
        self.last_carrot = carrot
        carrot_dist2 = float(carrot[0] ** 2 + carrot[1] ** 2)
        curvature = 2.0 * float(carrot[1]) / carrot_dist2 if carrot_dist2 > 0.001 else 0.0
        angle_to_carrot = math.atan2(float(carrot[1]), float(carrot[0]))
        linear_vel = 0.0
        if cfg.use_rotate_to_heading and math.sqrt(carrot_dist2) < self.goal_dist_tol_m:
            angle_to_goal = float(local[-1, 2])
            angular_vel = rotate_to_heading(
                angle_to_goal, speed.angular_z_radps, control_duration_s, cfg
            )
        elif cfg.use_rotate_to_heading and abs(angle_to_carrot) > cfg.rotate_to_heading_min_angle:
            angular_vel = rotate_to_heading(
                angle_to_carrot, speed.angular_z_radps, control_duration_s, cfg
            )
        else:
            pose_cost = float(costmap.cost_at_point(robot_in_costmap.x_m, robot_in_costmap.y_m))
            linear_vel = apply_constraints(curvature, pose_cost, local, inscribed_radius_m, cfg)
            angular_vel = linear_vel * curvature
        if cfg.use_collision_detection and is_collision_imminent(
            costmap,
            outline_m,
            robot_in_costmap,
            linear_vel,
            angular_vel,
            math.sqrt(carrot_dist2),
            cfg.max_allowed_time_to_collision_up_to_carrot,
        ):
            raise ControllerError(
                ControllerErrorCode.NO_VALID_CONTROL,
                "RegulatedPurePursuitController detected collision ahead",
            )
        return Twist(linear_x_mps=linear_vel, angular_z_radps=angular_vel)
