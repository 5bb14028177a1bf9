"""Odometry drift, IMU, GNSS, TF modes, world-file overrides, determinism."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tests.sim.helpers import Rig, make_rig, make_world
from vinenav.core.geodesy import GeodeticPoint, geodetic_to_enu
from vinenav.core.geometry import Pose2D
from vinenav.core.messages import Imu, LaserScan, NavSatFix, NavSatStatus, Odometry, Twist
from vinenav.sim import LidarConfig, SimConfig, Simulator


def _odometry_errors(seed: int, marks_m: tuple[float, ...]) -> list[float]:
    world = make_world(vineyard={"row_length_m": 100.0, "rows": 1, "extra_walls": 0})
    rig = make_rig(world, seed=seed)
    start = rig.sim.ground_truth
    rig.executor.add_task(
        "cmd",
        20.0,
        lambda _t: rig.bus.publish("/cmd_vel", Twist(1.0, 0.05 * math.cos(0.5 * _t))),
        priority=40,
    )
    errors = []
    for mark in marks_m:
        rig.executor.run_until(mark)  # ~1 m/s
        odom = rig.bus.latest("/odom", Odometry)
        assert odom is not None
        truth = start.inverse().compose(rig.sim.ground_truth)
        errors.append(math.hypot(odom.pose.x_m - truth.x_m, odom.pose.y_m - truth.y_m))
    assert rig.sim.collisions == []
    return errors


def test_odometry_drift_grows_with_distance() -> None:
    marks = (5.0, 20.0, 60.0)
    errors = np.array([_odometry_errors(seed, marks) for seed in range(6)])
    mean = errors.mean(axis=0)
    assert mean[0] < mean[1] < mean[2]
    assert mean[2] < 0.08 * 60.0  # a few % of distance (DESIGN.md §4)


def test_odometry_starts_at_origin_of_odom() -> None:
    rig = make_rig()
    rig.executor.run_until(0.0)
    odom = rig.bus.latest("/odom", Odometry)
    assert odom is not None
    assert odom.pose == Pose2D()
    assert (odom.header.frame_id, odom.child_frame_id) == ("odom", "base_link")


def _collect(rig: Rig, topic: str, msg_type: type) -> list:
    out: list = []
    rig.bus.subscribe(topic, out.append)
    return out


def test_gnss_fixes_convert_back_to_truth_within_noise() -> None:
    world = make_world(gnss={"noise_std_m": 0.5, "rate_hz": 10.0})
    rig = make_rig(world, seed=3)
    fixes = _collect(rig, "/gps/fix", NavSatFix)
    rig.executor.run_until(40.0)
    assert len(fixes) == 401
    truth = rig.sim.ground_truth
    e, n = np.array(
        [
            geodetic_to_enu(
                world.origin, GeodeticPoint(f.latitude_deg, f.longitude_deg, f.altitude_m)
            )
            for f in fixes
        ]
    ).T
    assert abs(float(np.mean(e)) - truth.x_m) < 4 * 0.5 / math.sqrt(401)
    assert abs(float(np.mean(n)) - truth.y_m) < 4 * 0.5 / math.sqrt(401)
    assert float(np.std(e)) == pytest.approx(0.5, rel=0.15)
    assert float(np.std(n)) == pytest.approx(0.5, rel=0.15)
    fix = fixes[-1]
    assert fix.status == NavSatStatus.SBAS_FIX
    assert fix.header.frame_id == "gps"
    np.testing.assert_allclose(np.diag(fix.position_covariance)[:2], [0.25, 0.25])


def test_gnss_extra_noise_inside_the_vine_block() -> None:
    world = make_world(gnss={"noise_std_m": 0.02, "canopy_noise_std_m": 0.3, "rate_hz": 20.0})
    inside = make_rig(world, seed=1)
    fixes_in = _collect(inside, "/gps/fix", NavSatFix)
    inside.executor.run_until(10.0)
    outside = make_rig(
        make_world(
            gnss={"noise_std_m": 0.02, "canopy_noise_std_m": 0.3, "rate_hz": 20.0},
            start={"distance_into_row_m": -3.0},
        ),
        seed=1,
    )
    fixes_out = _collect(outside, "/gps/fix", NavSatFix)
    outside.executor.run_until(10.0)

    def spread(rig: Rig, fixes: list[NavSatFix]) -> float:
        pts = np.array(
            [
                geodetic_to_enu(rig.world.origin, GeodeticPoint(f.latitude_deg, f.longitude_deg))
                for f in fixes
            ]
        )
        return float(np.std(pts[:, 0]))

    assert spread(inside, fixes_in) == pytest.approx(math.hypot(0.02, 0.3), rel=0.2)
    assert spread(outside, fixes_out) == pytest.approx(0.02, rel=0.2)
    assert fixes_in[-1].status == NavSatStatus.SBAS_FIX
    assert fixes_out[-1].status == NavSatStatus.GBAS_FIX


def test_imu_yaw_rate_bias_and_noise() -> None:
    rig = make_rig(seed=2)
    imus = _collect(rig, "/imu/data", Imu)
    rig.executor.add_task(
        "cmd", 20.0, lambda _t: rig.bus.publish("/cmd_vel", Twist(0.0, 0.5)), priority=40
    )
    rig.executor.run_until(20.0)
    rates = np.array([m.angular_velocity_z_radps for m in imus[100:]])
    assert float(np.mean(rates)) == pytest.approx(0.5, abs=0.01)
    assert 0.5e-3 < float(np.std(rates)) < 3e-3
    last = imus[-1]
    yaw_err = (last.orientation_yaw_rad - rig.sim.ground_truth.yaw_rad + math.pi) % (
        2 * math.pi
    ) - math.pi
    assert abs(yaw_err) < 0.05
    assert last.header.frame_id == "base_link"


def test_tf_static_laser_and_ground_truth_mode() -> None:
    rig = make_rig(tf_mode="ground_truth")
    rig.executor.add_task(
        "cmd", 20.0, lambda _t: rig.bus.publish("/cmd_vel", Twist(0.5, 0.2)), priority=40
    )
    rig.executor.run_until(3.0)
    gt = rig.sim.ground_truth
    got = rig.tf.lookup("map", "base_link")
    assert (got.x_m, got.y_m, got.yaw_rad) == pytest.approx((gt.x_m, gt.y_m, gt.yaw_rad))
    laser = rig.tf.lookup("base_link", "laser")
    mount = rig.sim.laser_mount
    assert (laser.x_m, laser.y_m, laser.yaw_rad) == pytest.approx(
        (mount.x_m, mount.y_m, mount.yaw_rad)
    )
    plain = make_rig()
    assert plain.tf.can_transform("base_link", "laser")
    assert not plain.tf.has_frame("map")


def test_only_sensor_topics_are_published() -> None:
    rig = make_rig()
    rig.executor.run_until(2.0)
    assert set(rig.bus.topics()) == {"/scan", "/odom", "/imu/data", "/gps/fix"}
    assert rig.bus.count("/odom") == 101
    assert rig.bus.count("/imu/data") == 101
    assert rig.bus.count("/scan") == 21
    assert rig.bus.count("/gps/fix") == 11


def test_world_file_overrides_lidar_and_gnss_defaults() -> None:
    world = make_world(lidar={"rate_hz": 40.0}, gnss={"noise_std_m": 1.5})
    rig = make_rig(world, config=SimConfig(lidar=LidarConfig(noise_std_m=0.03)))
    assert rig.sim.config.lidar.rate_hz == 40.0
    assert rig.sim.config.lidar.noise_std_m == 0.03  # not set by the world file
    assert rig.sim.config.gnss.noise_std_m == 1.5


def _run_log(seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rig = make_rig(seed=seed)
    cmd_rng = np.random.default_rng(99)
    commands = [
        Twist(float(v), float(w))
        for v, w in zip(cmd_rng.uniform(0, 1, 200), cmd_rng.uniform(-0.4, 0.4, 200), strict=True)
    ]
    rig.executor.add_task(
        "cmd",
        20.0,
        lambda t: rig.bus.publish("/cmd_vel", commands[min(round(t * 20), 199)]),
        priority=40,
    )
    poses: list[tuple[float, float, float]] = []
    rig.executor.add_task(
        "log",
        50.0,
        lambda _t: poses.append(
            (rig.sim.ground_truth.x_m, rig.sim.ground_truth.y_m, rig.sim.ground_truth.yaw_rad)
        ),
        priority=90,
    )
    scans = _collect(rig, "/scan", LaserScan)
    odoms = _collect(rig, "/odom", Odometry)
    rig.executor.run_until(8.0)
    return (
        np.array(poses),
        np.array([s.ranges for s in scans]),
        np.array([(o.pose.x_m, o.pose.y_m, o.pose.yaw_rad) for o in odoms]),
    )


def test_same_seed_same_commands_bit_identical() -> None:
    a, b, c = _run_log(4), _run_log(4), _run_log(5)
    for x, y in zip(a, b, strict=True):
        assert np.array_equal(x, y)
    assert np.array_equal(a[0], c[0])  # the true trajectory depends on the commands only
    assert not np.array_equal(a[1], c[1])  # the sensor noise on the seed
    assert not np.array_equal(a[2], c[2])


def test_simulator_rejects_bad_arguments() -> None:
    from vinenav.core.bus import Bus
    from vinenav.core.clock import Clock
    from vinenav.core.tf import TfBuffer
    from vinenav.sim import SimError
    from vinenav.world import load_world

    with pytest.raises(SimError):
        Simulator(load_world(), Bus(), TfBuffer(), Clock(), tf_mode="truth")  # type: ignore[arg-type]
    with pytest.raises(SimError):
        Simulator(load_world(), Bus(), TfBuffer(), Clock(), seed=-1)


def test_fitted_geodetic_map_matches_pymap3d() -> None:
    from vinenav.core.geodesy import enu_to_geodetic
    from vinenav.sim.gnss import LocalGeodeticMap

    origin = GeodeticPoint(45.0628, 7.6616, 240.0)
    fitted = LocalGeodeticMap(origin, (-5.0, -7.0, 25.0, 13.0))
    assert fitted.fitted
    rng = np.random.default_rng(8)
    for east, north in rng.uniform(-300.0, 300.0, (200, 2)):  # inside and outside the box
        got = fitted.to_geodetic(float(east), float(north))
        want = enu_to_geodetic(origin, float(east), float(north))
        e, n = geodetic_to_enu(want, got)
        assert math.hypot(e, n) < 1e-6
        assert abs(got.altitude_m - want.altitude_m) < 1e-6
