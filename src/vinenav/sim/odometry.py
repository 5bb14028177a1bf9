"""Wheel odometry from noisy wheel increments (drift grows with distance and rotation).

The true body motion of a step (ds, dθ) becomes wheel increments
``Δl = ds − dθ·T/2``, ``Δr = ds + dθ·T/2``. Each is read as
``Δ·(1 + ε_wheel + σ_slip·n)`` with a per-run constant ``ε_wheel`` and per-step white
``n``; the odometry then uses a track ``T·(1 + ε_track)``::

    ds' = (Δl' + Δr')/2,   dθ' = (Δr' − Δl')/(T·(1 + ε_track))

and integrates (ds', dθ') along arcs from (0, 0, 0) in ``odom`` (REP 105).
"""

from __future__ import annotations

import numpy as np

from vinenav.core.geometry import Pose2D
from vinenav.sim.config import OdometryConfig
from vinenav.sim.kinematics import integrate_arc


class WheelOdometry:
    """Integrates noisy wheel increments into a pose in ``odom``."""

    def __init__(self, config: OdometryConfig, track_m: float, rng: np.random.Generator) -> None:
        self.config = config
        self.track_m = track_m
        self._rng = rng
        self.scale_left = 1.0 + config.wheel_scale_std * float(rng.standard_normal())
        self.scale_right = 1.0 + config.wheel_scale_std * float(rng.standard_normal())
        self.track_used_m = track_m * (1.0 + config.track_scale_std * float(rng.standard_normal()))
        self.pose = Pose2D()
        self.v_mps = 0.0
        self.w_radps = 0.0
        self.variance_xy_m2 = 0.0
        self.variance_yaw_rad2 = 0.0

    def update(self, ds_m: float, dtheta_rad: float, dt_s: float) -> None:
        """Read the encoders after a step of true motion (ds_m, dtheta_rad) over dt_s."""
        half = 0.5 * self.track_m * dtheta_rad
        n_left, n_right = self._rng.standard_normal(2)
        slip = self.config.slip_std
        left = (ds_m - half) * (self.scale_left + slip * float(n_left))
        right = (ds_m + half) * (self.scale_right + slip * float(n_right))
        ds = 0.5 * (left + right)
        dtheta = (right - left) / self.track_used_m
        self.pose = integrate_arc(self.pose, ds / dt_s, dtheta / dt_s, dt_s)
        self.v_mps = ds / dt_s
        self.w_radps = dtheta / dt_s
        wheel_var = (slip**2 + self.config.wheel_scale_std**2) * (left**2 + right**2)
        self.variance_xy_m2 += 0.25 * wheel_var
        self.variance_yaw_rad2 += (
            wheel_var / self.track_used_m**2 + (self.config.track_scale_std * dtheta) ** 2
        )

    def twist_variances(self) -> tuple[float, float]:
        """Approximate variances of the measured (v, ω) over one step."""
        slip = self.config.slip_std
        return (slip * self.v_mps) ** 2 + 1e-6, (slip * self.w_radps) ** 2 + 1e-6
