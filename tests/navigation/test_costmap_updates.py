"""The rolling costmap's skipped re-inflations give the grid a full re-inflation gives."""

from __future__ import annotations

import math

import numpy as np

from vinenav.core.geometry import Pose2D
from vinenav.core.messages import Header, LaserScan
from vinenav.navigation.config import CostmapConfig
from vinenav.navigation.inflation import inflate
from vinenav.navigation.layered_costmap import LayeredCostmap

N_BEAMS = 271


def _scan(ranges: np.ndarray) -> LaserScan:
    return LaserScan(
        Header(0.0, "laser"),
        -math.radians(135),
        math.radians(135),
        math.radians(270) / (N_BEAMS - 1),
        0.0,
        0.1,
        0.02,
        30.0,
        ranges,
    )


def _expected(layered: LayeredCostmap) -> np.ndarray:
    infl = layered.config.inflation_layer
    return inflate(
        layered.lethal,
        resolution_m=layered.config.resolution_m,
        inscribed_radius_m=layered.inscribed_radius_m,
        inflation_radius_m=infl.inflation_radius_m,
        cost_scaling_factor=infl.cost_scaling_factor,
    )


def test_costs_equal_a_full_reinflation_after_every_update() -> None:
    rng = np.random.default_rng(5)
    layered = LayeredCostmap(CostmapConfig())
    x_m = y_m = 0.0
    scan = _scan(rng.uniform(0.5, 4.0, N_BEAMS))
    cloud = rng.uniform(-3.0, 3.0, size=(40, 2))
    skipped = 0
    for step in range(120):
        event = step % 6
        if event == 0:  # the robot moves (sometimes by less than a cell)
            x_m += float(rng.choice([0.0, 0.01, 0.07]))
            y_m += float(rng.choice([0.0, -0.06]))
        elif event == 1:  # a new scan, or the same one again
            if rng.random() < 0.5:
                scan = _scan(rng.uniform(0.5, 4.0, N_BEAMS))
        elif event == 2 and rng.random() < 0.5:  # a new wall cloud
            cloud = rng.uniform(-3.0, 3.0, size=(40, 2)) + np.array([x_m, y_m])
        layered.update_origin(x_m, y_m)
        layered.update_scan(scan, Pose2D(x_m, y_m, 0.3))
        layered.update_cloud(cloud)
        before = layered.costmap.costs
        layered.update_costs()
        skipped += layered.costmap.costs is before
        np.testing.assert_array_equal(layered.costmap.costs, _expected(layered))
    assert skipped > 10  # the unchanged updates were skipped


def test_costs_written_from_outside_are_recomputed() -> None:
    layered = LayeredCostmap(CostmapConfig())
    layered.update_origin(0.0, 0.0)
    ranges = np.full(N_BEAMS, np.inf)
    ranges[135] = 1.5
    layered.update_scan(_scan(ranges), Pose2D())
    layered.update_costs()
    expected = layered.costmap.costs.copy()
    layered.costmap.costs[5, 5] = 254
    layered.update_costs()
    np.testing.assert_array_equal(layered.costmap.costs, expected)
    layered.clear_entirely()
    layered.update_costs()
    assert not layered.costmap.costs.any()


def test_cost_lookup_matches_cell_by_cell_indexing() -> None:
    from vinenav.navigation.costmap import NO_INFORMATION, Costmap2D

    rng = np.random.default_rng(2)
    cm = Costmap2D.empty("odom", -1.0, 2.0, 3.0, 2.0, 0.05)
    cm.costs[:] = rng.integers(0, 255, size=cm.costs.shape, dtype=np.uint8)
    xy = rng.uniform(-2.0, 3.0, size=(500, 2)) + np.array([0.0, 2.5])
    got = cm.cost_at(xy)
    for (x, y), cost in zip(xy, got, strict=True):
        ix, iy = math.floor((x + 1.0) / 0.05), math.floor((y - 2.0) / 0.05)
        inside = 0 <= ix < cm.size_x and 0 <= iy < cm.size_y
        assert cost == (cm.costs[iy, ix] if inside else NO_INFORMATION)
    grid = cm.cost_at_xy(xy[:, 0].reshape(20, 25), xy[:, 1].reshape(20, 25))
    np.testing.assert_array_equal(grid.ravel(), got)
    points = [cm.cost_at_point(float(x), float(y)) for x, y in xy]
    np.testing.assert_array_equal(points, got)


def test_global_costmap_follows_a_sequence_of_wall_clouds() -> None:
    rng = np.random.default_rng(9)
    cfg = CostmapConfig(
        global_frame="map", rolling_window=False, width_m=12, height_m=8, origin_y_m=-4
    )
    layered = LayeredCostmap(cfg)
    cloud = rng.uniform([0.0, -4.0], [12.0, 4.0], size=(60, 2))
    for _ in range(25):
        keep = rng.random(len(cloud)) < 0.7  # some points stay, some go, some come
        cloud = np.concatenate([cloud[keep], rng.uniform([0.0, -4.0], [12.0, 4.0], (20, 2))])
        if rng.random() < 0.5:  # a cloud the next update never sees: replaced before it
            layered.update_cloud(rng.uniform([0.0, -4.0], [12.0, 4.0], size=(40, 2)))
        layered.update_cloud(cloud)
        layered.update_costs()
        cm = layered.costmap
        ix, iy, inside = cm.world_to_map(cloud)
        expected_lethal = np.zeros_like(layered.lethal)
        expected_lethal[iy[inside], ix[inside]] = True
        np.testing.assert_array_equal(layered.lethal, expected_lethal)
        np.testing.assert_array_equal(cm.costs, _expected(layered))


def test_a_fixed_grid_recentres_on_a_robot_near_its_edge() -> None:
    # 20 m × 20 m around the origin, recentring within 3 m of an edge: a wall at
    # x = 9 m and a wall at x = −9 m; the robot drifts to x = 8.5 m.
    cfg = CostmapConfig(
        global_frame="map",
        rolling_window=False,
        width_m=20,
        height_m=20,
        origin_x_m=-10,
        origin_y_m=-10,
        recentre_within_m=3.0,
    )
    layered = LayeredCostmap(cfg)
    walls = np.array([[9.0, y] for y in np.arange(-2.0, 2.0, 0.1)])
    far = np.array([[-9.0, y] for y in np.arange(-2.0, 2.0, 0.1)])
    layered.update_cloud(np.concatenate([walls, far]))
    layered.update_costs()
    assert not layered.recentre_near_edge(6.5, 0.0)  # 3.5 m from the edge: stays
    assert layered.costmap.origin_x_m == -10.0
    assert layered.recentre_near_edge(8.5, 0.0)
    cm = layered.costmap
    assert (cm.origin_x_m, cm.origin_y_m) == (-1.5, -10.0)  # centred on the robot
    assert cm.cost_at_point(9.0, 0.0) == 254  # the wall ahead is still there
    assert cm.cost_at_point(12.0, 0.0) < 254  # new ground beyond the old edge: free
    _ix, _iy, inside = cm.world_to_map(far)
    assert not inside.any()  # the wall 17.5 m behind is off the grid
    np.testing.assert_array_equal(cm.costs, _expected(layered))
    # a grid without recentre_within_m never moves (a static map)
    static = LayeredCostmap(cfg.model_copy(update={"recentre_within_m": 0.0}))
    assert not static.recentre_near_edge(9.9, 0.0)
