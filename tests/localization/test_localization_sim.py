"""Localization on simulated 3-row drives (thesis world, GNSS σ 0.02 m); truth only here.

Each drive follows the serpentine path of rows 1–3 with a ground-truth pure pursuit
at 0.8 m/s (≈ 100 s of sim time). Errors are sampled at 5 Hz.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np
import pytest

from tests.localization.drive import PurePursuit, mission_path
from vinenav.core import Bus, Clock, Executor, TfBuffer
from vinenav.core.geodesy import enu_to_geodetic
from vinenav.core.messages import NavSatFix, NavSatStatus, Odometry
from vinenav.localization import Localization, LocalizationError, fix_to_map
from vinenav.sim.simulator import Simulator
from vinenav.world.model import World, load_world

FixHook = Callable[[float, NavSatFix], NavSatFix]


@dataclass
class Drive:
    t_s: np.ndarray
    raw_odom_err_m: np.ndarray
    ekf_odom_err_m: np.ndarray
    map_err_m: np.ndarray
    loc: Localization
    bus: Bus
    tf: TfBuffer
    sim: Simulator


def _drive(seed: int, fix_hook: FixHook | None = None, world: World | None = None) -> Drive:
    world = world or load_world()
    bus, tf, clock = Bus(), TfBuffer(), Clock()
    ex = Executor(clock)
    sim = Simulator(world, bus, tf, clock, seed=seed)
    if fix_hook is not None:
        measure = sim.gnss.measure

        def hooked(stamp_s: float, x_m: float, y_m: float, under: bool) -> NavSatFix:
            return fix_hook(stamp_s, measure(stamp_s, x_m, y_m, under))

        sim.gnss.measure = hooked  # type: ignore[method-assign]
    sim.attach(ex)
    loc = Localization(bus, tf, clock, use_gnss=True, origin=world.origin)
    loc.attach(ex)
    pursuit = PurePursuit(sim, bus, mission_path(world))
    pursuit.attach(ex)
    start = world.start_pose()
    rows: list[tuple[float, float, float, float]] = []

    def probe(t_s: float) -> None:
        truth_in_odom = start.inverse() @ sim.ground_truth
        raw = bus.latest("/odom", Odometry)
        raw_err = truth_in_odom.distance_to(raw.pose) if raw is not None else 0.0
        mp = loc.map_pose
        map_err = sim.ground_truth.distance_to(mp) if mp is not None else math.nan
        rows.append((t_s, raw_err, truth_in_odom.distance_to(loc.odom_pose), map_err))

    ex.add_task("test.probe", 5.0, probe, priority=90)
    assert ex.spin_until(lambda: pursuit.done, timeout_s=200.0)
    assert not sim.collisions
    a = np.array(rows)
    return Drive(a[:, 0], a[:, 1], a[:, 2], a[:, 3], loc, bus, tf, sim)


@pytest.fixture(scope="module")
def drives() -> list[Drive]:
    return [_drive(seed) for seed in range(5)]


def test_odom_filter_drifts_slower_than_wheel_odometry(drives: list[Drive]) -> None:
    raw = np.array([d.raw_odom_err_m.mean() for d in drives])
    ekf = np.array([d.ekf_odom_err_m.mean() for d in drives])
    # The gyro (bias ~1e-3 rad/s) beats skid-steer wheels (scale asymmetry, slip) on
    # heading; on a lucky seed the wheels can do as well, so compare over five.
    assert ekf.sum() < 0.6 * raw.sum()
    assert np.count_nonzero(ekf < raw) >= 4
    final_raw = np.array([d.raw_odom_err_m[-1] for d in drives])
    final_ekf = np.array([d.ekf_odom_err_m[-1] for d in drives])
    assert np.median(final_ekf) < np.median(final_raw)


def test_map_filter_with_rtk_gnss_stays_within_5cm(drives: list[Drive]) -> None:
    for d in drives:
        settled = d.t_s >= 1.0  # the first fix alone sets the start (σ 0.02 m per axis)
        assert np.nanmax(d.map_err_m[settled]) <= 0.05
        assert d.loc.counts.rejected.get("map/gnss", 0) == 0


def test_outputs_carry_covariance_and_consistent_tf(drives: list[Drive]) -> None:
    d = drives[0]
    filtered = d.bus.latest("/odometry/filtered", Odometry)
    global_ = d.bus.latest("/odometry/global", Odometry)
    assert filtered is not None
    assert global_ is not None
    assert filtered.header.frame_id == "odom"
    assert global_.header.frame_id == "map"
    for msg in (filtered, global_):
        for cov in (msg.pose_covariance, msg.twist_covariance):
            assert np.all(np.linalg.eigvalsh(cov) > 0.0)
    # Dead-reckoned odom is far less certain than GNSS-anchored map after 100 s.
    assert filtered.pose_covariance[0, 0] > global_.pose_covariance[0, 0]
    map_base = d.tf.lookup("map", "base_link")
    assert map_base.distance_to(global_.pose) < 1e-9
    assert d.tf.lookup("odom", "base_link").distance_to(filtered.pose) < 1e-9


OUTAGE_S = (30.0, 40.0)
OUTLIER_AT_S = (20.0, 45.0)


def _disturb(stamp_s: float, fix: NavSatFix) -> NavSatFix:
    if OUTAGE_S[0] <= stamp_s < OUTAGE_S[1]:
        return replace(fix, status=NavSatStatus.NO_FIX, latitude_deg=math.nan)
    if any(abs(stamp_s - t) < 1e-6 for t in OUTLIER_AT_S):
        origin = load_world().origin
        east, north = fix_to_map(fix, origin)
        moved = enu_to_geodetic(origin, east + 20.0, north)
        return replace(fix, latitude_deg=moved.latitude_deg, longitude_deg=moved.longitude_deg)
    return fix


@pytest.fixture(scope="module")
def disturbed() -> Drive:
    return _drive(0, _disturb)


def test_gnss_outage_of_10s_does_not_diverge(disturbed: Drive) -> None:
    d = disturbed
    during = (d.t_s >= OUTAGE_S[0]) & (d.t_s < OUTAGE_S[1])
    assert np.nanmax(d.map_err_m[during]) <= 0.25  # dead reckoning with the IMU yaw
    after = d.t_s >= OUTAGE_S[1] + 2.0
    assert np.nanmax(d.map_err_m[after]) <= 0.05
    assert d.loc.counts.skipped_no_fix == 50  # 10 s at 5 Hz


def test_20m_outlier_fix_is_rejected(disturbed: Drive) -> None:
    d = disturbed
    assert d.loc.counts.rejected.get("map/gnss", 0) == len(OUTLIER_AT_S)
    settled = d.t_s >= 1.0
    assert np.nanmax(d.map_err_m[settled & (d.t_s < OUTAGE_S[0])]) <= 0.05


def test_gnss_fusion_needs_an_origin() -> None:
    with pytest.raises(LocalizationError, match="origin"):
        Localization(Bus(), TfBuffer(), Clock(), use_gnss=True, origin=None)


def test_without_gnss_only_the_odom_filter_publishes() -> None:
    world = load_world()
    bus, tf, clock = Bus(), TfBuffer(), Clock()
    ex = Executor(clock)
    sim = Simulator(world, bus, tf, clock, seed=3)
    sim.attach(ex)
    loc = Localization(bus, tf, clock, use_gnss=False, origin=None)
    loc.attach(ex)
    ex.run_for(2.0)
    assert loc.map_pose is None
    assert bus.latest("/odometry/global", Odometry) is None
    assert not tf.can_transform("map", "odom")
    assert bus.count("/odometry/filtered") == 101  # 50 Hz from t = 0 to 2 s
    assert tf.lookup("odom", "base_link").distance_to(loc.odom_pose) == 0.0
