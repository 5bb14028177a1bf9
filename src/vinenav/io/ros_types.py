"""Planar vinenav messages → full ROS 2 Humble messages, for the rosbag2 recorder.

vinenav's messages (:mod:`vinenav.core.messages`) are planar: poses are
:class:`~vinenav.core.geometry.Pose2D`, covariances 3×3 over (x, y, yaw). The bag
must hold the standard ROS 2 types so that Foxglove, PlotJuggler and ``ros2 bag``
read it, so every conversion expands them (decisions.md, "Planar messages"):

- z = 0, roll = pitch = 0, orientation = quaternion of the yaw;
- a 3×3 covariance over (x, y, yaw) goes to the (x, y, yaw) = (0, 1, 5) rows and
  columns of ROS' 6×6 (x, y, z, roll, pitch, yaw) matrix, the rest is 0;
- stamps are sim time: ``builtin_interfaces/Time`` from integer nanoseconds;
- ``RowLines`` (no ROS equivalent) becomes a ``visualization_msgs/MarkerArray`` of
  one LINE_LIST marker per wall from (x_min, y(x_min)) to (x_max, y(x_max)); the
  exact (m, q, x_min, x_max) ride along in the marker's ``text`` as JSON (unused by
  viewers for line markers) so a bag reader recovers them bit for bit. A wall
  that was not found is a DELETE marker with the same id.

:func:`to_ros` dispatches on the Python type; types it does not know return
None and are not recorded.
"""

from __future__ import annotations

import json
import math
from typing import Any

import numpy as np
from rosbags.typesys import Stores, get_typestore
from rosbags.typesys.store import Typestore

from vinenav.core.clock import seconds_to_ns
from vinenav.core.geometry import Pose2D
from vinenav.core.messages import (
    Bool,
    FloatArray,
    Header,
    Imu,
    LaserScan,
    NavSatFix,
    Odometry,
    Path,
    PointCloud2,
    PoseArray,
    RowLine,
    RowLines,
    String,
    TFMessage,
    TransformStamped,
    Twist,
)

#: The typestore every conversion uses: the message definitions of ROS 2 Humble.
STORE = Stores.ROS2_HUMBLE

#: Marker namespace of the row-line markers; ids 0 (left wall) and 1 (right wall).
ROW_LINES_NS = "row_lines"
LEFT_ID = 0
RIGHT_ID = 1

#: Indices of (x, y, yaw) in ROS' 6×6 (x, y, z, roll, pitch, yaw) covariance.
_PLANAR_INDEX = np.array([0, 1, 5])
#: The same 3×3 block as flat indices into the row-major 36-vector.
_PLANAR_FLAT = (6 * _PLANAR_INDEX[:, None] + _PLANAR_INDEX[None, :]).reshape(9)


def humble_typestore() -> Typestore:
    """The ROS 2 Humble typestore (message classes and definitions)."""
    return get_typestore(STORE)


class RosConverter:
    """Builds ROS 2 Humble message objects from vinenav messages.

    One instance holds the typestore's message classes, so that a recorder looks
    them up once, not per message.
    """

    def __init__(self, typestore: Typestore | None = None) -> None:
        self.typestore = typestore if typestore is not None else humble_typestore()
        t: dict[str, Any] = dict(self.typestore.types)
        self._time = t["builtin_interfaces/msg/Time"]
        self._duration = t["builtin_interfaces/msg/Duration"]
        self._header = t["std_msgs/msg/Header"]
        self._point = t["geometry_msgs/msg/Point"]
        self._vector3 = t["geometry_msgs/msg/Vector3"]
        self._quaternion = t["geometry_msgs/msg/Quaternion"]
        self._pose = t["geometry_msgs/msg/Pose"]
        self._pose_stamped = t["geometry_msgs/msg/PoseStamped"]
        self._pose_cov = t["geometry_msgs/msg/PoseWithCovariance"]
        self._twist = t["geometry_msgs/msg/Twist"]
        self._twist_cov = t["geometry_msgs/msg/TwistWithCovariance"]
        self._transform = t["geometry_msgs/msg/Transform"]
        self._transform_stamped = t["geometry_msgs/msg/TransformStamped"]
        self._color = t["std_msgs/msg/ColorRGBA"]
        self._marker = t["visualization_msgs/msg/Marker"]
        self._mesh_file = t["visualization_msgs/msg/MeshFile"]
        self._compressed_image = t["sensor_msgs/msg/CompressedImage"]
        self._point_field = t["sensor_msgs/msg/PointField"]
        self._navsat_status = t["sensor_msgs/msg/NavSatStatus"]
        self._classes: dict[str, Any] = {
            name: t[name]
            for name in (
                "sensor_msgs/msg/LaserScan",
                "nav_msgs/msg/Odometry",
                "sensor_msgs/msg/Imu",
                "sensor_msgs/msg/NavSatFix",
                "tf2_msgs/msg/TFMessage",
                "visualization_msgs/msg/MarkerArray",
                "sensor_msgs/msg/PointCloud2",
                "nav_msgs/msg/Path",
                "geometry_msgs/msg/PoseArray",
                "std_msgs/msg/String",
                "std_msgs/msg/Bool",
            )
        }

    # ------------------------------------------------------------------ dispatch

    def to_ros(self, msg: object) -> tuple[str, Any] | None:
        """``(ros_type_name, ros_message)`` for ``msg``, or None if it has no ROS form.

        Twist is recorded as a plain ``geometry_msgs/Twist`` (what ``/cmd_vel``
        carries in Humble): its time is the bag's log time.
        """
        if isinstance(msg, LaserScan):
            return "sensor_msgs/msg/LaserScan", self.laser_scan(msg)
        if isinstance(msg, Odometry):
            return "nav_msgs/msg/Odometry", self.odometry(msg)
        if isinstance(msg, Imu):
            return "sensor_msgs/msg/Imu", self.imu(msg)
        if isinstance(msg, NavSatFix):
            return "sensor_msgs/msg/NavSatFix", self.navsat_fix(msg)
        if isinstance(msg, Twist):
            return "geometry_msgs/msg/Twist", self.twist(msg)
        if isinstance(msg, TFMessage):
            return "tf2_msgs/msg/TFMessage", self.tf_message(msg.transforms)
        if isinstance(msg, RowLines):
            return "visualization_msgs/msg/MarkerArray", self.row_lines(msg)
        if isinstance(msg, PointCloud2):
            return "sensor_msgs/msg/PointCloud2", self.point_cloud(msg)
        if isinstance(msg, Path):
            return "nav_msgs/msg/Path", self.path(msg)
        if isinstance(msg, PoseArray):
            return "geometry_msgs/msg/PoseArray", self.pose_array(msg)
        if isinstance(msg, String):
            return "std_msgs/msg/String", self.string(msg.data)
        if isinstance(msg, Bool):
            return "std_msgs/msg/Bool", self._classes["std_msgs/msg/Bool"](data=bool(msg.data))
        return None

    # ------------------------------------------------------------------ pieces

    def stamp(self, stamp_s: float) -> Any:
        """builtin_interfaces/Time of a sim time (s), exact to the nanosecond."""
        sec, nanosec = divmod(seconds_to_ns(stamp_s), 1_000_000_000)
        return self._time(sec=int(sec), nanosec=int(nanosec))

    def header(self, header: Header) -> Any:
        """std_msgs/Header."""
        return self._header(stamp=self.stamp(header.stamp_s), frame_id=header.frame_id)

    def quaternion(self, yaw_rad: float) -> Any:
        """Quaternion of a rotation about z by ``yaw_rad``."""
        half = 0.5 * yaw_rad
        return self._quaternion(x=0.0, y=0.0, z=math.sin(half), w=math.cos(half))

    def pose(self, pose: Pose2D) -> Any:
        """geometry_msgs/Pose with z = 0."""
        return self._pose(
            position=self._point(x=float(pose.x_m), y=float(pose.y_m), z=0.0),
            orientation=self.quaternion(pose.yaw_rad),
        )

    def twist(self, twist: Twist) -> Any:
        """geometry_msgs/Twist: planar body twist."""
        return self._twist(
            linear=self._vector3(x=float(twist.linear_x_mps), y=float(twist.linear_y_mps), z=0.0),
            angular=self._vector3(x=0.0, y=0.0, z=float(twist.angular_z_radps)),
        )

    def odometry(self, msg: Odometry) -> Any:
        """nav_msgs/Odometry with 6×6 covariances expanded from the 3×3 ones."""
        return self._classes["nav_msgs/msg/Odometry"](
            header=self.header(msg.header),
            child_frame_id=msg.child_frame_id,
            pose=self._pose_cov(
                pose=self.pose(msg.pose), covariance=covariance_6x6(msg.pose_covariance)
            ),
            twist=self._twist_cov(
                twist=self.twist(msg.twist), covariance=covariance_6x6(msg.twist_covariance)
            ),
        )

    def laser_scan(self, msg: LaserScan) -> Any:
        """sensor_msgs/LaserScan (ranges as float32, no intensities)."""
        return self._classes["sensor_msgs/msg/LaserScan"](
            header=self.header(msg.header),
            angle_min=float(msg.angle_min_rad),
            angle_max=float(msg.angle_max_rad),
            angle_increment=float(msg.angle_increment_rad),
            time_increment=float(msg.time_increment_s),
            scan_time=float(msg.scan_time_s),
            range_min=float(msg.range_min_m),
            range_max=float(msg.range_max_m),
            ranges=np.asarray(msg.ranges, dtype=np.float32),
            intensities=np.zeros(0, dtype=np.float32),
        )

    def imu(self, msg: Imu) -> Any:
        """sensor_msgs/Imu: yaw orientation, yaw rate, planar acceleration."""
        orientation_cov = np.zeros(9)
        orientation_cov[8] = msg.orientation_variance_rad2
        angular_cov = np.zeros(9)
        angular_cov[8] = msg.angular_velocity_variance_radps2
        return self._classes["sensor_msgs/msg/Imu"](
            header=self.header(msg.header),
            orientation=self.quaternion(msg.orientation_yaw_rad),
            orientation_covariance=orientation_cov,
            angular_velocity=self._vector3(x=0.0, y=0.0, z=float(msg.angular_velocity_z_radps)),
            angular_velocity_covariance=angular_cov,
            linear_acceleration=self._vector3(
                x=float(msg.linear_acceleration_x_mps2),
                y=float(msg.linear_acceleration_y_mps2),
                z=0.0,
            ),
            linear_acceleration_covariance=np.zeros(9),
        )

    def navsat_fix(self, msg: NavSatFix) -> Any:
        """sensor_msgs/NavSatFix (GPS service)."""
        status = self._navsat_status(
            status=int(msg.status), service=self._navsat_status.SERVICE_GPS
        )
        return self._classes["sensor_msgs/msg/NavSatFix"](
            header=self.header(msg.header),
            status=status,
            latitude=float(msg.latitude_deg),
            longitude=float(msg.longitude_deg),
            altitude=float(msg.altitude_m),
            position_covariance=np.asarray(msg.position_covariance, dtype=np.float64).reshape(9),
            position_covariance_type=int(msg.position_covariance_type),
        )

    def transform_stamped(self, msg: TransformStamped) -> Any:
        """geometry_msgs/TransformStamped with z = 0."""
        pose = msg.transform
        return self._transform_stamped(
            header=self.header(msg.header),
            child_frame_id=msg.child_frame_id,
            transform=self._transform(
                translation=self._vector3(x=float(pose.x_m), y=float(pose.y_m), z=0.0),
                rotation=self.quaternion(pose.yaw_rad),
            ),
        )

    def tf_message(self, transforms: tuple[TransformStamped, ...]) -> Any:
        """tf2_msgs/TFMessage."""
        return self._classes["tf2_msgs/msg/TFMessage"](
            transforms=[self.transform_stamped(t) for t in transforms]
        )

    def poses(self, poses: FloatArray) -> list[Any]:
        """geometry_msgs/Pose list of an (N, 3) array of (x_m, y_m, yaw_rad)."""
        arr = np.asarray(poses, dtype=np.float64).reshape(-1, 3)
        return [self.pose(Pose2D(float(x), float(y), float(yaw))) for x, y, yaw in arr]

    def path(self, msg: Path) -> Any:
        """nav_msgs/Path; every pose carries the path's header."""
        header = self.header(msg.header)
        return self._classes["nav_msgs/msg/Path"](
            header=header,
            poses=[self._pose_stamped(header=header, pose=p) for p in self.poses(msg.poses)],
        )

    def pose_array(self, msg: PoseArray) -> Any:
        """geometry_msgs/PoseArray."""
        return self._classes["geometry_msgs/msg/PoseArray"](
            header=self.header(msg.header), poses=self.poses(msg.poses)
        )

    def point_cloud(self, msg: PointCloud2) -> Any:
        """sensor_msgs/PointCloud2, unorganised, x, y, z float32, little endian."""
        pts = np.ascontiguousarray(np.asarray(msg.points).reshape(-1, 3), dtype="<f4")
        fields = [
            self._point_field(name=name, offset=4 * i, datatype=self._point_field.FLOAT32, count=1)
            for i, name in enumerate(("x", "y", "z"))
        ]
        return self._classes["sensor_msgs/msg/PointCloud2"](
            header=self.header(msg.header),
            height=1,
            width=len(pts),
            fields=fields,
            is_bigendian=False,
            point_step=12,
            row_step=12 * len(pts),
            data=np.frombuffer(pts.tobytes(), dtype=np.uint8),
            is_dense=bool(np.isfinite(pts).all()),
        )

    def string(self, data: str) -> Any:
        """std_msgs/String."""
        return self._classes["std_msgs/msg/String"](data=data)

    def row_lines(self, msg: RowLines) -> Any:
        """visualization_msgs/MarkerArray: one LINE_LIST marker per wall (left 0, right 1)."""
        header = self.header(msg.header)
        markers = [
            self._line_marker(header, LEFT_ID, msg.left, (0.1, 0.8, 0.1)),
            self._line_marker(header, RIGHT_ID, msg.right, (0.9, 0.2, 0.1)),
        ]
        return self._classes["visualization_msgs/msg/MarkerArray"](markers=markers)

    def _line_marker(
        self, header: Any, marker_id: int, line: RowLine | None, rgb: tuple[float, float, float]
    ) -> Any:
        if line is None:
            action, points, text = self._marker.DELETE, [], ""
        else:
            action = self._marker.ADD
            points = [
                self._point(x=float(x), y=float(line.y_at(x)), z=0.0)
                for x in (line.x_min_m, line.x_max_m)
            ]
            text = json.dumps(
                {"m": line.m, "q_m": line.q_m, "x_min_m": line.x_min_m, "x_max_m": line.x_max_m}
            )
        return self._marker(
            header=header,
            ns=ROW_LINES_NS,
            id=marker_id,
            type=self._marker.LINE_LIST,
            action=action,
            pose=self.pose(Pose2D()),
            scale=self._vector3(x=0.05, y=0.0, z=0.0),
            color=self._color(r=rgb[0], g=rgb[1], b=rgb[2], a=1.0),
            lifetime=self._duration(sec=0, nanosec=0),
            frame_locked=False,
            points=points,
            colors=[],
            texture_resource="",
            texture=self._compressed_image(
                header=self._header(stamp=self.stamp(0.0), frame_id=""),
                format="",
                data=np.zeros(0, dtype=np.uint8),
            ),
            uv_coordinates=[],
            text=text,
            mesh_resource="",
            mesh_file=self._mesh_file(filename="", data=np.zeros(0, dtype=np.uint8)),
            mesh_use_embedded_materials=False,
        )


def covariance_6x6(cov_3x3: FloatArray) -> FloatArray:
    """Row-major 36-vector of ROS' 6×6 covariance from a 3×3 over (x, y, yaw)."""
    full = np.zeros(36)
    full[_PLANAR_FLAT] = np.asarray(cov_3x3, dtype=np.float64).reshape(9)
    return full


def covariance_3x3(cov_36: FloatArray) -> FloatArray:
    """The (x, y, yaw) block of a row-major 6×6 ROS covariance."""
    full = np.asarray(cov_36, dtype=np.float64).reshape(6, 6)
    block: FloatArray = full[np.ix_(_PLANAR_INDEX, _PLANAR_INDEX)].copy()
    return block


def yaw_of_quaternion(x: float, y: float, z: float, w: float) -> float:
    """Yaw (rad) of a quaternion (ZYX convention)."""
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def row_line_of_marker(marker: Any) -> RowLine | None:
    """The :class:`RowLine` a row-line marker carries, or None for a DELETE marker.

    Reads the exact parameters from the JSON ``text``; falls back to the two end
    points for markers written by other tools.
    """
    if int(marker.action) != 0 or len(marker.points) < 2:  # 0 = ADD
        return None
    if marker.text:
        try:
            p = json.loads(marker.text)
            return RowLine(float(p["m"]), float(p["q_m"]), float(p["x_min_m"]), float(p["x_max_m"]))
        except (ValueError, KeyError, TypeError):
            pass
    a, b = marker.points[0], marker.points[1]
    if b.x == a.x:
        return None
    m = (b.y - a.y) / (b.x - a.x)
    return RowLine(float(m), float(a.y - m * a.x), float(a.x), float(b.x))
