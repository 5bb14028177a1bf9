"""World layout: walls, spacing, row ends, heading, curvature, seeds (issue 2)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vinenav.core.geodesy import geodetic_to_enu
from vinenav.world import CircleKind, World, WorldConfig, load_world


def make(**vineyard: object) -> World:
    return World.from_config(WorldConfig.model_validate({"vineyard": vineyard}))


def test_thesis_world_defaults() -> None:
    world = load_world(None)
    assert world.name == "thesis"
    assert len(world.rows) == 3
    assert len(world.walls) == 3 + 1 + 2 * 2
    kinds = set(np.unique(world.circle_kinds).tolist())
    assert kinds == {CircleKind.TRUNK, CircleKind.CANOPY, CircleKind.POST}
    assert 300 < len(world.circles) < 700


@pytest.mark.parametrize(("rows", "extra"), [(1, 0), (3, 2), (6, 1)])
def test_wall_count_and_spacing(rows: int, extra: int) -> None:
    world = make(rows=rows, extra_walls=extra, row_spacing_m=2.5)
    assert len(world.walls) == rows + 1 + 2 * extra
    v = np.array([w.v_m for w in world.walls])
    np.testing.assert_allclose(np.diff(v), 2.5)
    for row in world.rows:
        right, left = world.walls[row.right_wall], world.walls[row.left_wall]
        assert left.v_m - right.v_m == pytest.approx(2.5)
        assert row.v_m == pytest.approx((right.v_m + left.v_m) / 2.0)
        assert row.width_m == pytest.approx(2.5)


def test_trunks_lie_on_their_walls_within_jitter() -> None:
    world = make(lateral_jitter_m=0.04)
    _s, v = world.to_row_coords(world.circles[:, :2])
    for wall in world.walls:
        sel = (world.circle_walls == wall.index) & (world.circle_kinds == CircleKind.TRUNK)
        assert np.all(np.abs(v[sel] - wall.v_m) <= 0.04 + 1e-12)
        sel_c = (world.circle_walls == wall.index) & (world.circle_kinds == CircleKind.CANOPY)
        assert np.all(np.abs(v[sel_c] - wall.v_m) + world.circles[sel_c, 2] <= 0.25 + 1e-12)


def test_row_ends_heading_and_serpentine_order() -> None:
    world = make(heading_deg=90.0, row_length_m=15.0, row_spacing_m=3.0)
    r1, r2 = world.rows[0], world.rows[1]
    np.testing.assert_allclose(r1.start_xy, [0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(r1.end_xy, [0.0, 15.0], atol=1e-12)
    # rows 2..N to the left of row 1: heading north, left is west (−x)
    np.testing.assert_allclose(r2.start_xy, [-3.0, 0.0], atol=1e-12)
    assert r1.heading_rad == pytest.approx(math.pi / 2)
    assert [r.direction for r in world.rows] == [1, -1, 1]
    wps = world.mission_waypoints()
    assert [(w.row, w.kind) for w in wps] == [
        (1, "start"), (1, "end"), (2, "start"), (2, "end"), (3, "start"), (3, "end"),
    ]  # fmt: skip
    np.testing.assert_allclose([wps[2].x_m, wps[2].y_m], r2.end_xy, atol=1e-12)
    for w in wps:
        e, n = geodetic_to_enu(world.origin, w.point)
        assert math.hypot(e - w.x_m, n - w.y_m) < 1e-6


def test_waypoints_from_a_left_most_start_run_in_its_mission_order() -> None:
    # start in row 3 of 3: the plan (the waypoints file, the figure's numbers) is
    # row 3 first, driven from its start, then rows 2 and 1
    world = World.from_config(
        WorldConfig.model_validate({"vineyard": {"rows": 3}, "start": {"row": 3}})
    )
    wps = world.mission_waypoints()
    assert [(w.row, w.kind) for w in wps] == [
        (3, "start"), (3, "end"), (2, "start"), (2, "end"), (1, "start"), (1, "end"),
    ]  # fmt: skip
    start = world.start_pose()
    assert math.hypot(wps[0].x_m - start.x_m, wps[0].y_m - start.y_m) < 1.0
    # each exit is the next entry's neighbour across the headland, not the far end
    for exit_, entry in zip(wps[1::2], wps[2::2], strict=False):
        assert math.hypot(exit_.x_m - entry.x_m, exit_.y_m - entry.y_m) == pytest.approx(2.8)


def test_curved_rows_are_concentric_arcs() -> None:
    kappa = 0.02
    world = make(curvature_1pm=kappa, row_length_m=30.0)
    centre = np.array([0.0, 1.0 / kappa])  # heading 0, turning left
    for row in world.rows:
        radius = np.hypot(*(row.centerline - centre).T)
        np.testing.assert_allclose(radius, 1.0 / kappa - row.v_m, atol=1e-9)
        assert row.length_m == pytest.approx(30.0 * (1.0 - kappa * row.v_m))
    end = world.rows[0].end_xy
    assert math.atan2(end[0], 1.0 / kappa - end[1]) == pytest.approx(kappa * 30.0)
    for wall in world.walls:
        radius = np.hypot(*(wall.line - centre).T)
        np.testing.assert_allclose(radius, 1.0 / kappa - wall.v_m, atol=1e-9)
    # distance_to_centerline is exact on arcs: a point 0.3 m outward of row 2's middle
    row = world.rows[1]
    mid = row.frame.to_map(15.0, row.v_m - 0.3)
    assert row.distance_to_centerline(mid)[0] == pytest.approx(0.3, abs=1e-9)


def test_distance_to_centerline_vectorised() -> None:
    world = make()
    row = world.rows[0]
    pts = np.array([[5.0, 0.4], [10.0, -1.0], [-3.0, 4.0], [23.0, 0.0]])
    np.testing.assert_allclose(row.distance_to_centerline(pts), [0.4, 1.0, 5.0, 3.0])
    np.testing.assert_allclose(row.offset_from_centerline(pts[:2]), [0.4, -1.0])


def test_start_pose_from_start_section() -> None:
    cfg = WorldConfig.model_validate(
        {
            "vineyard": {"heading_deg": 30.0},
            "start": {"lateral_offset_m": -1.0, "yaw_offset_deg": 10.0, "distance_into_row_m": 2.0},
        }
    )
    pose = World.from_config(cfg).start_pose()
    h = math.radians(30.0)
    # 2 m along the heading, 1 m to the right (negative = right)
    assert pose.x_m == pytest.approx(2.0 * math.cos(h) + 1.0 * math.sin(h))
    assert pose.y_m == pytest.approx(2.0 * math.sin(h) - 1.0 * math.cos(h))
    assert pose.yaw_rad == pytest.approx(math.radians(40.0))
    cfg2 = WorldConfig.model_validate({"start": {"row": 2, "lateral_offset_m": 0.5}})
    pose2 = World.from_config(cfg2).start_pose()  # row 2 is driven end → start
    assert (pose2.x_m, pose2.y_m) == pytest.approx((19.5, 2.8 - 0.5))
    assert abs(pose2.yaw_rad) == pytest.approx(math.pi)


def test_same_seed_same_layout_different_seed_differs() -> None:
    cfg = {"vineyard": {"missing_plant_prob": 0.1}}
    a = World.from_config(WorldConfig.model_validate({**cfg, "seed": 3}))
    b = World.from_config(WorldConfig.model_validate({**cfg, "seed": 3}))
    c = World.from_config(WorldConfig.model_validate({**cfg, "seed": 4}))
    assert np.array_equal(a.circles, b.circles)
    assert not np.array_equal(a.circles[: len(c.circles)], c.circles[: len(a.circles)])


def test_density_and_missing_plants() -> None:
    bare = make(canopy_density=0.0)
    assert not np.any(bare.circle_kinds == CircleKind.CANOPY)
    full = make(canopy_density=1.0)
    half = make(canopy_density=0.5)
    n_full = np.sum(full.circle_kinds == CircleKind.CANOPY)
    n_half = np.sum(half.circle_kinds == CircleKind.CANOPY)
    assert 0.35 * n_full < n_half < 0.65 * n_full
    gone = make(missing_plant_prob=1.0)
    assert set(np.unique(gone.circle_kinds).tolist()) == {CircleKind.POST}
    some = make(missing_plant_prob=0.3)
    n_trunks = np.sum(some.circle_kinds == CircleKind.TRUNK)
    n_all = np.sum(make().circle_kinds == CircleKind.TRUNK)
    assert 0.55 * n_all < n_trunks < 0.85 * n_all


def test_obstacles_and_bounds() -> None:
    cfg = WorldConfig.model_validate({"obstacles": [{"x_m": 10.0, "y_m": 0.3, "radius_m": 0.2}]})
    world = World.from_config(cfg)
    sel = world.circle_kinds == CircleKind.OBSTACLE
    np.testing.assert_array_equal(world.circles[sel], [[10.0, 0.3, 0.2]])
    xmin, ymin, xmax, ymax = world.bounds()
    assert (xmin, xmax) == pytest.approx((-5.0, 25.0))
    assert ymin < world.walls[0].v_m
    assert ymax > world.walls[-1].v_m
    assert np.all(world.circles[:, 0] >= xmin)
    assert np.all(world.circles[:, 1] <= ymax)


def test_in_vine_block() -> None:
    world = make()
    pts = np.array([[5.0, 0.0], [-1.0, 0.0], [5.0, 30.0], [19.9, 5.6]])
    assert world.in_vine_block(pts).tolist() == [True, False, False, True]


def test_builtin_thesis_file_equals_defaults() -> None:
    from pathlib import Path

    import vinenav.world

    path = Path(vinenav.world.__file__).parent / "worlds" / "thesis.yaml"
    assert load_world(path).config == WorldConfig()


@pytest.mark.parametrize("name", ["thesis", "curved"])
def test_packaged_worlds_load_and_spawn_clear(name: str) -> None:
    from pathlib import Path

    import vinenav.world
    from vinenav.core.bus import Bus
    from vinenav.core.clock import Clock
    from vinenav.core.tf import TfBuffer
    from vinenav.sim import Simulator

    world = load_world(Path(vinenav.world.__file__).parent / "worlds" / f"{name}.yaml")
    assert world.name == name
    sim = Simulator(world, Bus(), TfBuffer(), Clock())
    assert not sim.stopped
