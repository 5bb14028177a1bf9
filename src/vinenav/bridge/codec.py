"""vinenav messages ↔ the ROS 2 Humble IDL structs of :mod:`vinenav.bridge.idl`.

Outgoing messages take the recorder's road: :class:`~vinenav.io.ros_types.RosConverter`
expands the planar message to the full Humble message (z = 0, quaternion from
yaw, 6×6 covariances, ``RowLines`` as a ``MarkerArray``; decisions.md, "Planar
messages"), and :func:`copy_into` copies that message field by field into the IDL
struct of the same name — one definition of what a planar message means in ROS,
shared by bags and the wire.

Incoming messages (what a robot publishes, and ``/cmd_vel`` for the simulated
robot) are read back into the planar messages: yaw from the quaternion, the
(x, y, yaw) block of the covariances.

Stamps: the stack's clock starts at 0 (DESIGN.md §1); on the wire a stamp is ROS
time. :class:`TimeBase` holds the ROS time (ns) of stack time 0 and maps both ways.
"""

from __future__ import annotations

import dataclasses
import typing
from collections.abc import Callable
from functools import cache
from typing import Any

import numpy as np
from cyclonedds.idl import IdlStruct

from vinenav.bridge import idl
from vinenav.core.clock import NS_PER_S, seconds_to_ns
from vinenav.core.geometry import Pose2D
from vinenav.core.messages import (
    Bool,
    CovarianceType,
    Header,
    Imu,
    LaserScan,
    NavSatFix,
    NavSatStatus,
    Odometry,
    String,
    TFMessage,
    TransformStamped,
    Twist,
)
from vinenav.io.ros_types import RosConverter, covariance_3x3, yaw_of_quaternion

#: ROS type name (``pkg/msg/Name``) → IDL struct, for every type the bridge sends.
IDL_TYPES: dict[str, type[IdlStruct]] = {
    "sensor_msgs/msg/LaserScan": idl.LaserScan,
    "sensor_msgs/msg/Imu": idl.Imu,
    "sensor_msgs/msg/NavSatFix": idl.NavSatFix,
    "sensor_msgs/msg/PointCloud2": idl.PointCloud2,
    "nav_msgs/msg/Odometry": idl.Odometry,
    "nav_msgs/msg/Path": idl.Path,
    "geometry_msgs/msg/Twist": idl.Twist,
    "geometry_msgs/msg/PoseArray": idl.PoseArray,
    "tf2_msgs/msg/TFMessage": idl.TFMessage,
    "std_msgs/msg/String": idl.String,
    "std_msgs/msg/Bool": idl.Bool,
    "visualization_msgs/msg/MarkerArray": idl.MarkerArray,
    "rosgraph_msgs/msg/Clock": idl.Clock,
}


class TimeBase:
    """ROS time (integer ns) of stack time 0; converts stamps both ways."""

    __slots__ = ("origin_ns",)

    def __init__(self, origin_ns: int = 0) -> None:
        self.origin_ns = int(origin_ns)

    def to_ros_ns(self, stamp_s: float) -> int:
        """ROS time (ns) of a stack stamp (s)."""
        return self.origin_ns + seconds_to_ns(stamp_s)

    def to_stack_s(self, stamp: idl.Time) -> float:
        """Stack time (s) of a ROS ``builtin_interfaces/Time``."""
        ns = int(stamp.sec) * NS_PER_S + int(stamp.nanosec) - self.origin_ns
        return ns / NS_PER_S


def ros_time(ns: int) -> idl.Time:
    """builtin_interfaces/Time of ``ns`` nanoseconds (``sec`` floors, ``nanosec`` ∈ [0, 1e9))."""
    sec, nanosec = divmod(int(ns), NS_PER_S)
    return idl.Time(sec=int(sec), nanosec=int(nanosec))


# ---------------------------------------------------------------- field-by-field copy

_Copy = Callable[[Any], Any]


def _identity(value: Any) -> Any:
    return value


def _to_list(value: Any) -> Any:
    return value.tolist() if isinstance(value, np.ndarray) else list(value)


def _is_struct(tp: Any) -> bool:
    return isinstance(tp, type) and issubclass(tp, IdlStruct)


def _field_copy(annotation: Any) -> _Copy:
    """How to copy one field whose IDL annotation is ``annotation``."""
    if _is_struct(annotation):
        return lambda value: copy_into(annotation, value)
    if typing.get_origin(annotation) is typing.Annotated:
        base, *extras = typing.get_args(annotation)
        if typing.get_origin(base) is not None and typing.get_args(base):  # sequence / array
            (element,) = typing.get_args(base)
            if _is_struct(element):
                return lambda value: [copy_into(element, v) for v in value]
            return _to_list
        del extras
    return _identity


@cache
def _plan(cls: type[IdlStruct]) -> tuple[tuple[str, _Copy], ...]:
    hints = typing.get_type_hints(cls, include_extras=True)
    fields = dataclasses.fields(cls)  # type: ignore[arg-type]  # IDL structs are dataclasses
    return tuple((f.name, _field_copy(hints[f.name])) for f in fields)


def copy_into(cls: type[IdlStruct], message: Any) -> Any:
    """An instance of ``cls`` with every field copied from ``message`` (same field names).

    ``message`` is a rosbags Humble message (or any object with those attributes);
    nested messages recurse, numpy arrays become lists.
    """
    return cls(**{name: copy(getattr(message, name)) for name, copy in _plan(cls)})


class _StampedConverter(RosConverter):
    """The recorder's converter with stamps shifted onto ROS time by a :class:`TimeBase`."""

    def __init__(self, time_base: TimeBase) -> None:
        super().__init__()
        self.time_base = time_base

    def stamp(self, stamp_s: float) -> Any:
        sec, nanosec = divmod(self.time_base.to_ros_ns(stamp_s), NS_PER_S)
        return self._time(sec=int(sec), nanosec=int(nanosec))


class Codec:
    """Encodes vinenav messages to IDL structs and decodes the robot's messages."""

    def __init__(self, time_base: TimeBase | None = None) -> None:
        self.time_base = time_base if time_base is not None else TimeBase()
        self._ros = _StampedConverter(self.time_base)

    # ------------------------------------------------------------------ encode

    def encode(self, msg: object) -> tuple[str, Any] | None:
        """``(ros_type_name, idl_struct)`` for ``msg``, or None if it has no ROS form."""
        converted = self._ros.to_ros(msg)
        if converted is None:
            return None
        ros_type, ros_msg = converted
        return ros_type, copy_into(IDL_TYPES[ros_type], ros_msg)

    def clock(self, now_s: float) -> idl.Clock:
        """rosgraph_msgs/Clock of stack time ``now_s``."""
        return idl.Clock(clock=ros_time(self.time_base.to_ros_ns(now_s)))

    # ------------------------------------------------------------------ decode

    def header(self, header: idl.Header) -> Header:
        """The planar header: stack-time stamp and frame."""
        return Header(self.time_base.to_stack_s(header.stamp), header.frame_id)

    def decode(self, sample: Any) -> object | None:
        """The vinenav message of an incoming IDL sample, or None for types not read."""
        decoder = _DECODERS.get(type(sample))
        return None if decoder is None else decoder(self, sample)

    def laser_scan(self, s: idl.LaserScan) -> LaserScan:
        """sensor_msgs/LaserScan → LaserScan (ranges float32 → float64, inf kept)."""
        return LaserScan(
            header=self.header(s.header),
            angle_min_rad=float(s.angle_min),
            angle_max_rad=float(s.angle_max),
            angle_increment_rad=float(s.angle_increment),
            time_increment_s=float(s.time_increment),
            scan_time_s=float(s.scan_time),
            range_min_m=float(s.range_min),
            range_max_m=float(s.range_max),
            ranges=np.asarray(s.ranges, dtype=np.float32).astype(np.float64),
        )

    def odometry(self, s: idl.Odometry) -> Odometry:
        """nav_msgs/Odometry → Odometry (planar pose, body twist, 3×3 covariances)."""
        p, q = s.pose.pose.position, s.pose.pose.orientation
        tw = s.twist.twist
        return Odometry(
            header=self.header(s.header),
            child_frame_id=s.child_frame_id,
            pose=Pose2D(float(p.x), float(p.y), yaw_of_quaternion(q.x, q.y, q.z, q.w)),
            twist=twist_of(tw),
            pose_covariance=covariance_3x3(np.asarray(s.pose.covariance, dtype=np.float64)),
            twist_covariance=covariance_3x3(np.asarray(s.twist.covariance, dtype=np.float64)),
        )

    def imu(self, s: idl.Imu) -> Imu:
        """sensor_msgs/Imu → Imu (yaw, yaw rate, planar acceleration, z variances)."""
        q = s.orientation
        return Imu(
            header=self.header(s.header),
            orientation_yaw_rad=yaw_of_quaternion(q.x, q.y, q.z, q.w),
            angular_velocity_z_radps=float(s.angular_velocity.z),
            linear_acceleration_x_mps2=float(s.linear_acceleration.x),
            linear_acceleration_y_mps2=float(s.linear_acceleration.y),
            orientation_variance_rad2=float(s.orientation_covariance[8]),
            angular_velocity_variance_radps2=float(s.angular_velocity_covariance[8]),
        )

    def navsat_fix(self, s: idl.NavSatFix) -> NavSatFix:
        """sensor_msgs/NavSatFix → NavSatFix; an unknown status or covariance type is refused."""
        return NavSatFix(
            header=self.header(s.header),
            latitude_deg=float(s.latitude),
            longitude_deg=float(s.longitude),
            altitude_m=float(s.altitude),
            status=NavSatStatus(int(s.status.status)),
            position_covariance=np.asarray(s.position_covariance, dtype=np.float64).reshape(3, 3),
            position_covariance_type=CovarianceType(int(s.position_covariance_type)),
        )

    def twist(self, s: idl.Twist) -> Twist:
        """geometry_msgs/Twist → planar Twist."""
        return twist_of(s)

    def tf_message(self, s: idl.TFMessage) -> TFMessage:
        """tf2_msgs/TFMessage → TFMessage of planar transforms."""
        out = []
        for ts in s.transforms:
            tr, q = ts.transform.translation, ts.transform.rotation
            out.append(
                TransformStamped(
                    header=self.header(ts.header),
                    child_frame_id=ts.child_frame_id,
                    transform=Pose2D(
                        float(tr.x), float(tr.y), yaw_of_quaternion(q.x, q.y, q.z, q.w)
                    ),
                )
            )
        return TFMessage(tuple(out))

    def string(self, s: idl.String) -> String:
        """std_msgs/String."""
        return String(str(s.data))

    def bool(self, s: idl.Bool) -> Bool:
        """std_msgs/Bool."""
        return Bool(bool(s.data))

    def clock_s(self, s: idl.Clock) -> float:
        """Stack time (s) of a ``/clock`` message."""
        return self.time_base.to_stack_s(s.clock)


def twist_of(s: idl.Twist) -> Twist:
    """The planar part of a geometry_msgs/Twist."""
    return Twist(float(s.linear.x), float(s.angular.z), float(s.linear.y))


_DECODERS: dict[type, Callable[[Codec, Any], object]] = {
    idl.LaserScan: Codec.laser_scan,
    idl.Odometry: Codec.odometry,
    idl.Imu: Codec.imu,
    idl.NavSatFix: Codec.navsat_fix,
    idl.Twist: Codec.twist,
    idl.TFMessage: Codec.tf_message,
    idl.String: Codec.string,
    idl.Bool: Codec.bool,
}
