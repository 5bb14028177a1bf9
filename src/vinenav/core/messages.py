"""Message dataclasses, named after the ROS 2 types they stand for (DESIGN.md §1).

Frozen, slotted, without behaviour. Poses are planar (:class:`Pose2D`); the recorder
expands them to the full ROS 2 messages (z = 0, quaternion from yaw). Arrays are
numpy arrays and must not be mutated after publishing.

Covariances are 3×3 over (x, y, yaw) for poses and (vx, vy, wz) for twists;
NavSatFix keeps ROS' 3×3 ENU position covariance.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import IntEnum

import numpy as np
from numpy.typing import NDArray

from vinenav.core.geometry import Pose2D

FloatArray = NDArray[np.float64]


def _zeros3() -> FloatArray:
    return np.zeros((3, 3))


def _empty_poses() -> FloatArray:
    return np.zeros((0, 3))


@dataclass(frozen=True, slots=True)
class Header:
    """std_msgs/Header: sim-time stamp (s) and the frame the data is expressed in."""

    stamp_s: float
    frame_id: str


@dataclass(frozen=True, slots=True)
class LaserScan:
    """sensor_msgs/LaserScan. ``ranges`` (m) has ``inf`` for no return, as in ROS."""

    header: Header
    angle_min_rad: float
    angle_max_rad: float
    angle_increment_rad: float
    time_increment_s: float
    scan_time_s: float
    range_min_m: float
    range_max_m: float
    ranges: FloatArray

    def angles_rad(self) -> FloatArray:
        """Beam angles (rad) in the laser frame, one per range."""
        return self.angle_min_rad + self.angle_increment_rad * np.arange(
            len(self.ranges), dtype=np.float64
        )

    def beam_trig(self) -> tuple[FloatArray, FloatArray]:
        """cos and sin of :meth:`angles_rad`, read-only, shared by every scan of the same
        geometry (a sensor's scans all have one: computed once, not per consumer)."""
        key = (self.angle_min_rad, self.angle_increment_rad, len(self.ranges))
        trig = _BEAM_TRIG.get(key)
        if trig is None:
            if len(_BEAM_TRIG) >= _BEAM_TRIG_KEPT:
                _BEAM_TRIG.clear()
            angles = self.angles_rad()
            trig = (np.cos(angles), np.sin(angles))
            for values in trig:
                values.setflags(write=False)
            _BEAM_TRIG[key] = trig
        return trig


#: cos, sin of the beam angles by scan geometry (angle_min, increment, beams).
_BEAM_TRIG: dict[tuple[float, float, int], tuple[FloatArray, FloatArray]] = {}
#: Geometries kept at once: one per LiDAR, a few for tests that vary them.
_BEAM_TRIG_KEPT = 8


@dataclass(frozen=True, slots=True)
class Twist:
    """geometry_msgs/Twist restricted to the plane: forward speed and yaw rate."""

    linear_x_mps: float = 0.0
    angular_z_radps: float = 0.0
    linear_y_mps: float = 0.0


@dataclass(frozen=True, slots=True)
class Odometry:
    """nav_msgs/Odometry: pose of ``child_frame_id`` in ``header.frame_id`` and body twist."""

    header: Header
    child_frame_id: str
    pose: Pose2D
    twist: Twist
    pose_covariance: FloatArray = field(default_factory=_zeros3)
    twist_covariance: FloatArray = field(default_factory=_zeros3)


@dataclass(frozen=True, slots=True)
class Imu:
    """sensor_msgs/Imu in the plane: yaw orientation, yaw rate, planar acceleration."""

    header: Header
    orientation_yaw_rad: float
    angular_velocity_z_radps: float
    linear_acceleration_x_mps2: float = 0.0
    linear_acceleration_y_mps2: float = 0.0
    orientation_variance_rad2: float = 0.0
    angular_velocity_variance_radps2: float = 0.0


class NavSatStatus(IntEnum):
    """sensor_msgs/NavSatStatus.status values."""

    NO_FIX = -1
    """No position fix: latitude/longitude are meaningless."""
    FIX = 0
    """Unaugmented single-point fix."""
    SBAS_FIX = 1
    """Satellite-based augmentation."""
    GBAS_FIX = 2
    """Ground-based augmentation (RTK)."""


class CovarianceType(IntEnum):
    """sensor_msgs/NavSatFix.position_covariance_type values."""

    UNKNOWN = 0
    APPROXIMATED = 1
    DIAGONAL_KNOWN = 2
    KNOWN = 3


@dataclass(frozen=True, slots=True)
class NavSatFix:
    """sensor_msgs/NavSatFix: WGS84 position (deg, m) and ENU covariance (m²)."""

    header: Header
    latitude_deg: float
    longitude_deg: float
    altitude_m: float
    status: NavSatStatus = NavSatStatus.FIX
    position_covariance: FloatArray = field(default_factory=_zeros3)
    position_covariance_type: CovarianceType = CovarianceType.DIAGONAL_KNOWN


@dataclass(frozen=True, slots=True)
class PoseStamped:
    """geometry_msgs/PoseStamped in the plane."""

    header: Header
    pose: Pose2D


@dataclass(frozen=True, slots=True)
class Path:
    """nav_msgs/Path: an (N, 3) array of (x_m, y_m, yaw_rad) in ``header.frame_id``."""

    header: Header
    poses: FloatArray = field(default_factory=_empty_poses)


@dataclass(frozen=True, slots=True)
class PoseArray:
    """geometry_msgs/PoseArray: an (N, 3) array of (x_m, y_m, yaw_rad)."""

    header: Header
    poses: FloatArray = field(default_factory=_empty_poses)


@dataclass(frozen=True, slots=True)
class PointCloud2:
    """sensor_msgs/PointCloud2 as an (N, 3) array of x, y, z (m)."""

    header: Header
    points: FloatArray


@dataclass(frozen=True, slots=True)
class Bool:
    """std_msgs/Bool."""

    data: bool


@dataclass(frozen=True, slots=True)
class String:
    """std_msgs/String."""

    data: str


@dataclass(frozen=True, slots=True)
class RowLine:
    """One detected row wall, y = m·x + q in the navigation frame, over [x_min_m, x_max_m].

    The line message of §3.2.2: slope, intercept and the x extent of its cluster.
    """

    m: float
    q_m: float
    x_min_m: float
    x_max_m: float

    def y_at(self, x_m: float) -> float:
        """The line's y (m) at ``x_m``."""
        return self.m * x_m + self.q_m


@dataclass(frozen=True, slots=True)
class RowLines:
    """The two walls around the robot (§3.2.2); ``left`` is the +y side of the robot."""

    header: Header
    left: RowLine | None
    right: RowLine | None

    @property
    def valid(self) -> bool:
        """True when both walls were found."""
        return self.left is not None and self.right is not None


@dataclass(frozen=True, slots=True)
class TransformStamped:
    """geometry_msgs/TransformStamped: pose of ``child_frame_id`` in ``header.frame_id``."""

    header: Header
    child_frame_id: str
    transform: Pose2D


@dataclass(frozen=True, slots=True)
class TFMessage:
    """tf2_msgs/TFMessage."""

    transforms: tuple[TransformStamped, ...]


class PowerSupplyStatus(IntEnum):
    """sensor_msgs/BatteryState ``power_supply_status``."""

    UNKNOWN = 0
    """Not reported."""
    CHARGING = 1
    """On a charger, charge rising."""
    DISCHARGING = 2
    """Powering the robot."""
    NOT_CHARGING = 3
    """On a charger, charge not rising."""
    FULL = 4
    """On a charger, full."""


@dataclass(frozen=True, slots=True)
class BatteryState:
    """sensor_msgs/BatteryState: voltage (V), charge ``percentage`` in [0, 1], status."""

    header: Header
    voltage_v: float
    percentage: float
    power_supply_status: PowerSupplyStatus = PowerSupplyStatus.DISCHARGING
