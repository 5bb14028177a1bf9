"""Costmap layers and inflation against Nav2's formulas."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vinenav.core.geometry import Pose2D
from vinenav.core.messages import Header, LaserScan
from vinenav.navigation.config import CostmapConfig, InflationConfig
from vinenav.navigation.costmap import (
    INSCRIBED_INFLATED_OBSTACLE,
    LETHAL_OBSTACLE,
    Costmap2D,
    footprint_cost,
    footprint_outline,
    inscribed_radius_m,
)
from vinenav.navigation.inflation import inflate, inflate_region, inflation_cost
from vinenav.navigation.layered_costmap import LayeredCostmap

RES = 0.05
R_INS = 0.2159


def nav2_cost(distance_cells: float, *, radius_m: float = 0.8, k: float = 4.0) -> int:
    """Nav2 InflationLayer::computeCost, written from its definition."""
    if distance_cells == 0:
        return 254
    if distance_cells * RES <= R_INS:
        return 253
    if distance_cells > math.ceil(radius_m / RES):
        return 0
    return int(252 * math.exp(-k * (distance_cells * RES - R_INS)))


def test_inflation_matches_nav2_formula_around_one_obstacle() -> None:
    lethal = np.zeros((61, 61), dtype=bool)
    lethal[30, 30] = True
    costs = inflate(
        lethal,
        resolution_m=RES,
        inscribed_radius_m=R_INS,
        inflation_radius_m=0.8,
        cost_scaling_factor=4.0,
    )
    iy, ix = np.mgrid[0:61, 0:61]
    d_cells = np.hypot(iy - 30, ix - 30)
    expected = np.vectorize(nav2_cost)(d_cells)
    np.testing.assert_array_equal(costs, expected)
    assert costs[30, 30] == LETHAL_OBSTACLE
    assert costs[30, 34] == INSCRIBED_INFLATED_OBSTACLE  # 0.20 m <= r_inscribed
    assert costs[30, 35] == int(252 * math.exp(-4.0 * (0.25 - R_INS)))
    assert costs[30, 30 + 17] == 0  # beyond the 0.8 m radius


@pytest.mark.parametrize(("distance_m", "expected"), [(0.0, 254), (0.1, 253), (0.5, 80), (0.9, 0)])
def test_inflation_cost_table(distance_m: float, expected: int) -> None:
    cost = inflation_cost(
        np.array([distance_m]),
        resolution_m=RES,
        inscribed_radius_m=R_INS,
        inflation_radius_m=0.8,
        cost_scaling_factor=4.0,
    )
    assert int(cost[0]) == expected


def test_region_inflation_equals_full_inflation() -> None:
    rng = np.random.default_rng(3)
    lethal = rng.random((200, 240)) < 0.002
    kw = {
        "resolution_m": RES,
        "inscribed_radius_m": R_INS,
        "inflation_radius_m": 0.8,
        "cost_scaling_factor": 4.0,
    }
    before = inflate(lethal, **kw)  # type: ignore[arg-type]
    lethal[100:110, 50:70] = True
    lethal[20, 20] = False
    costs = before.copy()
    inflate_region(lethal, costs, (20, 110, 20, 70), **kw)  # type: ignore[arg-type]
    np.testing.assert_array_equal(costs, inflate(lethal, **kw))  # type: ignore[arg-type]


def test_inscribed_radius_of_jackal_footprint() -> None:
    assert inscribed_radius_m(CostmapConfig().footprint) == pytest.approx(0.2159)


def _scan(ranges: np.ndarray) -> LaserScan:
    n = len(ranges)
    return LaserScan(
        Header(0.0, "laser"),
        -math.radians(135),
        math.radians(135),
        math.radians(270) / (n - 1),
        0.0,
        0.1,
        0.02,
        30.0,
        ranges,
    )


def test_obstacle_layer_marks_then_clears_when_the_obstacle_goes() -> None:
    layered = LayeredCostmap(CostmapConfig())
    layered.update_origin(0.0, 0.0)
    ranges = np.full(1081, np.inf)
    ranges[540] = 1.5  # straight ahead
    layered.update_scan(_scan(ranges), Pose2D())
    layered.update_costs()
    cm = layered.costmap
    assert cm.cost_at(np.array([[1.52, 0.0]]))[0] == LETHAL_OBSTACLE
    assert cm.cost_at(np.array([[1.2, 0.0]]))[0] > 0  # inflated
    layered.update_scan(_scan(np.full(1081, np.inf)), Pose2D())
    layered.update_costs()
    assert cm.cost_at(np.array([[1.52, 0.0]]))[0] == 0


def test_rolling_window_keeps_marks_in_world_coordinates() -> None:
    layered = LayeredCostmap(CostmapConfig())
    layered.update_origin(0.0, 0.0)
    ranges = np.full(1081, np.nan)
    ranges[540] = 2.0
    layered.update_scan(_scan(ranges), Pose2D())
    layered.update_origin(1.0, 0.5)
    layered.update_costs()
    assert layered.costmap.cost_at(np.array([[2.02, 0.0]]))[0] == LETHAL_OBSTACLE
    assert layered.lethal.sum() == 1


def test_global_costmap_marks_the_wall_cloud_and_replaces_it() -> None:
    cfg = CostmapConfig(
        global_frame="map", rolling_window=False, width_m=20, height_m=10, origin_y_m=-5
    )
    layered = LayeredCostmap(cfg)
    wall = np.column_stack([np.linspace(1, 9, 161), np.full(161, 1.25)])
    layered.update_cloud(wall)
    layered.update_costs()
    cm = layered.costmap
    assert cm.cost_at(np.array([[5.0, 1.25]]))[0] == LETHAL_OBSTACLE
    assert 0 < cm.cost_at(np.array([[5.0, 0.75]]))[0] < INSCRIBED_INFLATED_OBSTACLE
    moved = wall + np.array([0.0, 0.5])
    layered.update_cloud(moved)
    layered.update_costs()
    assert cm.cost_at(np.array([[5.0, 1.25]]))[0] < LETHAL_OBSTACLE
    assert cm.cost_at(np.array([[5.0, 1.76]]))[0] == LETHAL_OBSTACLE
    full = inflate(
        layered.lethal,
        resolution_m=RES,
        inscribed_radius_m=R_INS,
        inflation_radius_m=InflationConfig().inflation_radius_m,
        cost_scaling_factor=InflationConfig().cost_scaling_factor,
    )
    np.testing.assert_array_equal(cm.costs, full)
    layered.clear_entirely()
    assert not cm.costs.any()


def test_footprint_cost_sees_an_obstacle_under_the_outline() -> None:
    cm = Costmap2D.empty("odom", -1.0, -1.0, 2.0, 2.0, RES)
    cm.costs[20, 25] = LETHAL_OBSTACLE  # cell centre (0.275, 0.025)
    outline = footprint_outline(CostmapConfig().footprint, RES)
    cost = footprint_cost(cm, outline, np.array([[0.0, 0.0, 0.0], [0.0, 0.0, math.pi / 2]]))
    assert cost[0] == LETHAL_OBSTACLE  # front edge at x = 0.254 lies in that cell
    assert cost[1] < LETHAL_OBSTACLE  # turned, the edge is at x = 0.216
