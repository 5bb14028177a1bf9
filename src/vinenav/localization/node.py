"""The localization node: an ``odom`` EKF and, with GNSS, a ``map`` EKF (REP 105).

robot_localization's usual pair, in 2D::

    /odom (wheel twist) ─┐
    /imu/data (yaw rate) ┼─► odom EKF ─► TF odom→base_link, /odometry/filtered
                         │
    /imu/data (abs. yaw) ┼─► map EKF  ─► TF map→odom (= T_map_base ∘ T_odom_base⁻¹),
    /gps/fix (→ map ENU) ┘                /odometry/global

Messages are queued by the bus callbacks and fused in stamp order at the node's rate
(50 Hz, executor priority 20): each filter predicts to a measurement's stamp, fuses
it, and finally predicts to now. The map filter starts from the first fix with
status ≠ NO_FIX and σ ≤ ``gnss_init_max_sigma_m`` and the IMU's absolute yaw (as
navsat_transform); wheel odometry starts at (0, 0, 0) in ``odom`` and the map filter
carries the offset through map→odom. NO_FIX messages are skipped, GNSS and IMU yaw
outliers are gated (Mahalanobis). Without GNSS the mission publishes map→odom = identity.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from vinenav.core.bus import Bus
from vinenav.core.clock import Clock
from vinenav.core.executor import Executor
from vinenav.core.geodesy import GeodeticPoint
from vinenav.core.geometry import Pose2D
from vinenav.core.messages import Header, Imu, NavSatFix, Odometry, Twist
from vinenav.core.tf import TfBuffer
from vinenav.localization.config import LocalizationConfig
from vinenav.localization.ekf import PlanarEkf, StateIndex
from vinenav.localization.errors import LocalizationError
from vinenav.localization.gnss import fix_to_map, has_fix, horizontal_covariance_m2
from vinenav.localization.measurement import position_measurement

# State indices as plain ints (the measurements index the state with them per message).
_VX = int(StateIndex.VX)
_YAW = int(StateIndex.YAW)
_WZ = int(StateIndex.WZ)
_GYRO_BIAS = int(StateIndex.GYRO_BIAS)

Measurement = Odometry | Imu | NavSatFix


@dataclass(slots=True)
class FusionCounts:
    """Accepted and rejected measurements per input, for diagnostics and tests."""

    accepted: dict[str, int] = field(default_factory=dict)
    rejected: dict[str, int] = field(default_factory=dict)
    skipped_no_fix: int = 0

    def count(self, name: str, accepted: bool) -> None:
        """Count one update outcome of ``name``."""
        table = self.accepted if accepted else self.rejected
        table[name] = table.get(name, 0) + 1


class _TimedFilter:
    """A :class:`PlanarEkf` with its own filter time, and its measurement settings."""

    def __init__(self, ekf: PlanarEkf, t_s: float, name: str, *, estimate_gyro_bias: bool) -> None:
        self.ekf = ekf
        self.t_s = t_s
        self.twist_count = f"{name}/odom_twist"
        """Key of the wheel-twist outcomes in :class:`FusionCounts`."""
        self.rate_count = f"{name}/imu_rate"
        """Key of the gyro-rate outcomes in :class:`FusionCounts`."""
        self.rate_plus_index = _GYRO_BIAS if estimate_gyro_bias else None
        """The gyro measures wz + b_wz when the filter estimates the bias, else wz."""

    def predict_to(self, t_s: float) -> None:
        if t_s > self.t_s:
            self.ekf.predict(t_s - self.t_s)
            self.t_s = t_s


class Localization:
    """The odom (and map) EKFs on the bus; ``attach`` schedules them at 50 Hz."""

    def __init__(
        self,
        bus: Bus,
        tf: TfBuffer,
        clock: Clock,
        config: LocalizationConfig | None = None,
        *,
        use_gnss: bool,
        origin: GeodeticPoint | None,
    ) -> None:
        if use_gnss and origin is None:
            raise LocalizationError("GNSS fusion needs the world's geodetic origin")
        self.config = config or LocalizationConfig()
        self.bus = bus
        self.tf = tf
        self.clock = clock
        self.use_gnss = use_gnss
        self.origin = origin
        self.counts = FusionCounts()
        cfg = self.config
        self.odom = _TimedFilter(
            PlanarEkf(cfg.process_noise.diagonal(), cfg.initial_sigma.variances()),
            clock.now_s,
            "odom",
            estimate_gyro_bias=cfg.odom_estimate_gyro_bias,
        )
        self.map: _TimedFilter | None = None
        sensors = cfg.sensors
        # Per-config constants of the measurement noise (the config is frozen).
        self._twist_floor_var = (
            sensors.odom_vx_std_mps**2,
            sensors.odom_vy_std_mps**2,
            sensors.odom_wz_std_radps**2,
        )
        self._imu_rate_var = sensors.imu_rate_std_radps**2
        self._imu_yaw_var = sensors.imu_yaw_std_rad**2
        self._queue: list[tuple[float, int, Measurement]] = []
        self._seq = 0
        self._last_imu: Imu | None = None
        bus.subscribe("/odom", self._enqueue)
        bus.subscribe("/imu/data", self._enqueue)
        if use_gnss:
            bus.subscribe("/gps/fix", self._enqueue)

    # ------------------------------------------------------------------ wiring
    def attach(self, executor: Executor) -> None:
        """Run :meth:`step` at ``frequency_hz`` with priority 20 (after the sensors)."""
        executor.add_task("localization", self.config.frequency_hz, self.step, priority=20)

    def _enqueue(self, msg: Measurement) -> None:
        self._queue.append((msg.header.stamp_s, self._seq, msg))
        self._seq += 1

    # ------------------------------------------------------------------ queries
    @property
    def odom_pose(self) -> Pose2D:
        """T_odom_base estimated by the odom filter."""
        return self.odom.ekf.pose

    @property
    def map_pose(self) -> Pose2D | None:
        """T_map_base estimated by the map filter (None before its first fix)."""
        return None if self.map is None else self.map.ekf.pose

    # ------------------------------------------------------------------ the step
    def step(self, now_s: float) -> None:
        """Fuse the queued measurements in stamp order, predict to now, publish."""
        queue, self._queue = self._queue, []
        queue.sort()  # by (stamp, seq): seq is unique, so the messages are never compared
        for stamp_s, _seq, msg in queue:
            if isinstance(msg, Odometry):
                self._fuse_twist(msg, stamp_s)
            elif isinstance(msg, Imu):
                self._fuse_imu(msg, stamp_s)
            else:
                self._fuse_fix(msg, stamp_s)
        self.odom.predict_to(now_s)
        if self.map is not None:
            self.map.predict_to(now_s)
        self._publish(now_s)

    def _filters(self) -> tuple[_TimedFilter, ...]:
        return (self.odom,) if self.map is None else (self.odom, self.map)

    def _fuse_twist(self, msg: Odometry, stamp_s: float) -> None:
        sensors = self.config.sensors
        twist = msg.twist
        wz = twist.angular_z_radps
        var_vx, var_vy, var_wz = self._twist_floor_var
        var_wz += (sensors.odom_wz_scale_std * wz) ** 2
        if sensors.use_message_covariance:
            # The configured wheel noise is a floor: encoders cannot see their own slip.
            msg_vx, msg_vy, msg_wz = (
                np.asarray(msg.twist_covariance, dtype=np.float64).diagonal()[:3].tolist()
            )
            var_vx = max(var_vx, msg_vx if math.isfinite(msg_vx) else 0.0)
            var_vy = max(var_vy, msg_vy if math.isfinite(msg_vy) else 0.0)
            var_wz = max(var_wz, msg_wz if math.isfinite(msg_wz) else 0.0)
        z = (twist.linear_x_mps, twist.linear_y_mps, wz)
        var = (var_vx, var_vy, var_wz)
        threshold = self.config.odom_twist_rejection_threshold
        count = self.counts.count
        for flt in self._filters():
            flt.predict_to(stamp_s)
            accepted = flt.ekf.update_block(z, var, _VX, threshold=threshold)
            count(flt.twist_count, accepted)

    def _fuse_imu(self, msg: Imu, stamp_s: float) -> None:
        sensors = self.config.sensors
        self._last_imu = msg
        rate_var = self._imu_rate_var
        yaw_var = self._imu_yaw_var
        if sensors.use_message_covariance:
            if msg.angular_velocity_variance_radps2 > 0.0:
                rate_var = msg.angular_velocity_variance_radps2
            if msg.orientation_variance_rad2 > 0.0:
                yaw_var = msg.orientation_variance_rad2
        rate = msg.angular_velocity_z_radps
        threshold = self.config.imu_rate_rejection_threshold
        count = self.counts.count
        for flt in self._filters():
            flt.predict_to(stamp_s)
            accepted = flt.ekf.update_component(
                rate, rate_var, _WZ, plus_index=flt.rate_plus_index, threshold=threshold
            )
            count(flt.rate_count, accepted)
        if self.map is not None and self.config.fuse_imu_yaw_in_map:
            accepted = self.map.ekf.update_component(
                msg.orientation_yaw_rad,
                yaw_var,
                _YAW,
                wrap=True,
                threshold=self.config.imu_yaw_rejection_threshold,
            )
            count("map/imu_yaw", accepted)

    def _antenna_offset(self) -> tuple[float, float]:
        cfg = self.config
        if self.tf.can_transform(cfg.base_link_frame, cfg.gps_frame):
            off = self.tf.lookup(cfg.base_link_frame, cfg.gps_frame)
            return off.x_m, off.y_m
        return 0.0, 0.0

    def _fix_covariance(self, msg: NavSatFix) -> np.ndarray:
        cov = horizontal_covariance_m2(msg) if self.config.sensors.use_message_covariance else None
        if cov is None:
            return np.eye(2) * self.config.sensors.gnss_std_m**2
        return cov

    def _fuse_fix(self, msg: NavSatFix, stamp_s: float) -> None:
        if not has_fix(msg) or self.origin is None:
            self.counts.skipped_no_fix += 1
            return
        east, north = fix_to_map(msg, self.origin)
        R = self._fix_covariance(msg)
        offset = self._antenna_offset()
        if self.map is None:
            self._initialise_map(east, north, R, offset, stamp_s)
            return
        self.map.predict_to(stamp_s)
        h, H = position_measurement(self.map.ekf.x, offset)
        out = self.map.ekf.update(
            np.array([east, north]), H, R, h=h, threshold=self.config.gnss_rejection_threshold
        )
        self.counts.count("map/gnss", out.accepted)

    def _initialise_map(
        self,
        east: float,
        north: float,
        R: np.ndarray,
        offset: tuple[float, float],
        stamp_s: float,
    ) -> None:
        """navsat_transform's start: position from the fix, heading from the IMU."""
        imu = self._last_imu
        sigma_m = math.sqrt(float(np.max(np.linalg.eigvalsh(R))))
        if imu is None or sigma_m > self.config.gnss_init_max_sigma_m:
            return
        self.odom.predict_to(stamp_s)
        yaw = imu.orientation_yaw_rad
        c, s = math.cos(yaw), math.sin(yaw)
        state = self.odom.ekf.x.copy()
        state[StateIndex.X] = east - (c * offset[0] - s * offset[1])
        state[StateIndex.Y] = north - (s * offset[0] + c * offset[1])
        state[StateIndex.YAW] = yaw
        yaw_sigma = (
            math.sqrt(imu.orientation_variance_rad2)
            if imu.orientation_variance_rad2 > 0.0
            else self.config.sensors.imu_yaw_std_rad
        )
        cfg = self.config
        ekf = PlanarEkf(
            cfg.process_noise.diagonal(),
            cfg.initial_sigma.variances(position_m=sigma_m, yaw_rad=yaw_sigma),
            state,
        )
        ekf.P[3:, 3:] = self.odom.ekf.P[3:, 3:]
        self.map = _TimedFilter(ekf, stamp_s, "map", estimate_gyro_bias=cfg.map_estimate_gyro_bias)
        self.counts.count("map/gnss_init", True)

    # ------------------------------------------------------------------ output
    def _odometry(self, flt: PlanarEkf, frame: str, now_s: float) -> tuple[Pose2D, Odometry]:
        """The filter's pose and its Odometry message."""
        x_m, y_m, yaw_rad, vx, vy, wz, _ = flt.x.tolist()
        pose = Pose2D(x_m, y_m, yaw_rad)
        P = flt.P.copy()  # one copy; the message holds views of its two blocks
        return pose, Odometry(
            header=Header(now_s, frame),
            child_frame_id=self.config.base_link_frame,
            pose=pose,
            twist=Twist(linear_x_mps=vx, angular_z_radps=wz, linear_y_mps=vy),
            pose_covariance=P[:3, :3],
            twist_covariance=P[3:6, 3:6],
        )

    def _publish(self, now_s: float) -> None:
        cfg = self.config
        odom_pose, odom_msg = self._odometry(self.odom.ekf, cfg.odom_frame, now_s)
        self.tf.set_transform(cfg.odom_frame, cfg.base_link_frame, odom_pose, now_s)
        self.bus.publish("/odometry/filtered", odom_msg)
        if self.map is None:
            return
        map_pose, map_msg = self._odometry(self.map.ekf, cfg.map_frame, now_s)
        self.tf.set_transform(cfg.map_frame, cfg.odom_frame, map_pose @ odom_pose.inverse(), now_s)
        self.bus.publish("/odometry/global", map_msg)
