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
P ← (I − K H) P = P − K (H P), symmetrised, and a Mahalanobis gate: a measurement whose squared
Mahalanobis distance yᵀ S⁻¹ y reaches threshold² is rejected, as robot_localization's
``*_rejection_threshold`` (threshold in standard deviations). The innovation
covariance S of the 1-, 2- and 3-D measurements is inverted in closed form
(:func:`small_inverse`).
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

    # ------------------------------------------------------------------ queries
    @property
    def pose(self) -> Pose2D:
        """Estimated pose (x, y, yaw)."""
        x_m, y_m, yaw_rad = self.x[:3].tolist()
        return Pose2D(x_m, y_m, yaw_rad)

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
        # Python floats: the same IEEE arithmetic as numpy scalars, without their cost.
        px, py, yaw, vx, vy, wz, _ = x.tolist()
        c, s = math.cos(yaw), math.sin(yaw)
        x[0] = px + (vx * c - vy * s) * dt_s
        x[1] = py + (vx * s + vy * c) * dt_s
        x[2] = wrap_angle(yaw + wz * dt_s)
        F = self._F
        F[0, 2] = -(vx * s + vy * c) * dt_s
        F[0, 3] = c * dt_s
        F[0, 4] = -s * dt_s
        F[1, 2] = (vx * c - vy * s) * dt_s
        F[1, 3] = s * dt_s
        F[1, 4] = c * dt_s
        F[2, 5] = dt_s
        P = F @ self.P @ F.T
        P.flat[:: STATE_SIZE + 1] += self._q * dt_s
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
        picks: slice | None = None,
    ) -> UpdateOutcome:
        """Fuse measurement ``z`` (m,) with Jacobian ``H`` (m, 7) and noise ``R`` (m, m).

        ``h`` is the predicted measurement (default H·x); ``angle_rows`` are wrapped.
        ``picks`` says that ``H`` is the :func:`selection` of the state components in
        that slice: H·x, H·P and H·P·Hᵀ are then read as slices (the same numbers,
        without the products).
        """
        if H.shape[0] == 1:
            return self._update_scalar(
                z, H, R, h=h, wrap=bool(angle_rows), threshold=threshold, picks=picks
            )
        x, P = self.x, self.P
        if picks is None:
            pred = H @ x if h is None else h
            HP = H @ P
            S = HP @ H.T + R
        else:
            pred = x[picks] if h is None else h
            HP = P[picks]
            S = HP[:, picks] + R
        y = z - pred
        for row in angle_rows:
            y[row] = wrap_angle(float(y[row]))
        S_inv = small_inverse(S)
        if S_inv is None:
            return UpdateOutcome(False, math.inf)
        S_inv_y = S_inv @ y
        d2 = float(y @ S_inv_y)
        d = math.sqrt(max(d2, 0.0))
        if threshold is not None and d2 >= threshold * threshold:
            return UpdateOutcome(False, d)
        K = HP.T @ S_inv  # P Hᵀ S⁻¹ (P symmetric)
        x += HP.T @ S_inv_y
        x[2] = wrap_angle(float(x[2]))
        P = np.subtract(P, K @ HP)
        P += P.T
        P *= 0.5
        self.P = P
        return UpdateOutcome(True, d)

    def _update_scalar(
        self,
        z: FloatArray,
        H: FloatArray,
        R: FloatArray,
        *,
        h: FloatArray | None,
        wrap: bool,
        threshold: float | None,
        picks: slice | None = None,
    ) -> UpdateOutcome:
        """:meth:`update` of a 1-D measurement: S is a number, K = P Hᵀ / S."""
        x, P = self.x, self.P
        if picks is None:
            row = H[0]
            y = float(z[0]) - float(row @ x if h is None else h[0])
            HP = row @ P
            s = float(HP @ row) + float(R[0, 0])
        else:
            i = picks.start
            y = float(z[0]) - float(x[i] if h is None else h[0])
            HP = P[i]
            s = float(HP[i]) + float(R[0, 0])
        if wrap:
            y = wrap_angle(y)
        if s == 0.0 or not math.isfinite(s):
            return UpdateOutcome(False, math.inf)
        d2 = y * y / s
        d = math.sqrt(max(d2, 0.0))
        if threshold is not None and d2 >= threshold * threshold:
            return UpdateOutcome(False, d)
        K = HP / s
        x += K * y
        x[2] = wrap_angle(float(x[2]))
        P = np.subtract(P, K[:, None] * HP[None, :])  # np.outer, without its wrapping
        P += P.T
        P *= 0.5
        self.P = P
        return UpdateOutcome(True, d)


def small_inverse(S: FloatArray) -> FloatArray | None:
    """Inverse of a square matrix, closed form up to 3×3 (adjugate / determinant).

    None when ``S`` is singular or not finite (the update is then rejected).
    """
    n = S.shape[0]
    if n > 3:
        try:
            out = np.asarray(np.linalg.inv(S), dtype=np.float64)
        except np.linalg.LinAlgError:
            return None
        return out
    if n == 1:
        s = float(S[0, 0])
        return np.array([[1.0 / s]]) if s != 0.0 and math.isfinite(s) else None
    if n == 2:
        rows2: list[list[float]] = S.tolist()
        (a, b), (c, e) = rows2
        det = a * e - b * c
        if det == 0.0 or not math.isfinite(det):
            return None
        inv2: FloatArray = np.array([[e, -b], [-c, a]]) / det
        return inv2
    rows3: list[list[float]] = S.tolist()
    (a, b, c), (d_, e, f), (g, h, i) = rows3
    c00, c01, c02 = e * i - f * h, f * g - d_ * i, d_ * h - e * g
    det = a * c00 + b * c01 + c * c02
    if det == 0.0 or not math.isfinite(det):
        return None
    adj = np.array(
        [
            [c00, c * h - b * i, b * f - c * e],
            [c01, a * i - c * g, c * d_ - a * f],
            [c02, b * g - a * h, a * e - b * d_],
        ]
    )
    inv3: FloatArray = adj / det
    return inv3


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
