"""The deterministic Jackal simulator: physics, sensors and ground truth in sim time.

Tasks on the executor (docs/architecture.md, executor priorities)::

    priority 0   sim.physics   50 Hz   command → kinematics → pose → contacts → encoders
    priority 10  sim.odometry  50 Hz   /odom        (wheel odometry, odom → base_link)
    priority 10  sim.imu       50 Hz   /imu/data
    priority 10  sim.lidar     10–40 Hz /scan       (laser frame, inf = no return)
    priority 10  sim.gnss      5 Hz    /gps/fix

The command applied over a physics step (t − dt, t] is the last ``/cmd_vel`` received
before t (the stack publishes after the physics step of the same instant), unless
a :class:`DisturbanceWindow` is active (its twist replaces the command: the teleop
scenario, §4.2.3). A command older than ``cmd_timeout_s`` is none: the robot brakes
to rest on its own ramp (:func:`~vinenav.sim.kinematics.brake_velocity`), as a base
whose watchdog fired. Contact of the
footprint with any circle is one :class:`CollisionEvent`; the robot stops and stays
stopped. Ground truth (``ground_truth``, ``true_twist``, ``collisions``) is for the
evaluation only and never published on the stack's topics. With
``tf_mode="ground_truth"`` the sim also sets ``map → odom`` = identity and
``odom → base_link`` = the true pose, to test one layer in isolation.

Randomness: one ``SeedSequence(seed)`` spawns an independent stream per sensor, so
the same seed and command sequence give bit-identical runs.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import replace
from typing import Literal

import numpy as np

from vinenav.core.bus import Bus
from vinenav.core.clock import Clock
from vinenav.core.executor import Executor
from vinenav.core.geometry import Pose2D
from vinenav.core.messages import Header, LaserScan, Odometry, Twist
from vinenav.core.tf import TfBuffer
from vinenav.sim.collision import FootprintChecker, rectangle_clearance_m
from vinenav.sim.config import SimConfig, resolve_sim_config
from vinenav.sim.events import CollisionEvent, DisturbanceWindow, SimError
from vinenav.sim.fault_injector import FaultInjector
from vinenav.sim.gnss import GnssModel, no_fix_message
from vinenav.sim.imu import ImuModel
from vinenav.sim.kinematics import brake_velocity, integrate_arc, step_velocity
from vinenav.sim.lidar import LidarCaster, beam_angles
from vinenav.sim.odometry import WheelOdometry
from vinenav.sim.spatial import NearList
from vinenav.world.model import World

TfMode = Literal["none", "ground_truth"]


def _diag3(a: float, b: float, c: float) -> np.ndarray:
    return np.array([[a, 0.0, 0.0], [0.0, b, 0.0], [0.0, 0.0, c]])


class Simulator:
    """A Jackal in a vineyard world, driven by ``/cmd_vel``, publishing its sensors."""

    def __init__(
        self,
        world: World,
        bus: Bus,
        tf: TfBuffer,
        clock: Clock,
        *,
        config: SimConfig | None = None,
        seed: int = 0,
        tf_mode: TfMode = "none",
        faults: FaultInjector | None = None,
    ) -> None:
        if tf_mode not in ("none", "ground_truth"):
            raise SimError(f"tf_mode must be 'none' or 'ground_truth', got {tf_mode!r}")
        if seed < 0:
            raise SimError(f"seed must be >= 0, got {seed}")
        self.world = world
        self.bus = bus
        self.tf = tf
        self.clock = clock
        # Given a config, it is final (the caller applied the world file's keys, e.g.
        # MissionStack before its scenario); without one, the defaults and the world's.
        self.config = (
            config if config is not None else resolve_sim_config(SimConfig(), world.config)
        )
        self.seed = seed
        self.tf_mode: TfMode = tf_mode
        #: The run's faults (sim/faults.py), or None: then nothing is injected or drawn.
        self.faults = faults

        streams = [np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(4)]
        cfg = self.config
        self.odometry = WheelOdometry(cfg.odometry, cfg.robot.track_m, streams[0])
        self.imu = ImuModel(cfg.imu, streams[1])
        self._lidar_rng = streams[2]
        self.gnss = GnssModel(cfg.gnss, world.origin, streams[3], bounds=world.bounds())

        self.ground_truth: Pose2D = world.start_pose()
        self.true_twist = Twist()
        self._wheel_twist = (0.0, 0.0)
        self.collisions: list[CollisionEvent] = []
        self.stopped = False
        self.steps = 0

        lidar = cfg.lidar
        self.laser_mount = Pose2D(
            lidar.mount_x_m, lidar.mount_y_m, math.radians(lidar.mount_yaw_deg)
        )
        self.beam_angles_rad = beam_angles(lidar.fov_rad, lidar.n_beams)
        self._caster = LidarCaster(self.beam_angles_rad)
        self._index_world(world)
        self._cmd = Twist()
        self._cmd_stamp_s = -math.inf
        self._disturbances: tuple[DisturbanceWindow, ...] = ()
        self._last_physics_s: float | None = None
        self._last_imu_s: float | None = None
        self._accel = (0.0, 0.0)
        self._in_contact = False
        touching, _clearance = self._footprint.contacts(self.ground_truth)
        if len(touching):
            pose = self.ground_truth
            v = world.config.vineyard
            band_m = max(v.canopy_thickness_m, 2.0 * (v.trunk_radius_m + v.lateral_jitter_m))
            free_m = (v.row_spacing_m - band_m - cfg.robot.footprint_width_m) / 2.0
            raise SimError(
                f"world {world.name!r}: the start pose ({pose.x_m:.3f}, {pose.y_m:.3f}) puts the"
                f" footprint on circle {int(touching[0])}; |start.lateral_offset_m| must stay"
                f" below {free_m:.3f} m in these rows, or widen vineyard.row_spacing_m"
            )
        bus.subscribe("/cmd_vel", self._on_cmd_vel)

    def _index_world(self, world: World) -> None:
        cfg = self.config
        # The plants a scan can reach: a few thousand of a big world's ten thousand.
        self._in_range = NearList(world.circles, cfg.lidar.range_max_m)
        self._footprint = FootprintChecker(
            world.circles, cfg.robot.footprint_length_m, cfg.robot.footprint_width_m
        )

    def replace_world(self, world: World) -> None:
        """Swap the world under the running sim: obstacles taken away or put in a row."""
        self.world = world
        self._index_world(world)

    # ------------------------------------------------------------------ wiring
    def attach(self, executor: Executor) -> None:
        """Register physics (priority 0) and sensors (priority 10); publish static TF."""
        now = self.clock.now_s
        self.tf.set_transform("base_link", "laser", self.laser_mount, now, static=True)
        if self.tf_mode == "ground_truth":
            self.tf.set_transform("map", "odom", Pose2D(), now, static=True)
            self.tf.set_transform("odom", "base_link", self.ground_truth, now)
        cfg = self.config
        executor.add_task("sim.physics", cfg.physics_rate_hz, self.step_physics, priority=0)
        executor.add_task("sim.odometry", cfg.odometry.rate_hz, self.publish_odometry, priority=10)
        executor.add_task("sim.imu", cfg.imu.rate_hz, self.publish_imu, priority=10)
        executor.add_task("sim.lidar", cfg.lidar.rate_hz, self.publish_scan, priority=10)
        executor.add_task("sim.gnss", cfg.gnss.rate_hz, self.publish_fix, priority=10)

    def set_disturbances(self, windows: Sequence[DisturbanceWindow]) -> None:
        """Replace the injected teleop windows (they override /cmd_vel while active)."""
        self._disturbances = tuple(windows)

    def _on_cmd_vel(self, msg: Twist) -> None:
        self._cmd = msg
        self._cmd_stamp_s = self.clock.now_s

    def _disturbance_at(self, t_s: float) -> Twist | None:
        """The operator of the ``teleop`` fault or the disturbance active at ``t_s``."""
        if self.faults is not None:
            operator = self.faults.command(t_s, self.ground_truth)
            if operator is not None:
                return operator
        for window in self._disturbances:
            if window.active(t_s):
                return window.twist
        return None

    def _timed_out(self, t_s: float) -> bool:
        timeout = self.config.robot.cmd_timeout_s
        return timeout > 0.0 and t_s - self._cmd_stamp_s > timeout + 1e-9

    def braking(self, t_s: float) -> bool:
        """True when the base's watchdog stops the robot at ``t_s``: no disturbance, and
        the last /cmd_vel asked for motion and is older than ``cmd_timeout_s``. (After a
        zero command the timeout changes nothing: the robot was already told to stop.)"""
        return self._cmd != Twist() and self._disturbance_at(t_s) is None and self._timed_out(t_s)

    def command_at(self, t_s: float) -> Twist:
        """The command in force at ``t_s``: the operator of the ``teleop`` fault, a
        disturbance, the last /cmd_vel, or zero."""
        disturbance = self._disturbance_at(t_s)
        if disturbance is not None:
            return disturbance
        if self._timed_out(t_s):
            return Twist()
        return self._cmd

    # ----------------------------------------------------------------- physics
    def step_physics(self, now_s: float) -> None:
        """Advance the true state from the previous physics step to ``now_s``."""
        last = self._last_physics_s
        self._last_physics_s = now_s
        if last is None:
            self._check_contact(now_s)
            self._publish_true_tf(now_s)
            return
        dt = now_s - last
        if dt <= 0.0:
            return
        self.steps += 1
        if self.stopped:
            self.true_twist = Twist()
            self._wheel_twist = (0.0, 0.0)
            self._accel = (0.0, 0.0)
            self.odometry.update(0.0, 0.0, dt)
            self._publish_true_tf(now_s)
            return
        v0, w0 = self._wheel_twist
        robot = self.config.robot
        if self.braking(last):
            v, w = brake_velocity(v0, w0, robot, dt)
        else:
            cmd = self.command_at(last)
            v, w = step_velocity(v0, w0, cmd.linear_x_mps, cmd.angular_z_radps, robot, dt)
        self._wheel_twist = (v, w)
        # wheel_slip: the wheels (and the encoders) turn, the robot moves 1 − slip of it.
        keep = 1.0 if self.faults is None else 1.0 - self.faults.slip(last)
        vt, wt = v * keep, w * keep
        vt0 = self.true_twist.linear_x_mps
        self.ground_truth = integrate_arc(self.ground_truth, vt, wt, dt)
        self.true_twist = Twist(vt, wt)
        self._accel = ((vt - vt0) / dt, vt * wt)
        self.odometry.update(v * dt, w * dt, dt)
        if self.faults is not None:
            self.faults.update(now_s, self.ground_truth)
        self._check_contact(now_s)
        self._publish_true_tf(now_s)

    def _check_contact(self, now_s: float) -> None:
        idx, clearance = self._footprint.contacts(self.ground_truth)
        if self.faults is not None:  # the person of the `person` fault: index −1
            people = self.faults.person_circles(now_s)
            if len(people):
                fp = self.config.robot
                gap = rectangle_clearance_m(
                    people, self.ground_truth, fp.footprint_length_m / 2, fp.footprint_width_m / 2
                )
                hit = gap <= 0.0
                idx = np.concatenate([idx, np.full(int(hit.sum()), -1, dtype=idx.dtype)])
                clearance = np.concatenate([clearance, gap[hit]])
        touching = len(idx) > 0
        if touching and not self._in_contact:
            deepest = int(idx[int(np.argmin(clearance))])
            pose = self.ground_truth
            self.collisions.append(CollisionEvent(now_s, pose.x_m, pose.y_m, deepest))
            self.stopped = True
            self.true_twist = Twist()
            self._wheel_twist = (0.0, 0.0)
        self._in_contact = touching

    def _publish_true_tf(self, now_s: float) -> None:
        if self.tf_mode == "ground_truth":
            self.tf.set_transform("odom", "base_link", self.ground_truth, now_s)

    # ----------------------------------------------------------------- sensors
    def publish_odometry(self, now_s: float) -> None:
        """Publish /odom: wheel odometry pose in ``odom`` and body twist."""
        odo = self.odometry
        var_v, var_w = odo.twist_variances()
        msg = Odometry(
            header=Header(now_s, "odom"),
            child_frame_id="base_link",
            pose=odo.pose,
            twist=Twist(odo.v_mps, odo.w_radps),
            pose_covariance=_diag3(
                odo.variance_xy_m2 + 1e-9, odo.variance_xy_m2 + 1e-9, odo.variance_yaw_rad2 + 1e-9
            ),
            twist_covariance=_diag3(var_v, 1e-9, var_w),
        )
        self.bus.publish("/odom", msg)

    def publish_imu(self, now_s: float) -> None:
        """Publish /imu/data."""
        dt = 0.0 if self._last_imu_s is None else now_s - self._last_imu_s
        self._last_imu_s = now_s
        gt = self.ground_truth
        msg = self.imu.measure(
            now_s, gt.yaw_rad, self.true_twist.angular_z_radps, self._accel[0], self._accel[1], dt
        )
        bias = 0.0 if self.faults is None else self.faults.gyro_bias_radps(now_s)
        if bias != 0.0:  # imu_bias: the covariance does not show it
            msg = replace(msg, angular_velocity_z_radps=msg.angular_velocity_z_radps + bias)
        self.bus.publish("/imu/data", msg)

    def true_scan_ranges(self) -> np.ndarray:
        """Noise-free ranges (m) from the true laser pose (evaluation and tests)."""
        laser = self.ground_truth.compose(self.laser_mount)
        circles = self._in_range.around(laser.x_m, laser.y_m)
        return self._caster.cast(circles, laser, self.config.lidar.range_max_m)

    def _scan_ranges(self, now_s: float) -> np.ndarray:
        """The true ranges with what the faults add (a person, clutter) in front."""
        ranges = self.true_scan_ranges()
        if self.faults is None:
            return ranges
        extra = self.faults.extra_circles(now_s, self.ground_truth)
        if len(extra):
            laser = self.ground_truth.compose(self.laser_mount)
            np.minimum(
                ranges, self._caster.cast(extra, laser, self.config.lidar.range_max_m), out=ranges
            )
        return ranges

    def publish_scan(self, now_s: float) -> None:
        """Publish /scan in ``laser``: +inf no return, −inf closer than range_min (REP 117)."""
        if self.faults is not None and self.faults.scan_silent(now_s):
            return  # lidar_dropout
        cfg = self.config.lidar
        ranges = self._scan_ranges(now_s)
        noise = self._lidar_rng.standard_normal(len(ranges))
        noise *= cfg.noise_std_m
        ranges += noise  # inf (no return) stays inf
        ranges[ranges > cfg.range_max_m] = np.inf
        ranges[ranges < cfg.range_min_m] = -np.inf
        angles = self.beam_angles_rad
        msg = LaserScan(
            header=Header(now_s, "laser"),
            angle_min_rad=float(angles[0]),
            angle_max_rad=float(angles[-1]),
            angle_increment_rad=float(angles[1] - angles[0]),
            time_increment_s=0.0,
            scan_time_s=1.0 / cfg.rate_hz,
            range_min_m=cfg.range_min_m,
            range_max_m=cfg.range_max_m,
            ranges=ranges,
        )
        self.bus.publish("/scan", msg)

    def publish_fix(self, now_s: float) -> None:
        """Publish /gps/fix."""
        gt = self.ground_truth
        xy = np.array([[gt.x_m, gt.y_m]])
        under = bool(self.world.in_vine_block(xy)[0])
        if self.faults is None:
            self.bus.publish("/gps/fix", self.gnss.measure(now_s, gt.x_m, gt.y_m, under))
            return
        no_fix, dx, dy = self.faults.gnss_state(now_s)  # gnss_outage, gnss_multipath
        fix = self.gnss.measure(now_s, gt.x_m + dx, gt.y_m + dy, under)
        self.bus.publish("/gps/fix", no_fix_message(now_s) if no_fix else fix)
