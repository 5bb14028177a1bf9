"""Is a GNSS fix where the robot's own motion says it is? An innovation gate on the fix.

A receiver can report a good covariance for a position that is metres off
(multipath, docs/faults.md ``gnss_multipath``), and none at all in an outage. The
robot's dead reckoning — the fused pose in ``map`` for the baseline (its map EKF
already gates such fixes, robot_localization's ``pose0_rejection_threshold``), wheel
odometry and IMU heading otherwise — knows how far it moved since the last fix it
trusted. :class:`FixGuard` predicts the position from that fix and that motion::

    predicted = last_trusted_fix ⊕ R(ψ) · (p_now − p_at_last_trusted)

(``ψ``: the yaw of the pose's frame in ENU — 0 for ``map``, IMU yaw − odometry yaw
for ``odom``) and trusts a new fix only within
``max(gate_m + drift_fraction · d, sigma_gate · σ_fix)`` of it, ``d`` being the
distance dead-reckoned since the last trusted fix. A fix outside the gate, or no
fix, is not used: the caller gets the prediction instead (or nothing before a
first trusted fix). With RTK fixes that agree with the motion every fix is
trusted, so nothing changes where GNSS is good.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from vinenav.core.geodesy import GeodeticPoint, haversine_m, step_geodetic
from vinenav.core.geometry import Pose2D, wrap_angle
from vinenav.core.messages import Imu, NavSatFix
from vinenav.core.tf import TfBuffer, TfError
from vinenav.localization.gnss import has_fix, horizontal_sigma_m

#: m, a fix this far (at least) from the prediction is not trusted.
DEFAULT_GATE_M = 0.5
#: The gate grows by this fraction of the distance dead-reckoned (odometry drift).
DEFAULT_DRIFT_FRACTION = 0.02
#: A noisy receiver is judged against its own σ: the gate is at least this many σ.
DEFAULT_SIGMA_GATE = 3.0


@dataclass(frozen=True, slots=True)
class _Reference:
    point: GeodeticPoint
    pose: Pose2D


def dead_reckoning(
    tf: TfBuffer | None, imu: Imu | None, *, frame: str = "map", robot_frame: str = "base_link"
) -> tuple[Pose2D | None, float]:
    """The robot's pose in ``frame`` from TF and that frame's yaw in ENU (IMU yaw − pose yaw).

    (None, 0) without TF or before the pose exists; yaw 0 without an IMU message.
    """
    if tf is None:
        return None, 0.0
    try:
        pose = tf.lookup(frame, robot_frame)
    except TfError:
        return None, 0.0
    if imu is None:
        return pose, 0.0
    return pose, wrap_angle(imu.orientation_yaw_rad - pose.yaw_rad)


def _predict(ref: _Reference, pose: Pose2D, enu_yaw_rad: float) -> GeodeticPoint:
    dx, dy = pose.x_m - ref.pose.x_m, pose.y_m - ref.pose.y_m
    c, s = math.cos(enu_yaw_rad), math.sin(enu_yaw_rad)
    return step_geodetic(ref.point, c * dx - s * dy, s * dx + c * dy)


class FixGuard:
    """The innovation gate of the module docstring, one fix (by stamp) at a time."""

    def __init__(
        self,
        *,
        gate_m: float = DEFAULT_GATE_M,
        drift_fraction: float = DEFAULT_DRIFT_FRACTION,
        sigma_gate: float = DEFAULT_SIGMA_GATE,
    ) -> None:
        self.gate_m = gate_m
        self.drift_fraction = drift_fraction
        self.sigma_gate = sigma_gate
        self._ref: _Reference | None = None
        self._stamp_s: float | None = None
        self._trusted = False
        #: Fixes rejected by the gate so far (diagnostics, tests).
        self.rejected = 0

    @property
    def trusted(self) -> bool:
        """True when the latest fix seen was trusted (has a position, inside the gate)."""
        return self._trusted

    def predict(self, pose: Pose2D, enu_yaw_rad: float = 0.0) -> GeodeticPoint | None:
        """Where the robot at ``pose`` is, from the last trusted fix and the motion since."""
        return None if self._ref is None else _predict(self._ref, pose, enu_yaw_rad)

    def position(
        self, fix: NavSatFix | None, pose: Pose2D | None, enu_yaw_rad: float = 0.0
    ) -> GeodeticPoint | None:
        """The position to use now: the fix if trusted, else the prediction (or None).

        ``pose``: the robot's dead-reckoned pose (None: no dead reckoning, every fix
        with a position is used as is); ``enu_yaw_rad``: the yaw of its frame in ENU.
        """
        if fix is not None and fix.header.stamp_s != self._stamp_s:
            self._stamp_s = fix.header.stamp_s
            self._judge(fix, pose, enu_yaw_rad)
        if self._trusted and fix is not None:
            return GeodeticPoint(fix.latitude_deg, fix.longitude_deg, 0.0)
        return None if pose is None else self.predict(pose, enu_yaw_rad)

    def _judge(self, fix: NavSatFix, pose: Pose2D | None, enu_yaw_rad: float) -> None:
        if not has_fix(fix):
            self._trusted = False
            return
        point = GeodeticPoint(fix.latitude_deg, fix.longitude_deg, 0.0)
        if pose is None:
            self._trusted = True
            return
        ref = self._ref
        if ref is not None:
            predicted = _predict(ref, pose, enu_yaw_rad)
            travelled = math.hypot(pose.x_m - ref.pose.x_m, pose.y_m - ref.pose.y_m)
            gate = max(
                self.gate_m + self.drift_fraction * travelled,
                self.sigma_gate * horizontal_sigma_m(fix),
            )
            error = haversine_m(
                point.latitude_deg,
                point.longitude_deg,
                predicted.latitude_deg,
                predicted.longitude_deg,
            )
            if error > gate:
                self._trusted = False
                self.rejected += 1
                return
        self._ref = _Reference(point, pose)
        self._trusted = True
