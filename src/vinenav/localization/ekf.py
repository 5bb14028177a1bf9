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
(:func:`~vinenav.localization.inverse.small_inverse`). The measurement Jacobians
(:func:`~vinenav.localization.measurement.selection`,
:func:`~vinenav.localization.measurement.position_measurement`) are in
:mod:`~vinenav.localization.measurement`.

The node's per-message measurements (wheel twist, gyro rate, IMU yaw) go through
:meth:`PlanarEkf.update_block` and :meth:`PlanarEkf.update_component`: the same
arithmetic as :meth:`PlanarEkf.update` with a selection ``H`` and a diagonal ``R``, in
the same order, bit for bit, with the measurement and its noise as Python floats.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from enum import IntEnum
from functools import cache

import numpy as np
from numpy.typing import NDArray

from vinenav.core.geometry import Pose2D, wrap_angle
from vinenav.localization.errors import LocalizationError
from vinenav.localization.inverse import inverse3, small_inverse

FloatArray = NDArray[np.float64]

STATE_SIZE = 7

_TWO_PI = 2.0 * math.pi
"""The period of :func:`wrap_angle`, which is inlined (same expression) in the hot paths."""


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
        self._F_T = self._F.T  # a view: follows the in-place writes to F
        self._dt_s = math.nan  # the dt that F[2, 5] and Q·dt were last computed for
        self._q_dt = self._q * 0.0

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
        dx = (vx * c - vy * s) * dt_s
        dy = (vx * s + vy * c) * dt_s
        x[0] = px + dx
        x[1] = py + dy
        x[2] = (yaw + wz * dt_s + math.pi) % _TWO_PI - math.pi  # wrap_angle
        F = self._F
        F[0, 2] = -dy  # = −(vx s + vy c) dt: rounding to nearest is sign-symmetric
        F[0, 3] = c * dt_s
        F[0, 4] = -s * dt_s
        F[1, 2] = dx
        F[1, 3] = s * dt_s
        F[1, 4] = c * dt_s
        if dt_s != self._dt_s:  # F[2, 5] and Q·dt depend on dt only: kept when it repeats
            F[2, 5] = dt_s
            self._q_dt = self._q * dt_s
            self._dt_s = dt_s
        P = F @ self.P @ self._F_T
        diagonal = P.reshape(-1)[:: STATE_SIZE + 1]  # a view of P's diagonal
        diagonal += self._q_dt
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
        ``picks`` says that ``H`` is the
        :func:`~vinenav.localization.measurement.selection` of the state components in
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
        self._correct(HP, S_inv, S_inv_y)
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
        self._correct_scalar(HP, s, y)
        return UpdateOutcome(True, d)

    def update_block(
        self,
        z: Sequence[float],
        variances: Sequence[float],
        first: int,
        *,
        threshold: float | None = None,
    ) -> bool:
        """Fuse a 3-D measurement ``z`` of the state components ``first .. first + 2``.

        The noise is ``diag(variances)``. Bit for bit :meth:`update` with ``H`` the
        :func:`~vinenav.localization.measurement.selection` of those components,
        ``R = diag(variances)`` and ``picks``; returns whether the measurement was
        accepted (Mahalanobis gate, ``threshold``).
        """
        x, P = self.x, self.P
        i = first
        xs = x.tolist()
        z0, z1, z2 = z
        y = np.array((z0 - xs[i], z1 - xs[i + 1], z2 - xs[i + 2]))
        HP = P[i : i + 3]
        (a, b, c), (d_, e, f), (g, h, k) = HP[:, i : i + 3].tolist()
        r0, r1, r2 = variances
        # S = H P Hᵀ + R as update()'s array sum: R's zero off-diagonals add 0.0 too.
        inv = inverse3(
            a + r0, b + 0.0, c + 0.0, d_ + 0.0, e + r1, f + 0.0, g + 0.0, h + 0.0, k + r2
        )
        if inv is None:
            return False
        S_inv = np.array(inv)
        S_inv_y = S_inv @ y
        # Without a gate the Mahalanobis distance is not needed (update() reports it).
        if threshold is not None and float(y @ S_inv_y) >= threshold * threshold:
            return False
        self._correct(HP, S_inv, S_inv_y)
        return True

    def update_component(
        self,
        z: float,
        variance: float,
        index: int,
        *,
        plus_index: int | None = None,
        wrap: bool = False,
        threshold: float | None = None,
    ) -> bool:
        """Fuse a 1-D measurement ``z`` of state component ``index`` (+ ``plus_index``).

        ``plus_index`` measures the sum of two components (the biased gyro: wz + b_wz).
        Bit for bit :meth:`update` with the matching ``H`` row, ``R = [[variance]]``,
        ``angle_rows=(0,)`` when ``wrap`` (and ``picks`` for a single component); returns
        whether the measurement was accepted (Mahalanobis gate, ``threshold``).
        """
        x, P = self.x, self.P
        if plus_index is None:
            y = z - x.item(index)
            HP = P[index]
            s = HP.item(index) + variance
        else:
            # update() reduces with dot products, which accumulate from +0.0 and here
            # add exactly two terms times 1 (the others are ±0): for a finite state
            # 0.0 + a + b is their exact result. H·P stays the same matrix product.
            y = z - (0.0 + x.item(index) + x.item(plus_index))
            HP = _sum_row(index, plus_index) @ P
            s = (0.0 + HP.item(index) + HP.item(plus_index)) + variance
        if wrap:
            y = (y + math.pi) % _TWO_PI - math.pi  # wrap_angle
        if s == 0.0 or not math.isfinite(s):
            return False
        if threshold is not None and y * y / s >= threshold * threshold:
            return False
        self._correct_scalar(HP, s, y)
        return True

    def _correct(self, HP: FloatArray, S_inv: FloatArray, S_inv_y: FloatArray) -> None:
        """x += P Hᵀ S⁻¹ y, P ← P − K (H P) symmetrised, with K = P Hᵀ S⁻¹ (P symmetric)."""
        HP_T = HP.T
        K = HP_T @ S_inv
        x = self.x
        x += HP_T @ S_inv_y
        x[2] = (x.item(2) + math.pi) % _TWO_PI - math.pi  # wrap_angle
        P = np.subtract(self.P, K @ HP)
        P = P + P.T  # the same sums as P += P.T, without its copy of the overlapping P.T
        P *= 0.5
        self.P = P

    def _correct_scalar(self, HP: FloatArray, s: float, y: float) -> None:
        """:meth:`_correct` of a 1-D measurement: K = P Hᵀ / s."""
        K = HP / s
        x = self.x
        x += K * y
        x[2] = (x.item(2) + math.pi) % _TWO_PI - math.pi  # wrap_angle
        P = np.subtract(self.P, np.multiply(K[:, None], HP))  # np.outer, without its wrapping
        P = P + P.T  # the same sums as P += P.T, without its copy of the overlapping P.T
        P *= 0.5
        self.P = P


@cache
def _sum_row(i: int, j: int) -> FloatArray:
    """The ``H`` row that measures x[i] + x[j] (ones at ``i`` and ``j``); do not write to it."""
    row = np.zeros(STATE_SIZE)
    row[i] = 1.0
    row[j] = 1.0
    return row
