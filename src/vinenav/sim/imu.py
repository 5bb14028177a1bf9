"""IMU: absolute ENU yaw and yaw rate with a random-walk bias (UM7 class, DESIGN.md §4).

ω_meas = ω + b + σ_g·n,   b ← b + σ_b·√dt·n'   (per sample)
yaw_meas = wrap(yaw + σ_yaw·n'')
a_meas = (dv/dt, v·ω) + σ_a·n'''
"""

from __future__ import annotations

import numpy as np

from vinenav.core.geometry import wrap_angle
from vinenav.core.messages import Header, Imu
from vinenav.sim.config import ImuConfig


class ImuModel:
    """Noisy planar IMU measurements of the true motion."""

    def __init__(self, config: ImuConfig, rng: np.random.Generator) -> None:
        self.config = config
        self._rng = rng
        self.bias_radps = config.gyro_bias_initial_std_radps * float(rng.standard_normal())

    def measure(
        self,
        stamp_s: float,
        yaw_rad: float,
        w_radps: float,
        accel_x_mps2: float,
        accel_y_mps2: float,
        dt_s: float,
    ) -> Imu:
        """One IMU message for the true state; advances the bias by ``dt_s``."""
        cfg = self.config
        n = self._rng.standard_normal(5)
        self.bias_radps += cfg.gyro_bias_walk_radps_per_sqrt_s * float(np.sqrt(dt_s)) * float(n[0])
        return Imu(
            header=Header(stamp_s, "base_link"),
            orientation_yaw_rad=wrap_angle(yaw_rad + cfg.yaw_noise_std_rad * float(n[1])),
            angular_velocity_z_radps=w_radps
            + self.bias_radps
            + cfg.gyro_noise_std_radps * float(n[2]),
            linear_acceleration_x_mps2=accel_x_mps2 + cfg.accel_noise_std_mps2 * float(n[3]),
            linear_acceleration_y_mps2=accel_y_mps2 + cfg.accel_noise_std_mps2 * float(n[4]),
            orientation_variance_rad2=cfg.yaw_noise_std_rad**2,
            angular_velocity_variance_radps2=cfg.gyro_noise_std_radps**2,
        )
