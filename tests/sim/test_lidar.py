"""LiDAR: fast caster = brute force; walls at the expected distances; gaps (Fig. 3.2a)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from tests.sim.helpers import make_rig, make_world, reference_ranges
from vinenav.core.geometry import Pose2D
from vinenav.sim import beam_angles, cast_ranges, lidar
from vinenav.sim.lidar import LidarCaster
from vinenav.world import World, WorldConfig

ANGLES = beam_angles(math.radians(270.0), 1081)


def assert_same(fast: np.ndarray, ref: np.ndarray) -> None:
    np.testing.assert_array_equal(np.isinf(fast), np.isinf(ref))
    finite = np.isfinite(ref)
    assert np.max(np.abs(fast[finite] - ref[finite]), initial=0.0) <= 1e-9


def assert_random_scenes_same(
    seed: int, *, scenes: int, most_circles: int, half_m: float, angles: np.ndarray
) -> None:
    """Random circles in a square of half side ``half_m`` seen from random poses near
    its centre: the caster equals brute force in every scene."""
    rng = np.random.default_rng(seed)
    for _ in range(scenes):
        n = int(rng.integers(1, most_circles))
        circles = np.column_stack(
            [
                rng.uniform(-half_m, half_m, n),
                rng.uniform(-half_m, half_m, n),
                rng.uniform(0.01, 1.5, n),
            ]
        )
        pose = Pose2D(rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-math.pi, math.pi))
        assert_same(
            cast_ranges(circles, pose, angles, 30.0),
            reference_ranges(circles, pose, angles, 30.0),
        )


@pytest.mark.parametrize(
    "world",
    [
        World.from_config(WorldConfig()),
        make_world(vineyard={"curvature_1pm": 0.03, "canopy_density": 0.9, "heading_deg": 120}),
    ],
    ids=["thesis", "curved"],
)
def test_fast_caster_equals_brute_force_on_random_poses(world: World) -> None:
    rng = np.random.default_rng(11)
    xmin, ymin, xmax, ymax = world.bounds()
    for _ in range(25):
        pose = Pose2D(
            rng.uniform(xmin, xmax), rng.uniform(ymin, ymax), rng.uniform(-math.pi, math.pi)
        )
        max_range = float(rng.choice([30.0, 4.0]))
        assert_same(
            cast_ranges(world.circles, pose, ANGLES, max_range),
            reference_ranges(world.circles, pose, ANGLES, max_range),
        )


def test_culled_cast_of_a_big_dense_block_equals_brute_force(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """Ten dense rows of 60 m: scans inside the block have far more pairs than the
    culling threshold, and the culled cast must still equal every beam × every circle."""
    world = make_world(
        vineyard={"rows": 10, "row_length_m": 60.0, "canopy_density": 0.9, "heading_deg": 35}
    )
    culled = 0
    original = LidarCaster._cast_culled

    def counting(self: LidarCaster, *args: Any) -> None:
        nonlocal culled
        culled += 1
        original(self, *args)

    monkeypatch.setattr(LidarCaster, "_cast_culled", counting)
    rng = np.random.default_rng(3)
    xmin, ymin, xmax, ymax = world.bounds()
    for _ in range(12):
        # Middle of the block: the rows behind the nearest ones are in range.
        pose = Pose2D(
            rng.uniform(0.35, 0.65) * (xmax - xmin) + xmin,
            rng.uniform(0.35, 0.65) * (ymax - ymin) + ymin,
            rng.uniform(-math.pi, math.pi),
        )
        assert_same(
            cast_ranges(world.circles, pose, ANGLES, 30.0),
            reference_ranges(world.circles, pose, ANGLES, 30.0),
        )
    assert culled >= 6  # most of these scans took the culled path


@pytest.mark.parametrize("near_m", [0.5, 2.0, 5.0])
def test_culling_on_every_scan_equals_brute_force(
    monkeypatch: pytest.MonkeyPatch, near_m: float
) -> None:
    """Random circles of every size, culled on every scan: a far circle partly behind
    a near one's grazing return must still be found."""
    monkeypatch.setattr(lidar, "_CULL_MIN_PAIRS", 0)
    monkeypatch.setattr(lidar, "_NEAR_M", near_m)
    assert_random_scenes_same(17, scenes=40, most_circles=200, half_m=8.0, angles=ANGLES)


def test_fast_caster_equals_brute_force_random_circles_full_circle() -> None:
    angles = beam_angles(2.0 * math.pi, 720)
    assert_random_scenes_same(5, scenes=30, most_circles=60, half_m=5.0, angles=angles)


def test_no_return_is_inf() -> None:
    ranges = cast_ranges(np.array([[100.0, 0.0, 1.0]]), Pose2D(), ANGLES, 30.0)
    assert np.all(np.isinf(ranges))
    assert np.all(np.isinf(cast_ranges(np.zeros((0, 3)), Pose2D(), ANGLES, 30.0)))


def test_centred_robot_sees_both_trunks_at_expected_distance() -> None:
    world = make_world(
        vineyard={"canopy_density": 0.0, "lateral_jitter_m": 0.0, "post_spacing_m": 0.0}
    )
    rig = make_rig(world)
    mount = rig.sim.laser_mount.x_m
    rig.sim.ground_truth = Pose2D(5.0 - mount, 0.0, 0.0)  # laser abreast of the trunks at x = 5
    ranges = rig.sim.true_scan_ranges()
    left = int(np.argmin(np.abs(ANGLES - math.pi / 2)))
    right = int(np.argmin(np.abs(ANGLES + math.pi / 2)))
    assert ranges[left] == pytest.approx(1.4 - 0.05, abs=1e-12)
    assert ranges[right] == pytest.approx(1.4 - 0.05, abs=1e-12)


def test_centred_robot_sees_canopy_of_both_walls() -> None:
    rig = make_rig()
    rig.sim.ground_truth = Pose2D(10.0, 0.0, 0.0)
    ranges = rig.sim.true_scan_ranges()
    for centre in (math.pi / 2, -math.pi / 2):
        sector = np.abs(ANGLES - centre) < math.radians(30.0)
        perpendicular = ranges[sector] * np.abs(np.sin(ANGLES[sector]))
        # canopy band 1.15–1.65 m from the centre line; nearest return at its inner edge
        assert 1.15 - 1e-9 <= float(np.min(perpendicular)) < 1.20


def _hits_beyond_own_walls(density: float) -> int:
    world = make_world(vineyard={"canopy_density": density}, start={"row": 2})
    rig = make_rig(world)
    rig.sim.ground_truth = Pose2D(10.0, 2.8, 0.3)
    laser = rig.sim.ground_truth.compose(rig.sim.laser_mount)
    ranges = rig.sim.true_scan_ranges()
    finite = np.isfinite(ranges)
    a = ANGLES[finite] + laser.yaw_rad
    pts = np.column_stack(
        [laser.x_m + ranges[finite] * np.cos(a), laser.y_m + ranges[finite] * np.sin(a)]
    )
    s, v = world.to_row_coords(pts)
    inside = (s > 0.5) & (s < 19.5)
    beyond = (v > 1.5 * 2.8 + 0.25 + 1e-9) | (v < 0.5 * 2.8 - 0.25 - 1e-9)
    return int(np.sum(inside & beyond))


def test_beams_reach_adjacent_rows_through_gaps() -> None:
    assert _hits_beyond_own_walls(0.6) >= 20
    assert _hits_beyond_own_walls(0.3) > _hits_beyond_own_walls(0.6)


def test_solid_canopy_blocks_every_beam() -> None:
    assert _hits_beyond_own_walls(1.0) == 0


def test_published_scan_message() -> None:
    rig = make_rig(make_world(lidar={"rate_hz": 40.0, "noise_std_m": 0.05}))
    rig.executor.run_until(1.0)
    assert rig.bus.count("/scan") == 41
    scan = rig.bus.latest("/scan", object)
    from vinenav.core.messages import LaserScan

    assert isinstance(scan, LaserScan)
    assert scan.header.frame_id == "laser"
    assert len(scan.ranges) == 1081
    assert scan.angle_min_rad == pytest.approx(-3 * math.pi / 4)
    assert scan.angle_increment_rad == pytest.approx(math.radians(0.25))
    truth = rig.sim.true_scan_ranges()
    hit = np.isfinite(truth)
    np.testing.assert_array_equal(np.isfinite(scan.ranges), hit)
    err = scan.ranges[hit] - truth[hit]
    assert 0.04 < float(np.std(err)) < 0.06
