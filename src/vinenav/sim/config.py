"""Simulator configuration: the Jackal, its sensors and their noise (DESIGN.md §4).

The world file's ``gnss:`` and ``lidar:`` sections override the matching fields
here for the keys the file sets explicitly (:func:`resolve_sim_config`); a scenario
that changes the receiver (``gnss_degraded``) is applied after them, so it wins.
"""

from __future__ import annotations

import math

from pydantic import Field, model_validator

from vinenav.io.config import ConfigModel
from vinenav.world.config import WorldConfig


class RobotConfig(ConfigModel):
    """Clearpath Jackal kinematics (unicycle; skid steer can turn in place, DESIGN.md §4)."""

    max_linear_mps: float = Field(2.0, gt=0.0, le=10.0, description="m/s, |v| limit (Jackal 2.0)")
    max_angular_radps: float = Field(
        4.0, gt=0.0, le=20.0, description="rad/s, |ω| limit (Jackal 4.0)"
    )
    max_linear_accel_mps2: float = Field(
        20.0, gt=0.0, le=100.0, description="m/s², |dv/dt| limit (Jackal diff-drive controller)"
    )
    max_angular_accel_radps2: float = Field(
        25.0, gt=0.0, le=200.0, description="rad/s², |dω/dt| limit (Jackal diff-drive controller)"
    )
    response_time_constant_s: float = Field(
        0.1, ge=0.0, le=2.0, description="s, first-order lag of the wheel speed loop; 0 = none"
    )
    footprint_length_m: float = Field(
        0.508,
        gt=0.0,
        le=3.0,
        description="m, footprint along x (Jackal 0.508)",
    )
    footprint_width_m: float = Field(
        0.430,
        gt=0.0,
        le=3.0,
        description="m, footprint along y (Jackal 0.430)",
    )
    track_m: float = Field(0.376, gt=0.0, le=3.0, description="m, wheel track (Jackal 0.376)")
    cmd_timeout_s: float = Field(
        0.2,
        ge=0.0,
        le=10.0,
        description="s, brake to rest when /cmd_vel is older than this: 4 periods of the "
        "stack's 20 Hz controller (3 missed commands ride through); 0 = never",
    )
    brake_decel_mps2: float = Field(
        2.5,
        gt=0.0,
        le=100.0,
        description="m/s², the stop on a command timeout: |v| ramps to 0 at this rate, "
        "at most max_linear_accel_mps2 (0.5 m/s in 0.2 s over 5 cm)",
    )
    brake_decel_radps2: float = Field(
        5.0,
        gt=0.0,
        le=200.0,
        description="rad/s², the same for |ω|, at most max_angular_accel_radps2 (0.94 m/s² "
        "at the wheels on the 0.376 m track)",
    )


class LidarConfig(ConfigModel):
    """Hokuyo UST-10LX 2D LiDAR (DESIGN.md §4), mounted on base_link."""

    fov_deg: float = Field(270.0, gt=0.0, le=360.0, description="deg, field of view (UST-10LX 270)")
    n_beams: int = Field(1081, ge=2, le=10000, description="beams per scan (0.25° apart: 1081)")
    range_min_m: float = Field(0.02, ge=0.0, le=1.0, description="m, minimum range (UST-10LX)")
    range_max_m: float = Field(30.0, gt=0.0, le=100.0, description="m, maximum range (UST-10LX)")
    noise_std_m: float = Field(0.01, ge=0.0, le=1.0, description="m, range noise σ (±40 mm spec)")
    rate_hz: float = Field(10.0, ge=10.0, le=40.0, description="Hz, scan rate, 10–40")
    mount_x_m: float = Field(0.12, ge=-1.0, le=1.0, description="m, laser x in base_link")
    mount_y_m: float = Field(0.0, ge=-1.0, le=1.0, description="m, laser y in base_link")
    mount_yaw_deg: float = Field(0.0, ge=-180.0, le=180.0, description="deg, laser yaw")

    @model_validator(mode="after")
    def _check_range(self) -> LidarConfig:
        if not self.range_min_m < self.range_max_m:
            raise ValueError(f"range_min_m {self.range_min_m} must be < range_max_m")
        return self

    @property
    def fov_rad(self) -> float:
        """Field of view (rad)."""
        return math.radians(self.fov_deg)


class OdometryConfig(ConfigModel):
    """Wheel odometry with slip (drift a few % of distance and heading, DESIGN.md §4).

    Per run, each wheel gets a constant scale error (tyre radius, steady slip) and the
    odometry uses a track with a constant scale error (skid steer's effective track);
    every step, each wheel increment gets a random error proportional to it.
    """

    rate_hz: float = Field(50.0, gt=0.0, le=200.0, description="Hz, /odom rate")
    wheel_scale_std: float = Field(
        0.001, ge=0.0, le=0.5, description="σ of each wheel's constant scale error (fraction)"
    )
    track_scale_std: float = Field(
        0.02, ge=0.0, le=0.5, description="σ of the track's constant scale error (fraction)"
    )
    slip_std: float = Field(
        0.02, ge=0.0, le=1.0, description="σ of the per-step random error of a wheel increment"
    )


class ImuConfig(ConfigModel):
    """UM7-class IMU: absolute ENU yaw and yaw rate with bias (DESIGN.md §4)."""

    rate_hz: float = Field(50.0, gt=0.0, le=500.0, description="Hz, /imu/data rate")
    gyro_noise_std_radps: float = Field(
        1e-3, ge=0.0, le=1.0, description="rad/s, yaw-rate white noise σ (UM7 ≈ 1e-3)"
    )
    gyro_bias_walk_radps_per_sqrt_s: float = Field(
        1e-4, ge=0.0, le=1.0, description="rad/s/√s, yaw-rate bias random walk"
    )
    gyro_bias_initial_std_radps: float = Field(
        1e-3, ge=0.0, le=1.0, description="rad/s, σ of the initial yaw-rate bias"
    )
    yaw_noise_std_rad: float = Field(
        0.01, ge=0.0, le=1.0, description="rad, absolute yaw (magnetometer-aided) noise σ"
    )
    accel_noise_std_mps2: float = Field(
        0.05, ge=0.0, le=10.0, description="m/s², planar acceleration noise σ"
    )


class GnssConfig(ConfigModel):
    """Novatel Smart6-class GNSS antenna at base_link (DESIGN.md §4, §3.3.3)."""

    noise_std_m: float = Field(
        0.02, ge=0.0, le=50.0, description="m, horizontal σ per axis (RTK 0.01, SBAS 0.6, SPP 1.5)"
    )
    rate_hz: float = Field(5.0, gt=0.0, le=20.0, description="Hz, fix rate (≤ 20)")
    canopy_noise_std_m: float = Field(
        0.0, ge=0.0, le=50.0, description="m, extra σ per axis inside the vine block"
    )
    altitude_noise_std_m: float = Field(0.05, ge=0.0, le=100.0, description="m, altitude noise σ")
    canopy_bias_std_m: float = Field(
        0.0,
        ge=0.0,
        le=50.0,
        description="m, σ per axis of a constant multipath bias inside the vine block, drawn "
        "once per run from the seed; 0 = none",
    )
    canopy_outage_interval_s: float = Field(
        0.0,
        ge=0.0,
        le=3600.0,
        description="s, NO_FIX outages start every 0.5–1.5 × this much time spent inside the "
        "vine block (seeded); 0 = none",
    )
    canopy_outage_duration_s: float = Field(
        0.0, ge=0.0, le=600.0, description="s, duration of each canopy NO_FIX outage"
    )
    canopy_recovery_s: float = Field(
        0.0,
        ge=0.0,
        le=600.0,
        description="s, the canopy σ and bias persist this long after leaving the vine "
        "block (RTK re-convergence); 0 = the fix recovers at once",
    )


class SimConfig(ConfigModel):
    """Everything the simulator needs besides the world (DESIGN.md §1, §4)."""

    physics_rate_hz: float = Field(50.0, gt=0.0, le=1000.0, description="Hz, physics step rate")
    robot: RobotConfig = Field(default_factory=RobotConfig, description="Jackal kinematics")
    lidar: LidarConfig = Field(default_factory=LidarConfig, description="2D LiDAR")
    odometry: OdometryConfig = Field(default_factory=OdometryConfig, description="wheel odometry")
    imu: ImuConfig = Field(default_factory=ImuConfig, description="IMU")
    gnss: GnssConfig = Field(default_factory=GnssConfig, description="GNSS")


def resolve_sim_config(config: SimConfig, world: WorldConfig) -> SimConfig:
    """``config`` with the world file's explicitly set ``gnss:``/``lidar:`` keys applied."""
    gnss = {k: getattr(world.gnss, k) for k in world.gnss.model_fields_set}
    lidar = {k: getattr(world.lidar, k) for k in world.lidar.model_fields_set}
    if not gnss and not lidar:
        return config
    return config.model_copy(
        update={
            "gnss": config.gnss.model_copy(update=gnss),
            "lidar": config.lidar.model_copy(update=lidar),
        }
    )
