"""A planar extended Kalman filter in the manner of robot_localization's ``two_d_mode``.

State (``StateIndex``) — robot_localization's planar subset plus the gyro bias::

    s = [x, y, yaw, vx, vy, wz, b_wz]

pose in the filter's world frame (``odom`` or ``map``), body-frame twist, and the
bias of the IMU yaw rate. The bias makes the gyro usable over a whole mission: on
straight stretches the wheels say wz ≈ 0 whatever their track error, which pins the
bias; in turns the de-biased gyro beats the wheels' skid-steer track error.

Motion model (omnidirectional constant velocity, robot_localization's)::

    x   += (vx cos yaw − vy sin yaw) dt      vx, vy, wz, b_wz: constant
    y   += (vx sin yaw + vy cos yaw) dt
    yaw += wz dt

P ← F P Fᵀ + Q·dt. Updates are the standard EKF ones with the Joseph-free form
P ← (I − K H) P, symmetrised, and a Mahalanobis gate: a measurement whose squared
Mahalanobis distance yᵀ S⁻¹ y reaches threshold² is rejected, as robot_localization's
``*_rejection_threshold`` (threshold in standard deviations).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import IntEnum

import numpy as np
from numpy.typing import NDArray

from vinenav.core.geometry import Pose2D, wrap_angle
from vinenav.localization.errors import LocalizationError

FloatArray = NDArray[np.float64]

STATE_SIZE = 7


class StateIndex(IntEnum):
    """Positions of the components in the state vector."""

    X = 0
    """x (m) in the filter's world frame."""
    Y = 1
    """y (m) in the filter's world frame."""
    YAW = 2
    """Heading (rad), wrapped to [−π, π)."""
    VX = 3
    """Body forward speed (m/s)."""
    VY = 4
    """Body lateral speed (m/s)."""
    WZ = 5
    """Yaw rate (rad/s)."""
    GYRO_BIAS = 6
    """Bias of the IMU yaw rate (rad/s): measured rate = wz + bias."""


@dataclass(frozen=True, slots=True)
class UpdateOutcome:
    """Result of one measurement update."""

    accepted: bool
    mahalanobis: float
    """Mahalanobis distance of the innovation (standard deviations)."""


class PlanarEkf:
    """EKF over :class:`StateIndex`; time is handled by the caller (``predict(dt_s)``)."""

    def __init__(
        self,
        process_noise: FloatArray,
        initial_covariance: FloatArray,
        state: FloatArray | None = None,
    ) -> None:
        q = np.asarray(process_noise, dtype=np.float64)
        p0 = np.asarray(initial_covariance, dtype=np.float64)
        if q.shape != (STATE_SIZE,) or p0.shape != (STATE_SIZE,):
            raise LocalizationError(f"process noise and covariance need {STATE_SIZE} diagonals")
        self._q = q
        self.x = np.zeros(STATE_SIZE) if state is None else np.array(state, dtype=np.float64)
        self.P = np.diag(p0)
        self._F = np.eye(STATE_SIZE)
        self._eye = np.eye(STATE_SIZE)

    # ------------------------------------------------------------------ queries
    @property
    def pose(self) -> Pose2D:
        """Estimated pose (x, y, yaw)."""
        return Pose2D(float(self.x[0]), float(self.x[1]), float(self.x[2]))

    def pose_covariance(self) -> FloatArray:
        """3×3 covariance of (x, y, yaw)."""
        return self.P[:3, :3].copy()

    def twist_covariance(self) -> FloatArray:
        """3×3 covariance of (vx, vy, wz)."""
        return self.P[3:6, 3:6].copy()

    def reset(self, state: FloatArray, initial_covariance: FloatArray) -> None:
        """Restart from ``state`` with a diagonal covariance."""
        self.x = np.array(state, dtype=np.float64)
        self.P = np.diag(np.asarray(initial_covariance, dtype=np.float64))

    # ------------------------------------------------------------------ predict
    def predict(self, dt_s: float) -> None:
        """Propagate by ``dt_s`` seconds with the constant-velocity model."""
        if dt_s <= 0.0:
            return
        x = self.x
        yaw, vx, vy, wz = x[2], x[3], x[4], x[5]
        c, s = math.cos(yaw), math.sin(yaw)
        x[0] += (vx * c - vy * s) * dt_s
        x[1] += (vx * s + vy * c) * dt_s
        x[2] = wrap_angle(float(yaw + wz * dt_s))
        F = self._F
        F[0, 2] = -(vx * s + vy * c) * dt_s
        F[0, 3] = c * dt_s
        F[0, 4] = -s * dt_s
        F[1, 2] = (vx * c - vy * s) * dt_s
        F[1, 3] = s * dt_s
        F[1, 4] = c * dt_s
        F[2, 5] = dt_s
        P = F @ self.P @ F.T
        P[np.diag_indices(STATE_SIZE)] += self._q * dt_s
        self.P = P

    # ------------------------------------------------------------------ update
    def update(
        self,
        z: FloatArray,
        H: FloatArray,
        R: FloatArray,
        *,
        h: FloatArray | None = None,
        angle_rows: tuple[int, ...] = (),
        threshold: float | None = None,
    ) -> UpdateOutcome:
        """Fuse measurement ``z`` (m,) with Jacobian ``H`` (m, 7) and noise ``R`` (m, m).

        ``h`` is the predicted measurement (default H·x); ``angle_rows`` are wrapped.
        """
        pred = H @ self.x if h is None else h
        y = z - pred
        for row in angle_rows:
            y[row] = wrap_angle(float(y[row]))
        PHt = self.P @ H.T
        S = H @ PHt + R
        try:
            S_inv = np.linalg.inv(S)
        except np.linalg.LinAlgError:
            return UpdateOutcome(False, math.inf)
        d2 = float(y @ S_inv @ y)
        d = math.sqrt(max(d2, 0.0))
        if threshold is not None and d2 >= threshold * threshold:
            return UpdateOutcome(False, d)
        K = PHt @ S_inv
        self.x += K @ y
        self.x[2] = wrap_angle(float(self.x[2]))
        P = (self._eye - K @ H) @ self.P
        self.P = 0.5 * (P + P.T)
        return UpdateOutcome(True, d)


def selection(*indices: StateIndex) -> FloatArray:
    """Measurement Jacobian that picks the given state components."""
    H = np.zeros((len(indices), STATE_SIZE))
    for row, idx in enumerate(indices):
        H[row, int(idx)] = 1.0
    return H


def position_measurement(
    x: FloatArray, offset_xy_m: tuple[float, float]
) -> tuple[FloatArray, FloatArray]:
    """Predicted position of an antenna at ``offset_xy_m`` in base_link, and its Jacobian."""
    yaw = float(x[2])
    c, s = math.cos(yaw), math.sin(yaw)
    ox, oy = offset_xy_m
    h = np.array([x[0] + c * ox - s * oy, x[1] + s * ox + c * oy])
    H = np.zeros((2, STATE_SIZE))
    H[0, 0] = 1.0
    H[1, 1] = 1.0
    H[0, 2] = -s * ox - c * oy
    H[1, 2] = c * ox - s * oy
    return h, H
