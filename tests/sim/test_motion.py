"""Kinematics limits, collisions, command timeout and teleop disturbances."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tests.sim.helpers import Rig, make_rig, make_world
from vinenav.core.messages import Twist
from vinenav.sim import DisturbanceWindow, RobotConfig, SimConfig, SimError
from vinenav.world import CircleKind


def drive(rig: Rig, twist: Twist, until_s: float) -> list[tuple[float, float, float]]:
    """Publish ``twist`` at 20 Hz (as the controller does) and log (t, v, ω) per physics step."""
    log: list[tuple[float, float, float]] = []
    rig.executor.add_task(
        "test.cmd", 20.0, lambda _t: rig.bus.publish("/cmd_vel", twist), priority=40
    )
    rig.executor.add_task(
        "test.log",
        50.0,
        lambda t: log.append(
            (t, rig.sim.true_twist.linear_x_mps, rig.sim.true_twist.angular_z_radps)
        ),
        priority=90,
    )
    rig.executor.run_until(until_s)
    return log


def test_velocity_limits() -> None:
    rig = make_rig()
    log = drive(rig, Twist(5.0, 0.0), 3.0)
    v = np.array([row[1] for row in log])
    assert np.max(v) <= 2.0 + 1e-12
    assert v[-1] == pytest.approx(2.0, abs=1e-6)
    rig2 = make_rig()
    w = np.array([row[2] for row in drive(rig2, Twist(0.0, -10.0), 2.0)])
    assert np.min(w) >= -4.0 - 1e-12
    assert w[-1] == pytest.approx(-4.0, abs=1e-6)
    assert rig2.sim.collisions == []  # turning in place in the corridor is free


def test_acceleration_limit_and_lag() -> None:
    robot = RobotConfig(max_linear_accel_mps2=1.0, response_time_constant_s=0.0)
    rig = make_rig(config=SimConfig(robot=robot))
    v = np.array([row[1] for row in drive(rig, Twist(1.0, 0.0), 1.5)])
    assert np.max(np.diff(v)) <= 1.0 * 0.02 + 1e-12
    assert v[25] == pytest.approx(0.5, abs=0.021)  # 0.5 s at 1 m/s²
    lagged = make_rig()  # τ = 0.1 s: 63 % of a step after one time constant
    v2 = {round(t, 3): vv for t, vv, _w in drive(lagged, Twist(1.0, 0.0), 1.0)}
    assert v2[0.12] == pytest.approx(1.0 - math.exp(-1.0), abs=0.08)
    assert v2[1.0] == pytest.approx(1.0, abs=1e-3)


def test_driving_into_a_wall_is_one_collision_and_stops() -> None:
    rig = make_rig(make_world(vineyard={"canopy_density": 1.0}, start={"yaw_offset_deg": 90.0}))
    drive(rig, Twist(0.5, 0.0), 6.0)
    assert len(rig.sim.collisions) == 1
    event = rig.sim.collisions[0]
    assert rig.sim.stopped
    assert 1.0 < event.t_s < 3.0
    # the footprint front (0.254 m) meets the canopy band edge (1.15 m) of row 1's left wall
    assert 1.15 - 0.254 - 0.03 < event.y_m < 1.15 - 0.254 + 0.05
    world = rig.world
    assert world.circle_walls[event.circle_index] == world.rows[0].left_wall
    assert world.circle_kinds[event.circle_index] in (CircleKind.CANOPY, CircleKind.TRUNK)
    pose = rig.sim.ground_truth
    assert (pose.x_m, pose.y_m) == pytest.approx((event.x_m, event.y_m))
    assert rig.sim.true_twist == Twist()


def test_obstacle_in_the_row_is_hit() -> None:
    world = make_world(obstacles=[{"x_m": 4.0, "y_m": 0.1, "radius_m": 0.2}])
    rig = make_rig(world)
    drive(rig, Twist(1.0, 0.0), 6.0)
    assert len(rig.sim.collisions) == 1
    event = rig.sim.collisions[0]
    assert world.circle_kinds[event.circle_index] == CircleKind.OBSTACLE
    assert event.x_m == pytest.approx(4.0 - 0.2 - 0.254, abs=0.05)


def test_command_timeout_stops_the_robot() -> None:
    rig = make_rig()
    rig.bus.publish("/cmd_vel", Twist(0.5, 0.0))
    rig.executor.run_until(0.2)
    assert rig.sim.true_twist.linear_x_mps > 0.3
    rig.executor.run_until(1.5)
    assert rig.sim.true_twist.linear_x_mps == pytest.approx(0.0, abs=1e-4)
    assert not rig.sim.stopped


def _silenced(rig: Rig, twist: Twist, silent_from_s: float, until_s: float) -> dict[float, Twist]:
    """``twist`` at 20 Hz until ``silent_from_s`` (a stack killed), the true twist per step."""
    log: dict[float, Twist] = {}

    def command(t_s: float) -> None:
        if t_s < silent_from_s - 1e-9:
            rig.bus.publish("/cmd_vel", twist)

    rig.executor.add_task("test.cmd", 20.0, command, priority=40)
    rig.executor.add_task(
        "test.log", 50.0, lambda t: log.__setitem__(round(t, 3), rig.sim.true_twist), priority=90
    )
    rig.executor.run_until(until_s)
    return log


def test_command_timeout_brakes_to_exact_rest_on_the_ramp() -> None:
    # The last command at 1.95 s; the timeout (0.2 s) has passed at the physics step
    # of 2.16 s, so the step (2.16, 2.18] is the first braked one: 0.5 m/s and
    # 0.4 rad/s lose 2.5·0.02 = 0.05 m/s and 5·0.02 = 0.1 rad/s per step, so ω is 0
    # from 2.24 s and v from 2.16 + 10·0.02 = 2.36 s: 0.41 s after the last command.
    robot = RobotConfig()
    assert (robot.cmd_timeout_s, robot.brake_decel_mps2, robot.brake_decel_radps2) == (
        0.2,
        2.5,
        5.0,
    )
    log = _silenced(make_rig(), Twist(0.5, 0.4), 2.0, 3.0)
    assert log[2.16].linear_x_mps == pytest.approx(0.5, abs=1e-6)
    assert log[2.18].linear_x_mps == pytest.approx(0.45, abs=1e-6)
    assert log[2.22].angular_z_radps == pytest.approx(0.1, abs=1e-6)
    assert log[2.24].angular_z_radps == 0.0
    assert log[2.34].linear_x_mps == pytest.approx(0.05, abs=1e-6)
    for t in (2.36, 2.5, 3.0):
        assert log[t] == Twist()  # exactly at rest, and it stays there


def test_a_zero_command_is_not_braked_by_the_timeout() -> None:
    # The stack said stop, then went silent: the timeout changes nothing, the lag
    # of the speed loop goes on (v = 0.5·e^(−t/τ) after the zero at 1.0 s).
    rig = make_rig()
    log: dict[float, float] = {}

    def command(t_s: float) -> None:
        if t_s < 1.0 - 1e-9:
            rig.bus.publish("/cmd_vel", Twist(0.5, 0.0))
        elif t_s < 1.0 + 1e-9:
            rig.bus.publish("/cmd_vel", Twist())

    rig.executor.add_task("test.cmd", 20.0, command, priority=40)
    rig.executor.add_task(
        "test.log",
        50.0,
        lambda t: log.__setitem__(round(t, 3), rig.sim.true_twist.linear_x_mps),
        priority=90,
    )
    rig.executor.run_until(2.0)
    v1 = log[1.02]
    for k in (10, 20, 40):  # 0.2, 0.4, 0.8 s after: beyond the timeout, still the lag
        assert log[round(1.02 + 0.02 * k, 3)] == pytest.approx(v1 * math.exp(-0.2 * k), rel=1e-9)


def test_braking_stays_within_the_controller_acceleration_limit() -> None:
    # A base limited to 1 m/s² brakes at 1 m/s² (0.02 m/s per step), not at 2.5.
    robot = RobotConfig(max_linear_accel_mps2=1.0, response_time_constant_s=0.0)
    log = _silenced(make_rig(config=SimConfig(robot=robot)), Twist(0.5, 0.0), 2.0, 3.0)
    assert log[2.16].linear_x_mps == pytest.approx(0.5, abs=1e-6)
    assert log[2.18].linear_x_mps == pytest.approx(0.48, abs=1e-6)


def test_disturbance_window_overrides_the_command() -> None:
    rig = make_rig()
    rig.sim.set_disturbances([DisturbanceWindow(1.0, 1.5, Twist(0.0, 1.0))])
    yaws: dict[float, float] = {}
    rig.executor.add_task(
        "test.yaw",
        10.0,
        lambda t: yaws.__setitem__(round(t, 3), rig.sim.ground_truth.yaw_rad),
        priority=90,
    )
    drive(rig, Twist(0.4, 0.0), 3.0)
    assert yaws[1.0] == pytest.approx(0.0, abs=1e-12)
    assert yaws[3.0] == pytest.approx(0.5, abs=0.03)  # 0.5 s at 1 rad/s, with the lag
    assert rig.sim.collisions == []


def test_bad_disturbance_window() -> None:
    with pytest.raises(SimError):
        DisturbanceWindow(2.0, 1.0, Twist())
    with pytest.raises(SimError):
        DisturbanceWindow(0.0, math.inf, Twist())


def test_footprint_prefilter_matches_exhaustive_check() -> None:
    from vinenav.core.geometry import Pose2D
    from vinenav.sim.collision import FootprintChecker, rectangle_clearance_m

    world = make_world(vineyard={"canopy_density": 0.8})
    checker = FootprintChecker(world.circles, 0.508, 0.430)
    rng = np.random.default_rng(2)
    pose = Pose2D(0.0, 0.0, 0.0)
    touched = 0
    for _ in range(3000):  # a random walk across walls and rows
        pose = Pose2D(
            pose.x_m + rng.normal(0.02, 0.05),
            pose.y_m + rng.normal(0.0, 0.05),
            pose.yaw_rad + rng.normal(0.0, 0.1),
        )
        idx, _clearance = checker.contacts(pose)
        every = np.flatnonzero(rectangle_clearance_m(world.circles, pose, 0.254, 0.215) <= 0.0)
        np.testing.assert_array_equal(np.sort(idx), every)
        touched += len(every) > 0
    assert touched > 100


def test_start_pose_on_a_vine_is_refused() -> None:
    # thesis world: canopy band inner edge 1.15 m from the centre line, robot half width 0.215
    with pytest.raises(SimError, match="start pose"):
        make_rig(make_world(vineyard={"canopy_density": 1.0}, start={"lateral_offset_m": -1.0}))
    rig = make_rig(make_world(vineyard={"canopy_density": 1.0}, start={"lateral_offset_m": -0.9}))
    assert rig.sim.collisions == []
