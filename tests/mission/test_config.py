"""MissionConfig: validation, and every field reaching the component it tunes."""

from __future__ import annotations

import pytest

from vinenav.io.config import ConfigError, parse_config
from vinenav.mission.config import MissionConfig
from vinenav.mission.navigator_setup import mission_perception_config
from vinenav.mission.spec import MissionSpec
from vinenav.mission.stack import (
    global_window,
    load_mission_world,
    navigator_config,
)


@pytest.mark.parametrize(
    "data",
    [
        {"main_bt_rate_hz": 0.0},
        {"row_inflation_radius_m": -1.0},
        {"end_of_row_deviation_scans": 0},
        {"fine_resolution_m": 0.2, "coarse_resolution_m": 0.1},
        {"gnss_degraded": {"canopy_std_min_m": 2.0, "canopy_std_max_m": 1.0}},
        {"unknown_knob": 1.0},
    ],
)
def test_bad_values_raise(data: dict[str, object]) -> None:
    with pytest.raises(ConfigError):
        parse_config(MissionConfig, data, source="test")


def test_defaults_are_the_thesis_mission() -> None:
    cfg = MissionConfig()
    assert cfg.main_bt_rate_hz == 10.0  # §4.2.2
    assert cfg.budget_s(3, 20.0) == 600.0
    assert cfg.budget_s(10, 100.0) == 10_000.0


def test_config_reaches_navigator_and_perception() -> None:
    cfg = MissionConfig(
        row_inflation_radius_m=1.2,
        row_cost_scaling_factor=4.0,
        row_entry_yaw_tolerance_rad=0.2,
        end_of_row_deviation_scans=5,
        missing_line_is_deviation=True,
    )
    spec = MissionSpec(config=cfg)
    world = load_mission_world(spec)
    nav = navigator_config(spec, world)
    inflation = nav.global_costmap.inflation_layer
    assert (inflation.inflation_radius_m, inflation.cost_scaling_factor) == (1.2, 4.0)
    assert nav.goal_checker.yaw_goal_tolerance == 0.2
    end = mission_perception_config(cfg).end_of_row
    assert (end.deviation_scans, end.missing_line_is_deviation) == (5, True)


def test_planner_grid_resolution_rule() -> None:
    spec = MissionSpec()
    world = load_mission_world(spec)
    fine = global_window(world, "lidar", MissionConfig())
    assert fine["resolution_m"] == 0.05
    assert fine["width_m"] <= 64.0
    assert fine["origin_x_m"] == -fine["width_m"] / 2.0  # lidar: centred on odom's origin
    coarse = global_window(world, "lidar", MissionConfig(fine_grid_max_side_m=10.0))
    assert coarse["resolution_m"] == 0.1
    wider = global_window(world, "lidar", MissionConfig(global_margin_m=10.0))
    assert wider["width_m"] == fine["width_m"] + 14.0
    # odometry drifts: that grid recentres within global_margin_m of its edge (never
    # for a right estimate: the field and its headland stand that far inside);
    # GNSS-fused `map` does not drift: a static grid
    assert fine["recentre_within_m"] == MissionConfig().global_margin_m
    assert global_window(world, "hybrid", MissionConfig())["recentre_within_m"] > 0.0
    assert global_window(world, "gnss", MissionConfig())["recentre_within_m"] == 0.0


def test_spec_timeout_overrides_the_rule() -> None:
    assert MissionSpec(timeout_s=42.0).budget_s(3, 20.0) == 42.0
    assert MissionSpec(config=MissionConfig(default_timeout_s=900.0)).budget_s(3, 20.0) == 900.0
