"""Faults on the simulator's side (docs/faults.md): the plan, and what each sensor gets.

A rig drives the Jackal straight along row 1 of a short world at 0.4 m/s with one
hand-placed event (triggered 1 m into the row) and checks, on the topics the stack
would read, that the fault happened as drawn — and only while it was active.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pytest

from vinenav.core.bus import Bus
from vinenav.core.clock import Clock
from vinenav.core.executor import Executor
from vinenav.core.geodesy import GeodeticPoint, geodetic_to_enu
from vinenav.core.messages import Imu, LaserScan, NavSatFix, NavSatStatus, Odometry, Twist
from vinenav.core.tf import TfBuffer
from vinenav.sim import (
    FAULTS,
    FaultEvent,
    FaultInjector,
    FaultsConfig,
    Simulator,
    draw_fault_plan,
    parse_faults,
)
from vinenav.world import World, WorldConfig

SPEED_MPS = 0.4
TRIGGER_M = 1.0  # metres into row 1, where the events start


def _world() -> World:
    return World.from_config(
        WorldConfig.model_validate({"vineyard": {"rows": 2, "row_length_m": 12.0}})
    )


@dataclass
class _Rig:
    world: World
    bus: Bus
    clock: Clock
    sim: Simulator
    executor: Executor
    scans: list[LaserScan] = field(default_factory=list)
    fixes: list[NavSatFix] = field(default_factory=list)
    imu: list[Imu] = field(default_factory=list)
    odom: list[Odometry] = field(default_factory=list)
    truth: list[tuple[float, float, float, float]] = field(default_factory=list)

    def drive(self, until_s: float, twist: Twist | None = None) -> None:
        """Command ``twist`` (0.4 m/s ahead) at 20 Hz, as the controller does, until ``until_s``."""
        twist = twist or Twist(SPEED_MPS, 0.0)
        while self.clock.now_s < until_s - 1e-9:
            self.bus.publish("/cmd_vel", twist)
            self.executor.run_until(self.clock.now_s + 0.05)
            gt = self.sim.ground_truth
            self.truth.append((self.clock.now_s, gt.x_m, gt.y_m, gt.yaw_rad))


def _rig(*events: FaultEvent, config: FaultsConfig | None = None, seed: int = 0) -> _Rig:
    world = _world()
    bus, tf, clock = Bus(), TfBuffer(), Clock()
    executor = Executor(clock)
    cfg = config or FaultsConfig()
    injector = FaultInjector(
        world,
        tuple(events),
        cfg,
        mission_rows=world.mission_order(),
        seed=seed,
        footprint_length_m=0.508,
        footprint_width_m=0.43,
    )
    sim = Simulator(world, bus, tf, clock, seed=seed, faults=injector)
    sim.attach(executor)
    rig = _Rig(world, bus, clock, sim, executor)
    bus.subscribe("/scan", rig.scans.append)
    bus.subscribe("/gps/fix", rig.fixes.append)
    bus.subscribe("/imu/data", rig.imu.append)
    bus.subscribe("/odom", rig.odom.append)
    return rig


def _event(kind: str, duration_s: float, magnitude: float = 0.0, angle: float = 0.0) -> FaultEvent:
    return FaultEvent(kind, 1, "row", TRIGGER_M, duration_s, magnitude, angle)


# ---------------------------------------------------------------------- the plan


def test_fault_names_parse_with_all_and_refuse_unknown_ones() -> None:
    assert parse_faults("all") == FAULTS
    assert parse_faults("teleop, lidar_dropout,") == ("lidar_dropout", "teleop")
    assert parse_faults("") == ()
    with pytest.raises(ValueError, match="unknown fault 'lidar'"):
        parse_faults("lidar")


def test_the_plan_is_the_seeds_and_each_fault_draws_its_own() -> None:
    lengths = [12.0, 12.0, 12.0]
    cfg = FaultsConfig()
    plan = draw_fault_plan(FAULTS, cfg, lengths, seed=3)
    assert plan == draw_fault_plan(FAULTS, cfg, lengths, seed=3)
    assert plan != draw_fault_plan(FAULTS, cfg, lengths, seed=4)
    alone = draw_fault_plan(("gnss_outage",), cfg, lengths, seed=3)
    assert alone == tuple(e for e in plan if e.kind == "gnss_outage")
    assert draw_fault_plan((), cfg, lengths, seed=3) == ()


def test_every_event_falls_where_and_lasts_as_its_config_says() -> None:
    lengths = [12.0, 20.0]
    cfg = FaultsConfig()
    plan = draw_fault_plan(FAULTS, cfg, lengths, seed=11)
    for kind in FAULTS:
        kc = getattr(cfg, kind)
        events = [e for e in plan if e.kind == kind]
        # per_row_probability 1: one event per row and place
        assert len(events) == len(lengths) * len(kc.places), kind
        for e in events:
            length = lengths[e.row - 1]
            assert kc.duration_min_s <= e.duration_s <= kc.duration_max_s
            if e.place == "row":
                assert kc.row_fraction_min * length <= e.along_m <= kc.row_fraction_max * length
            else:
                assert length + kc.end_offset_min_m <= e.along_m <= length + kc.end_offset_max_m
    outages = [e for e in plan if e.kind == "gnss_outage"]
    assert all(e.duration_s == 30.0 and e.along_m < 12.0 + 1e-9 for e in outages[:1])
    jumps = [e.magnitude for e in plan if e.kind == "gnss_multipath"]
    assert all(1.0 <= j <= 3.0 for j in jumps)
    slips = [e.magnitude for e in plan if e.kind == "wheel_slip"]
    assert all(0.2 <= s <= 0.5 for s in slips)


# ---------------------------------------------------------------------- sensors


def test_lidar_dropout_silences_the_scan_for_its_duration() -> None:
    rig = _rig(_event("lidar_dropout", 2.0))
    rig.drive(8.0)
    (record,) = rig.sim.faults.log if rig.sim.faults else ()
    stamps = np.array([s.header.stamp_s for s in rig.scans])
    gaps = np.diff(stamps)
    assert 2.0 - 1e-9 <= gaps.max() <= 2.0 + 0.2  # the scans' 10 Hz grid around the window
    silent = (stamps >= record.start_s) & (stamps < record.end_s)
    assert not silent.any()
    assert np.all(gaps[gaps < 1.0] == pytest.approx(0.1))


def test_gnss_outage_is_no_fix_then_fixes_again() -> None:
    rig = _rig(_event("gnss_outage", 3.0))
    rig.drive(8.0)
    (record,) = rig.sim.faults.log if rig.sim.faults else ()
    inside = [f for f in rig.fixes if record.active(f.header.stamp_s)]
    outside = [f for f in rig.fixes if not record.active(f.header.stamp_s)]
    assert len(inside) == pytest.approx(3.0 * 5, abs=1)
    assert all(f.status == NavSatStatus.NO_FIX and math.isnan(f.latitude_deg) for f in inside)
    assert all(f.status == NavSatStatus.GBAS_FIX for f in outside)


def test_gnss_multipath_jumps_the_fix_and_not_its_covariance() -> None:
    angle = 0.7
    rig = _rig(_event("gnss_multipath", 3.0, magnitude=2.0, angle=angle))
    rig.drive(8.0)
    (record,) = rig.sim.faults.log if rig.sim.faults else ()
    origin = rig.world.origin
    truth = np.array(rig.truth)
    errors = []
    for f in rig.fixes:
        e, n = geodetic_to_enu(origin, GeodeticPoint(f.latitude_deg, f.longitude_deg, 0.0))
        k = int(np.argmin(np.abs(truth[:, 0] - f.header.stamp_s)))
        errors.append((record.active(f.header.stamp_s), e - truth[k, 1], n - truth[k, 2], f))
    jumped = np.array([(dx, dy) for a, dx, dy, _f in errors if a])
    clean = np.array([(dx, dy) for a, dx, dy, _f in errors if not a])
    assert np.hypot(*jumped.mean(axis=0)) == pytest.approx(2.0, abs=0.05)
    assert math.atan2(jumped[:, 1].mean(), jumped[:, 0].mean()) == pytest.approx(angle, abs=0.03)
    assert np.abs(clean).max() < 0.1
    sigmas = {round(float(np.sqrt(f.position_covariance[0, 0])), 6) for _a, _x, _y, f in errors}
    assert sigmas == {0.02}  # an RTK fix's covariance throughout
    assert all(f.status == NavSatStatus.GBAS_FIX for _a, _x, _y, f in errors)


def test_wheel_slip_the_wheels_turn_the_robot_lags() -> None:
    rig = _rig(_event("wheel_slip", 3.0, magnitude=0.4))
    rig.drive(10.0)
    (record,) = rig.sim.faults.log if rig.sim.faults else ()
    truth = np.array(rig.truth)
    odom = np.array([(o.header.stamp_s, o.pose.x_m) for o in rig.odom])

    def moved(t0: float, t1: float) -> tuple[float, float]:
        i, j = np.searchsorted(truth[:, 0], [t0, t1])
        a, b = np.searchsorted(odom[:, 0], [t0, t1])
        true_m = float(np.hypot(*(truth[j, 1:3] - truth[i, 1:3])))
        return true_m, float(odom[b, 1] - odom[a, 1])

    true_m, odom_m = moved(record.start_s + 0.5, record.end_s - 0.1)  # after the lag settles
    assert true_m / odom_m == pytest.approx(0.6, abs=0.03)
    true_m, odom_m = moved(record.end_s + 1.0, record.end_s + 3.0)
    assert true_m / odom_m == pytest.approx(1.0, abs=0.03)


def test_imu_bias_adds_to_the_measured_rate_while_active() -> None:
    rig = _rig(_event("imu_bias", 4.0, magnitude=0.01))
    rig.drive(10.0)
    (record,) = rig.sim.faults.log if rig.sim.faults else ()
    rate = np.array([(m.header.stamp_s, m.angular_velocity_z_radps) for m in rig.imu])
    active = np.array([record.active(t) for t in rate[:, 0]])
    # driving straight: the true rate is 0; the model's own bias is ~1e-3 rad/s
    assert rate[active, 1].mean() - rate[~active, 1].mean() == pytest.approx(0.01, abs=1e-3)


def test_a_person_stands_in_the_scan_and_counts_as_a_collision_when_hit() -> None:
    rig = _rig(_event("person", 30.0, magnitude=2.5, angle=1.0))
    rig.drive(3.0)
    assert rig.sim.faults is not None
    (record,) = rig.sim.faults.log
    people = rig.sim.faults.person_circles(rig.clock.now_s)
    assert people.shape == (1, 3)
    gt = rig.sim.ground_truth
    ahead = math.hypot(people[0, 0] - gt.x_m, people[0, 1] - gt.y_m)
    assert 1.2 < ahead < 2.5  # 2.5 m ahead at the trigger, the robot kept driving
    scan = rig.scans[-1]
    plain = rig.sim.true_scan_ranges()
    r = np.asarray(scan.ranges)
    seen = np.isfinite(r) & np.isfinite(plain)
    assert float(np.min(r[seen] - plain[seen])) < -0.5  # the person shadows the plants
    rig.drive(12.0)
    (hit,) = rig.sim.collisions
    assert hit.circle_index == -1
    assert record.active(hit.t_s)


def test_clutter_returns_appear_in_the_free_corridor_ahead() -> None:
    rig = _rig(_event("lidar_clutter", 2.0, magnitude=8.0))
    rig.drive(6.0)
    (record,) = rig.sim.faults.log if rig.sim.faults else ()
    spurious = []
    for scan, t in ((s, s.header.stamp_s) for s in rig.scans):
        r = np.asarray(scan.ranges)
        r = np.where(np.isfinite(r), r, 0.0)
        ang = np.linspace(scan.angle_min_rad, scan.angle_max_rad, len(r))
        near = (r > 0.0) & (np.abs(np.sin(ang) * r) < 0.8) & (np.cos(ang) * r > 0.3)
        spurious.append((record.active(t), int(near.sum())))
    assert all(n == 0 for a, n in spurious if not a)  # the corridor ahead is empty
    assert all(n > 0 for a, n in spurious if a)


def test_teleop_holds_then_backs_up_and_hands_back() -> None:
    rig = _rig(_event("teleop", 2.0, magnitude=0.4))
    rig.drive(9.0)
    (record,) = rig.sim.faults.log if rig.sim.faults else ()
    truth = np.array(rig.truth)

    def x_at(t: float) -> float:
        return float(truth[int(np.searchsorted(truth[:, 0], t)), 1])

    hold_end = record.start_s + 2.0
    assert abs(x_at(hold_end) - x_at(record.start_s + 0.5)) < 0.01  # held still
    assert x_at(record.end_s) - x_at(hold_end) == pytest.approx(-0.4, abs=0.05)
    assert record.end_s - hold_end == pytest.approx(0.4 / 0.2)
    assert x_at(record.end_s + 2.0) > x_at(record.end_s) + 0.5  # the command is back


def test_no_faults_leaves_the_run_bit_identical() -> None:
    a = _rig(_event("lidar_dropout", 1.0))
    a.sim.faults = None
    world = _world()
    bus, tf, clock = Bus(), TfBuffer(), Clock()
    ex = Executor(clock)
    plain = Simulator(world, bus, tf, clock, seed=0)
    plain.attach(ex)
    scans: list[LaserScan] = []
    bus.subscribe("/scan", scans.append)
    a.drive(3.0)
    while clock.now_s < 3.0 - 1e-9:
        bus.publish("/cmd_vel", Twist(SPEED_MPS, 0.0))
        ex.run_until(clock.now_s + 0.05)
    assert np.array_equal(np.asarray(a.scans[-1].ranges), np.asarray(scans[-1].ranges))
    assert a.sim.ground_truth == plain.ground_truth
