"""Configuration of the EKFs and of the sensors they fuse (robot_localization in spirit).

Process noise is a spectral density (variance per second, robot_localization's
``process_noise_covariance`` scaled by dt). Measurement variances come from the
messages when they carry them (``use_message_covariance``), else from the fallbacks
here; for wheel odometry the configured values are floors (the larger of the
message's and the floor is used), since encoders cannot measure their own slip.
Rejection thresholds are Mahalanobis distances in standard deviations, as
robot_localization's ``*_rejection_threshold``; None disables the gate.
"""

from __future__ import annotations

import numpy as np
from pydantic import Field

from vinenav.io.config import ConfigModel


class ProcessNoiseConfig(ConfigModel):
    """Diagonal process noise densities of the state [x, y, yaw, vx, vy, wz, b_wz]."""

    x_m2ps: float = Field(1e-4, gt=0.0, le=10.0, description="m²/s, x")
    y_m2ps: float = Field(1e-4, gt=0.0, le=10.0, description="m²/s, y")
    yaw_rad2ps: float = Field(1e-6, gt=0.0, le=10.0, description="rad²/s, yaw")
    vx_m2ps3: float = Field(2.0, gt=0.0, le=1000.0, description="m²/s³, forward speed")
    vy_m2ps3: float = Field(0.1, gt=0.0, le=1000.0, description="m²/s³, lateral speed")
    wz_rad2ps3: float = Field(5.0, gt=0.0, le=1000.0, description="rad²/s³, yaw rate")
    gyro_bias_rad2ps3: float = Field(
        1e-8, gt=0.0, le=1.0, description="rad²/s³, gyro bias random walk (UM7 ≈ (1e-4)²)"
    )

    def diagonal(self) -> np.ndarray:
        """The seven densities in state order."""
        return np.array(
            [
                self.x_m2ps,
                self.y_m2ps,
                self.yaw_rad2ps,
                self.vx_m2ps3,
                self.vy_m2ps3,
                self.wz_rad2ps3,
                self.gyro_bias_rad2ps3,
            ]
        )


class InitialSigmaConfig(ConfigModel):
    """Initial standard deviations of the state (the odom filter starts at 0, 0, 0)."""

    position_m: float = Field(1e-3, gt=0.0, le=1000.0, description="m, x and y")
    yaw_rad: float = Field(1e-3, gt=0.0, le=10.0, description="rad, yaw")
    speed_mps: float = Field(0.1, gt=0.0, le=100.0, description="m/s, vx and vy")
    yaw_rate_radps: float = Field(0.1, gt=0.0, le=100.0, description="rad/s, wz")
    gyro_bias_radps: float = Field(
        2e-3, gt=0.0, le=1.0, description="rad/s, gyro bias (UM7 initial bias ≈ 1e-3)"
    )

    def variances(
        self, position_m: float | None = None, yaw_rad: float | None = None
    ) -> np.ndarray:
        """Diagonal of the initial covariance, with optional position and yaw σ overrides."""
        p = self.position_m if position_m is None else position_m
        a = self.yaw_rad if yaw_rad is None else yaw_rad
        sigmas = np.array(
            [p, p, a, self.speed_mps, self.speed_mps, self.yaw_rate_radps, self.gyro_bias_radps]
        )
        variances: np.ndarray = np.square(sigmas)
        return variances


class SensorNoiseConfig(ConfigModel):
    """Measurement noise used when a message carries no covariance, and wheel slip."""

    use_message_covariance: bool = Field(
        True, description="take variances from the messages when they are > 0"
    )
    odom_vx_std_mps: float = Field(0.02, gt=0.0, le=10.0, description="m/s, wheel odometry vx σ")
    odom_vy_std_mps: float = Field(
        0.01, gt=0.0, le=10.0, description="m/s, vy σ of the no-lateral-slip measurement vy = 0"
    )
    odom_wz_std_radps: float = Field(
        0.04, gt=0.0, le=10.0, description="rad/s, wheel odometry wz σ (slip noise)"
    )
    odom_wz_scale_std: float = Field(
        0.05, ge=0.0, le=1.0, description="wheel wz σ grows by this fraction of |wz| (track error)"
    )
    imu_rate_std_radps: float = Field(
        1e-3, gt=0.0, le=10.0, description="rad/s, gyro yaw rate σ (UM7 ≈ 1e-3)"
    )
    imu_yaw_std_rad: float = Field(0.01, gt=0.0, le=10.0, description="rad, IMU absolute yaw σ")
    gnss_std_m: float = Field(
        1.5, gt=0.0, le=100.0, description="m, GNSS σ per axis when the fix has no covariance"
    )


class LocalizationConfig(ConfigModel):
    """The odom and map EKFs and their sensors (§1.1 sensor fusion, §3.3 GNSS baseline)."""

    frequency_hz: float = Field(50.0, gt=0.0, le=1000.0, description="Hz, predict/publish rate")
    odom_frame: str = Field("odom", description="continuous world frame of the odom filter")
    map_frame: str = Field("map", description="world-fixed ENU frame of the map filter")
    base_link_frame: str = Field("base_link", description="robot body frame")
    gps_frame: str = Field("gps", description="antenna frame; offset from TF base_link→gps if set")
    process_noise: ProcessNoiseConfig = Field(
        default_factory=ProcessNoiseConfig, description="process noise densities"
    )
    initial_sigma: InitialSigmaConfig = Field(
        default_factory=InitialSigmaConfig, description="initial state σ"
    )
    sensors: SensorNoiseConfig = Field(
        default_factory=SensorNoiseConfig, description="measurement noise"
    )
    odom_twist_rejection_threshold: float | None = Field(
        None, gt=0.0, description="σ, Mahalanobis gate of wheel twist (None: off)"
    )
    imu_rate_rejection_threshold: float | None = Field(
        None, gt=0.0, description="σ, Mahalanobis gate of the gyro rate (None: off)"
    )
    imu_yaw_rejection_threshold: float | None = Field(
        5.0, gt=0.0, description="σ, Mahalanobis gate of the IMU absolute yaw (map filter)"
    )
    gnss_rejection_threshold: float | None = Field(
        5.0, gt=0.0, description="σ, Mahalanobis gate of GNSS positions (map filter)"
    )
    gnss_init_max_sigma_m: float = Field(
        3.0, gt=0.0, le=100.0, description="m, a fix must be this good to initialise the map filter"
    )
    odom_estimate_gyro_bias: bool = Field(
        False,
        description="estimate the gyro bias in the odom filter (unobservable without absolute yaw)",
    )
    map_estimate_gyro_bias: bool = Field(
        True, description="estimate the gyro bias in the map filter (against the IMU yaw)"
    )
    fuse_imu_yaw_in_map: bool = Field(
        True, description="fuse the IMU absolute yaw in the map filter (never in odom)"
    )
