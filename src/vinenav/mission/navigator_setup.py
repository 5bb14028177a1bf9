"""The navigator, turns and row-line pipeline as a mission runs them.

The mission's parameters (:class:`~vinenav.mission.config.MissionConfig`) applied to
the components' defaults (docs/decisions.md, "The thesis mission"): the row
navigator's costmaps, goal checker and RPP speed (:func:`row_navigator_config`,
:func:`speed_controller`), the headland turns' service (:func:`turn_plan`) and the
perception config of the main trees (:func:`mission_perception_config`). Used by the
simulated mission (:mod:`vinenav.mission.stack`) and by the stack on a robot
(:mod:`vinenav.bridge.drive`).
"""

from __future__ import annotations

from vinenav.behaviors.turns import TurnPlan
from vinenav.mission.config import MissionConfig
from vinenav.navigation import NavigatorConfig
from vinenav.navigation.config import RegulatedPurePursuitConfig
from vinenav.perception import PerceptionConfig


def row_navigator_config(
    mc: MissionConfig, window: dict[str, float], speed_mps: float | None = None
) -> NavigatorConfig:
    """The navigator's parameters for driving vine rows, on the planner grid ``window``.

    The global costmap's inflation (``row_inflation_radius_m``) reaches the middle of
    the row, so the corridor's cost valley is its centre line and the planner's path
    (hence the robot) follows it; with the default radius the middle ±0.35 m costs
    nothing, and a path to an in-row goal runs straight and jogs sideways only at its
    end, which the robot — whose goal moves ahead with it — never reaches. The goal
    checker's heading tolerance is ``row_entry_yaw_tolerance_rad`` (Nav2: 0.25): the
    robot enters the next row aligned, so the walls lie one on each side of it (a
    wall crossing the robot's heading inside the box filter cannot be clustered,
    §3.2.2). The local costmap expects a scan every ``scan_timeout_s`` (the
    controller waits, the robot stopped, when the LiDAR falls silent). ``window``
    holds the global costmap's ``width_m``, ``height_m``,
    ``origin_x_m``, ``origin_y_m`` and ``resolution_m``; ``speed_mps`` (None: the
    navigator default) is RPP's desired speed.
    """
    cfg = NavigatorConfig()
    inflation = cfg.global_costmap.inflation_layer.model_copy(
        update={
            "inflation_radius_m": mc.row_inflation_radius_m,
            "cost_scaling_factor": mc.row_cost_scaling_factor,
        }
    )
    checker = cfg.goal_checker.model_copy(
        update={"yaw_goal_tolerance": mc.row_entry_yaw_tolerance_rad}
    )
    local = cfg.local_costmap
    scans = local.obstacle_layer.model_copy(update={"expected_update_rate": mc.scan_timeout_s})
    cfg = cfg.model_copy(
        update={
            "global_costmap": cfg.global_costmap.model_copy(
                update={"inflation_layer": inflation, **window}
            ),
            "local_costmap": local.model_copy(update={"obstacle_layer": scans}),
            "goal_checker": checker,
        }
    )
    speed = cfg.controller.desired_linear_vel if speed_mps is None else speed_mps
    return cfg.model_copy(update={"controller": speed_controller(cfg.controller, mc, speed)})


def speed_controller(
    rpp: RegulatedPurePursuitConfig, mc: MissionConfig, speed_mps: float
) -> RegulatedPurePursuitConfig:
    """RPP at the commanded ``speed_mps``, its look-ahead and slow-down from that speed.

    The look-ahead is ``speed × lookahead_time_s`` within [``lookahead_min_m``,
    ``lookahead_max_m``], velocity-scaled (Nav2 ``use_velocity_scaled_lookahead_dist``)
    once that exceeds the minimum, else fixed at the minimum (0.6 m at the default
    0.5 m/s, Nav2's fixed value: the thesis runs are unchanged). The curvature
    slow-down's radius is speed²/``lateral_accel_mps2`` (never below Nav2's 0.9 m):
    the robot slows as the carrot enters an arc tighter than it can take at that
    speed, i.e. before and in the headland turn (:class:`~vinenav.behaviors.turns.TurnConfig`).
    """
    turns = mc.turns
    update: dict[str, object] = {
        "desired_linear_vel": speed_mps,
        "regulated_linear_scaling_min_radius": turns.min_turn_radius_m(speed_mps),
        "lookahead_dist": turns.lookahead_min_m,
        "min_lookahead_dist": turns.lookahead_min_m,
        "max_lookahead_dist": turns.lookahead_max_m,
        "lookahead_time": turns.lookahead_time_s,
        "use_velocity_scaled_lookahead_dist": speed_mps * turns.lookahead_time_s
        > turns.lookahead_min_m + 1e-9,
    }
    return rpp.model_copy(update=update)


def turn_plan(mc: MissionConfig, headland_m: float | None, navigator: NavigatorConfig) -> TurnPlan:
    """The turns' service: the field's headland (the user's field, as the waypoints
    are; None: unknown), the commanded speed and the footprint's half width."""
    half_width = max(abs(y) for _x, y in navigator.local_costmap.footprint)
    return TurnPlan(
        config=mc.turns,
        headland_m=headland_m,
        speed_mps=navigator.controller.desired_linear_vel,
        half_width_m=half_width,
    )


def mission_perception_config(config: MissionConfig | None = None) -> PerceptionConfig:
    """The row-line pipeline as the main trees run it (docs/decisions.md).

    The §3.4.4 slope-deviation test must hold for ``end_of_row_deviation_scans``
    consecutive scans (1 s at 10 Hz): a robot pushed off its heading in the row
    (teleop, a misaligned start beside a wall) loses a wall for a few scans without
    being at the end of the row; the x_max test still ends a row on time.
    """
    mc = config or MissionConfig()
    default = PerceptionConfig()
    end = default.end_of_row.model_copy(
        update={
            "deviation_scans": mc.end_of_row_deviation_scans,
            "missing_line_is_deviation": mc.missing_line_is_deviation,
            "near_x_end": not mc.headland_end_of_row,
            "headland": mc.headland_end_of_row,
        }
    )
    return default.model_copy(
        update={
            "end_of_row": end,
            "wall_gate_m": mc.wall_gate_m,
            "side_split_fallback": mc.side_split_fallback,
            "corridor_box_ratio": mc.corridor_box_ratio,
        }
    )
