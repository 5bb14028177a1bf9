"""Navigator parameters: Nav2 Humble names and defaults (§3.2.3, Table 2.2).

One model per Nav2 server or plugin, nested in :class:`NavigatorConfig`. Field names
are the Nav2 parameter names with an SI suffix where Nav2 leaves the unit implicit
(``inflation_radius`` → ``inflation_radius_m``). Defaults are Nav2 Humble's, except
where the thesis' Jackal configuration fixes them (inflation radius 0.8 m and cost
scaling 4.0, the footprint of DESIGN.md §4); those fields say so.
"""

from __future__ import annotations

import math

from pydantic import Field, field_validator, model_validator

from vinenav.io.config import ConfigError, ConfigModel

#: Nav2 footprint of the Jackal (DESIGN.md §4): ±0.254 m × ±0.2159 m around base_link.
JACKAL_FOOTPRINT: tuple[tuple[float, float], ...] = (
    (0.254, 0.2159),
    (0.254, -0.2159),
    (-0.254, -0.2159),
    (-0.254, 0.2159),
)


class InflationConfig(ConfigModel):
    """nav2_costmap_2d InflationLayer."""

    enabled: bool = Field(True, description="inflate lethal cells (InflationLayer)")
    inflation_radius_m: float = Field(
        0.8, gt=0.0, le=10.0, description="m, cost reaches 0 beyond it (Jackal config; Nav2 0.55)"
    )
    cost_scaling_factor: float = Field(
        4.0,
        gt=0.0,
        le=100.0,
        description="1/m, k of 252·exp(−k(d − r_inscribed)) (Jackal config; Nav2 10.0)",
    )


class ObstacleLayerConfig(ConfigModel):
    """nav2_costmap_2d ObstacleLayer fed by the LaserScan ``/scan``."""

    enabled: bool = Field(True, description="use the LiDAR observation source")
    topic: str = Field("/scan", description="LaserScan topic of the observation source")
    obstacle_max_range_m: float = Field(
        2.5, gt=0.0, le=100.0, description="m, returns farther than this are not marked (Nav2)"
    )
    obstacle_min_range_m: float = Field(
        0.0, ge=0.0, le=100.0, description="m, returns nearer than this are not marked (Nav2)"
    )
    raytrace_max_range_m: float = Field(
        3.0, gt=0.0, le=100.0, description="m, free space is cleared up to this range (Nav2)"
    )
    raytrace_min_range_m: float = Field(
        0.0, ge=0.0, le=100.0, description="m, clearing starts at this range (Nav2)"
    )
    inf_is_valid: bool = Field(
        True,
        description="a beam without return (inf) clears up to raytrace_max_range "
        "(Nav2 default false; true so removed obstacles in open ground clear)",
    )
    clearing: bool = Field(True, description="ray-trace free space along the beams")
    marking: bool = Field(True, description="mark returns as lethal obstacles")
    expected_update_rate: float = Field(
        0.0,
        ge=0.0,
        le=60.0,
        description="s, the costmap is not current when its last scan is older than this "
        "(or after a whole clearing, until its next update) and the controller (local) "
        "or the planner (global) then waits, the robot stopped (Nav2 observation source "
        "expected_update_rate, costmap isCurrent); 0 = any time between scans (Nav2)",
    )

    @model_validator(mode="after")
    def _check_ranges(self) -> ObstacleLayerConfig:
        if not self.obstacle_min_range_m < self.obstacle_max_range_m:
            raise ValueError("obstacle_min_range_m must be < obstacle_max_range_m")
        if not self.raytrace_min_range_m < self.raytrace_max_range_m:
            raise ValueError("raytrace_min_range_m must be < raytrace_max_range_m")
        return self


class PointCloudLayerConfig(ConfigModel):
    """The artificial row walls (§3.2.2, Fig. 3.4) as an obstacle source.

    Each cloud replaces the previous one: the walls are re-computed from the
    averaged row lines at every scan, so old walls must not linger.
    """

    enabled: bool = Field(True, description="use the artificial wall point cloud")
    topic: str = Field("/row_walls", description="PointCloud2 topic of the wall points (§3.2.2)")
    obstacle_max_range_m: float = Field(
        30.0, gt=0.0, le=1000.0, description="m, wall points farther from the robot are ignored"
    )
    min_obstacle_height_m: float = Field(
        -1.0, ge=-100.0, le=100.0, description="m, points below this z are ignored (Nav2)"
    )
    max_obstacle_height_m: float = Field(
        2.0, ge=-100.0, le=100.0, description="m, points above this z are ignored (Nav2)"
    )


class CostmapConfig(ConfigModel):
    """One nav2_costmap_2d Costmap2DROS (local or global)."""

    global_frame: str = Field("odom", description="frame of the grid (Nav2 local: odom)")
    rolling_window: bool = Field(True, description="the grid follows the robot (local costmap)")
    recentre_within_m: float = Field(
        0.0,
        ge=0.0,
        le=1000.0,
        description="m, a fixed grid recentres on the robot when it comes this near an edge "
        "(0 = never: a static map)",
    )
    width_m: float = Field(6.0, gt=0.0, le=2000.0, description="m, grid size along x")
    height_m: float = Field(6.0, gt=0.0, le=2000.0, description="m, grid size along y")
    resolution_m: float = Field(0.05, gt=0.0, le=1.0, description="m per cell (Nav2 0.05)")
    origin_x_m: float = Field(
        0.0, ge=-1e6, le=1e6, description="m, x of the lower-left corner (fixed grids only)"
    )
    origin_y_m: float = Field(
        0.0, ge=-1e6, le=1e6, description="m, y of the lower-left corner (fixed grids only)"
    )
    update_frequency_hz: float = Field(
        10.0,
        gt=0.0,
        le=100.0,
        description="Hz, map updates (local: every 10 Hz scan; Nav2 local 5, global 1)",
    )
    footprint: tuple[tuple[float, float], ...] = Field(
        JACKAL_FOOTPRINT, description="m, robot outline in base_link (DESIGN.md §4)"
    )
    obstacle_layer: ObstacleLayerConfig = Field(default_factory=ObstacleLayerConfig)
    point_cloud_layer: PointCloudLayerConfig = Field(default_factory=PointCloudLayerConfig)
    inflation_layer: InflationConfig = Field(default_factory=InflationConfig)

    @field_validator("footprint")
    @classmethod
    def _check_footprint(
        cls, value: tuple[tuple[float, float], ...]
    ) -> tuple[tuple[float, float], ...]:
        if len(value) < 3:
            raise ValueError("footprint needs at least 3 points")
        return value

    @model_validator(mode="after")
    def _check_size(self) -> CostmapConfig:
        if self.width_m < 2 * self.resolution_m or self.height_m < 2 * self.resolution_m:
            raise ValueError("width_m and height_m must span at least two cells")
        return self


def _global_costmap() -> CostmapConfig:
    return CostmapConfig(
        global_frame="map",
        rolling_window=False,
        width_m=60.0,
        height_m=60.0,
        origin_x_m=-20.0,
        origin_y_m=-30.0,
        update_frequency_hz=1.0,
    )


class PlannerConfig(ConfigModel):
    """nav2_smac_planner SmacPlanner2D (planner_server ``GridBased``)."""

    planner_id: str = Field("GridBased", description="name the NavBT selects it by")
    cost_travel_multiplier: float = Field(
        2.0, ge=0.0, le=100.0, description="w of step + w·cost/252 (Smac2D, Humble 2.0)"
    )
    allow_unknown: bool = Field(True, description="plan through unknown cells (Smac2D)")
    max_iterations: int = Field(
        1_000_000,
        ge=1,
        le=100_000_000,
        description="search budget in cells per leg; beyond it the leg times out (Smac2D)",
    )
    window_margin_m: float = Field(
        0.75,
        gt=0.0,
        le=100.0,
        description="m, each leg is searched in its start/goal box grown by this (then 4x, "
        "then the whole map)",
    )
    downsample_step_m: float = Field(
        0.1, ge=0.0, le=2.0, description="m, spacing of the returned path poses (0: every cell)"
    )
    smooth_w_smooth: float = Field(
        0.3, ge=0.0, le=1.0, description="Smac smoother w_smooth (Humble 0.3)"
    )
    smooth_w_data: float = Field(0.2, ge=0.0, le=1.0, description="Smac smoother w_data")
    smooth_path: bool = Field(
        True, description="smooth each leg (the converged Smac smoother, endpoints fixed)"
    )


class SmootherConfig(ConfigModel):
    """nav2_smoother smoother_server with its SimpleSmoother plugin (``SmoothPath``)."""

    smoother_id: str = Field("simple_smoother", description="name SmoothPath selects it by")
    w_smooth: float = Field(
        0.3, gt=0.0, le=1.0, description="weight of smoothness (SimpleSmoother, Humble 0.3)"
    )
    w_data: float = Field(
        0.2, gt=0.0, le=1.0, description="weight of staying on the path (Humble 0.2)"
    )


class RegulatedPurePursuitConfig(ConfigModel):
    """nav2_regulated_pure_pursuit_controller (Humble), controller ``FollowPath``."""

    controller_id: str = Field("FollowPath", description="name the NavBT selects it by")
    desired_linear_vel: float = Field(
        0.5, gt=0.0, le=2.0, description="m/s, cruise speed (Humble 0.5; Jackal max 2.0)"
    )
    lookahead_dist: float = Field(0.6, gt=0.0, le=10.0, description="m, fixed lookahead")
    min_lookahead_dist: float = Field(0.3, gt=0.0, le=10.0, description="m, lookahead floor")
    max_lookahead_dist: float = Field(0.9, gt=0.0, le=10.0, description="m, lookahead ceiling")
    lookahead_time: float = Field(
        1.5, gt=0.0, le=10.0, description="s, speed × this = scaled lookahead"
    )
    use_velocity_scaled_lookahead_dist: bool = Field(
        False, description="lookahead = speed·lookahead_time clamped to [min, max] (Humble false)"
    )
    rotate_to_heading_angular_vel: float = Field(
        1.8, gt=0.0, le=4.0, description="rad/s, in-place rotation speed"
    )
    transform_tolerance: float = Field(
        0.1,
        ge=0.0,
        le=10.0,
        description="s, the robot pose is lost when its TF is older (Nav2 getCurrentPose)",
    )
    min_approach_linear_velocity: float = Field(
        0.05, ge=0.0, le=2.0, description="m/s, speed floor while approaching the goal"
    )
    approach_velocity_scaling_dist: float = Field(
        0.6, ge=0.0, le=10.0, description="m, start slowing this far from the path end"
    )
    use_collision_detection: bool = Field(True, description="check the projected trajectory")
    max_allowed_time_to_collision_up_to_carrot: float = Field(
        1.0, gt=0.0, le=10.0, description="s, how far ahead the trajectory is checked"
    )
    use_regulated_linear_velocity_scaling: bool = Field(
        True, description="slow down on tight curvature"
    )
    use_cost_regulated_linear_velocity_scaling: bool = Field(
        True, description="slow down near obstacles (costmap cost)"
    )
    regulated_linear_scaling_min_radius: float = Field(
        0.9, gt=0.0, le=10.0, description="m, curvature radius below which speed is scaled"
    )
    regulated_linear_scaling_min_speed: float = Field(
        0.25, ge=0.0, le=2.0, description="m/s, regulation never goes below this"
    )
    cost_scaling_dist: float = Field(
        0.6, gt=0.0, le=10.0, description="m, obstacle distance below which speed is scaled"
    )
    cost_scaling_gain: float = Field(1.0, ge=0.0, le=10.0, description="gain of the cost scaling")
    inflation_cost_scaling_factor: float = Field(
        4.0,
        gt=0.0,
        le=100.0,
        description="1/m, must equal the inflation layer's cost_scaling_factor",
    )
    use_rotate_to_heading: bool = Field(True, description="rotate in place to path or goal")
    rotate_to_heading_min_angle: float = Field(
        0.785, gt=0.0, le=3.1416, description="rad, path angle beyond which to rotate in place"
    )
    max_angular_accel: float = Field(
        3.2, gt=0.0, le=100.0, description="rad/s², while rotating to heading"
    )
    max_robot_pose_search_dist: float = Field(
        3.0, gt=0.0, le=100.0, description="m, how far along the path the robot is searched"
    )

    @model_validator(mode="after")
    def _check_lookahead(self) -> RegulatedPurePursuitConfig:
        if not self.min_lookahead_dist <= self.max_lookahead_dist:
            raise ValueError("min_lookahead_dist must be <= max_lookahead_dist")
        return self


class GoalCheckerConfig(ConfigModel):
    """nav2_controller SimpleGoalChecker."""

    goal_checker_id: str = Field(
        "general_goal_checker", description="name FollowPath's goal_checker_id selects it by"
    )
    xy_goal_tolerance: float = Field(0.25, gt=0.0, le=10.0, description="m (Humble 0.25)")
    yaw_goal_tolerance: float = Field(0.25, gt=0.0, le=3.1416, description="rad (Humble 0.25)")
    stateful: bool = Field(True, description="once within xy, only yaw is checked (Humble true)")


class ProgressCheckerConfig(ConfigModel):
    """nav2_controller SimpleProgressChecker (also the window of ``IsStuck``)."""

    required_movement_radius: float = Field(
        0.5, gt=0.0, le=10.0, description="m, move at least this far ..."
    )
    movement_time_allowance: float = Field(
        10.0, gt=0.0, le=1000.0, description="s, ... within this long"
    )


class BehaviorConfig(ConfigModel):
    """nav2_behaviors behavior_server (Spin, BackUp, DriveOnHeading, Wait)."""

    cycle_frequency_hz: float = Field(
        10.0, gt=0.0, le=100.0, description="Hz, step of the behaviors' collision projection"
    )
    simulate_ahead_time: float = Field(
        2.0, gt=0.0, le=10.0, description="s, collision look-ahead of the behaviors"
    )
    max_rotational_vel: float = Field(1.0, gt=0.0, le=4.0, description="rad/s, Spin ceiling")
    min_rotational_vel: float = Field(0.4, gt=0.0, le=4.0, description="rad/s, Spin floor")
    rotational_acc_lim: float = Field(3.2, gt=0.0, le=100.0, description="rad/s², Spin")
    projection_time: float = Field(
        1.0, gt=0.0, le=10.0, description="s, AssistedTeleop collision look-ahead (Humble 1.0)"
    )
    simulation_time_step: float = Field(
        0.1, gt=0.0, le=1.0, description="s, AssistedTeleop projection step (Humble 0.1)"
    )

    @model_validator(mode="after")
    def _check_rot(self) -> BehaviorConfig:
        if not self.min_rotational_vel <= self.max_rotational_vel:
            raise ValueError("min_rotational_vel must be <= max_rotational_vel")
        return self


class NavigatorConfig(ConfigModel):
    """The whole navigator: costmaps, planner, controller, checkers, behaviors, BT."""

    robot_base_frame: str = Field("base_link", description="robot frame (Nav2)")
    controller_frequency: float = Field(
        20.0, gt=0.0, le=200.0, description="Hz, NavBT tick and controller rate (Nav2 20)"
    )
    local_costmap: CostmapConfig = Field(default_factory=CostmapConfig)
    global_costmap: CostmapConfig = Field(default_factory=_global_costmap)
    planner: PlannerConfig = Field(default_factory=PlannerConfig)
    controller: RegulatedPurePursuitConfig = Field(default_factory=RegulatedPurePursuitConfig)
    goal_checker: GoalCheckerConfig = Field(default_factory=GoalCheckerConfig)
    progress_checker: ProgressCheckerConfig = Field(default_factory=ProgressCheckerConfig)
    behaviors: BehaviorConfig = Field(default_factory=BehaviorConfig)
    smoother: SmootherConfig = Field(default_factory=SmootherConfig)
    goal_reached_tol: float = Field(
        0.25, gt=0.0, le=10.0, description="m, GoalReached's distance (bt_navigator, Humble)"
    )

    def with_global_bounds(
        self, bounds: tuple[float, float, float, float], *, margin_m: float = 8.0
    ) -> NavigatorConfig:
        """A copy whose global costmap covers ``(xmin, ymin, xmax, ymax)`` plus a margin."""
        xmin, ymin, xmax, ymax = bounds
        if not (xmin < xmax and ymin < ymax and margin_m >= 0.0):
            raise ConfigError(f"global costmap: bad bounds {bounds} or margin {margin_m}")
        res = self.global_costmap.resolution_m
        ox = math.floor((xmin - margin_m) / res) * res
        oy = math.floor((ymin - margin_m) / res) * res
        costmap = self.global_costmap.model_copy(
            update={
                "origin_x_m": ox,
                "origin_y_m": oy,
                "width_m": math.ceil((xmax + margin_m - ox) / res) * res,
                "height_m": math.ceil((ymax + margin_m - oy) / res) * res,
            }
        )
        return self.model_copy(update={"global_costmap": costmap})

    default_nav_through_poses_bt_xml: str = Field(
        "",
        description="path of the default NavBT; empty = the packaged "
        "trees/nav_through_poses.xml (§3.2.3, Fig. 3.5)",
    )
    default_nav_to_pose_bt_xml: str = Field(
        "",
        description="path of the default NavigateToPose tree; empty = Nav2's packaged "
        "trees/navigate_to_pose_w_replanning_and_recovery.xml",
    )
