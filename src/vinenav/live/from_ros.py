"""ROS 2 messages of a vinenav bag back into vinenav messages (for the replay).

The inverse of :class:`vinenav.io.ros_types.RosConverter` for what the live view
shows: each function takes a message deserialised by ``rosbags`` (ROS 2 Humble
types) and returns the planar :mod:`vinenav.core.messages` dataclass the live
server converts, so a replay goes through exactly the conversions of a live run.
Out-of-plane parts (z, roll, pitch) are dropped, as the recorder never writes them.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from vinenav.core.clock import NS_PER_S
from vinenav.core.geometry import Pose2D
from vinenav.core.messages import (
    Bool,
    CovarianceType,
    Header,
    LaserScan,
    NavSatFix,
    NavSatStatus,
    Odometry,
    Path,
    PointCloud2,
    PoseArray,
    RowLines,
    String,
    TransformStamped,
    Twist,
)
from vinenav.io.ros_types import (
    LEFT_ID,
    RIGHT_ID,
    covariance_3x3,
    row_line_of_marker,
    yaw_of_quaternion,
)

#: PointCloud2 datatype code of FLOAT32 (sensor_msgs/PointField).
_FLOAT32 = 7


def header(ros_header: Any) -> Header:
    """std_msgs/Header → :class:`Header` (stamp in s)."""
    stamp = ros_header.stamp
    return Header(int(stamp.sec) + int(stamp.nanosec) / NS_PER_S, str(ros_header.frame_id))


def pose(ros_pose: Any) -> Pose2D:
    """geometry_msgs/Pose → planar pose."""
    q = ros_pose.orientation
    return Pose2D(
        float(ros_pose.position.x),
        float(ros_pose.position.y),
        yaw_of_quaternion(float(q.x), float(q.y), float(q.z), float(q.w)),
    )


def laser_scan(msg: Any) -> LaserScan:
    """sensor_msgs/LaserScan."""
    return LaserScan(
        header(msg.header),
        float(msg.angle_min),
        float(msg.angle_max),
        float(msg.angle_increment),
        float(msg.time_increment),
        float(msg.scan_time),
        float(msg.range_min),
        float(msg.range_max),
        np.asarray(msg.ranges, dtype=np.float64),
    )


def odometry(msg: Any) -> Odometry:
    """nav_msgs/Odometry (planar pose, body twist, (x, y, yaw) covariance blocks)."""
    tw = msg.twist.twist
    return Odometry(
        header(msg.header),
        str(msg.child_frame_id),
        pose(msg.pose.pose),
        Twist(float(tw.linear.x), float(tw.angular.z), float(tw.linear.y)),
        covariance_3x3(np.asarray(msg.pose.covariance)),
        covariance_3x3(np.asarray(msg.twist.covariance)),
    )


def navsat_fix(msg: Any) -> NavSatFix:
    """sensor_msgs/NavSatFix."""
    return NavSatFix(
        header(msg.header),
        float(msg.latitude),
        float(msg.longitude),
        float(msg.altitude),
        NavSatStatus(int(msg.status.status)),
        np.asarray(msg.position_covariance, dtype=np.float64).reshape(3, 3),
        CovarianceType(int(msg.position_covariance_type)),
    )


def transforms(msg: Any) -> list[TransformStamped]:
    """tf2_msgs/TFMessage → one :class:`TransformStamped` per transform."""
    out = []
    for tr in msg.transforms:
        t = tr.transform
        q = t.rotation
        planar = Pose2D(
            float(t.translation.x),
            float(t.translation.y),
            yaw_of_quaternion(float(q.x), float(q.y), float(q.z), float(q.w)),
        )
        out.append(TransformStamped(header(tr.header), str(tr.child_frame_id), planar))
    return out


def row_lines(msg: Any) -> RowLines | None:
    """visualization_msgs/MarkerArray of the recorder (left id 0, right id 1)."""
    if not msg.markers:
        return None
    by_id = {int(m.id): m for m in msg.markers}
    left, right = by_id.get(LEFT_ID), by_id.get(RIGHT_ID)
    return RowLines(
        header(msg.markers[0].header),
        row_line_of_marker(left) if left is not None else None,
        row_line_of_marker(right) if right is not None else None,
    )


def point_cloud(msg: Any) -> PointCloud2:
    """sensor_msgs/PointCloud2 with float32 x, y, z fields → (N, 3) array."""
    offsets = {f.name: int(f.offset) for f in msg.fields if int(f.datatype) == _FLOAT32}
    n = int(msg.width) * int(msg.height)
    step = int(msg.point_step)
    data = np.frombuffer(np.asarray(msg.data, dtype=np.uint8).tobytes(), dtype=np.uint8)
    points = np.zeros((n, 3))
    if n and step and {"x", "y", "z"} <= set(offsets):
        rows = data[: n * step].reshape(n, step)
        for col, name in enumerate("xyz"):
            o = offsets[name]
            points[:, col] = rows[:, o : o + 4].copy().view("<f4").reshape(n)
    return PointCloud2(header(msg.header), points)


def _pose_rows(ros_poses: Any) -> np.ndarray:
    rows = [(p.x_m, p.y_m, p.yaw_rad) for p in (pose(rp) for rp in ros_poses)]
    return np.asarray(rows, dtype=np.float64).reshape(-1, 3)


def path(msg: Any) -> Path:
    """nav_msgs/Path."""
    return Path(header(msg.header), _pose_rows([ps.pose for ps in msg.poses]))


def pose_array(msg: Any) -> PoseArray:
    """geometry_msgs/PoseArray."""
    return PoseArray(header(msg.header), _pose_rows(msg.poses))


def string(msg: Any) -> String:
    """std_msgs/String."""
    return String(str(msg.data))


def boolean(msg: Any) -> Bool:
    """std_msgs/Bool."""
    return Bool(bool(msg.data))


#: ROS type name → converter, for every type the live view shows.
CONVERTERS: dict[str, Any] = {
    "sensor_msgs/msg/LaserScan": laser_scan,
    "nav_msgs/msg/Odometry": odometry,
    "sensor_msgs/msg/NavSatFix": navsat_fix,
    "visualization_msgs/msg/MarkerArray": row_lines,
    "sensor_msgs/msg/PointCloud2": point_cloud,
    "nav_msgs/msg/Path": path,
    "geometry_msgs/msg/PoseArray": pose_array,
    "std_msgs/msg/String": string,
    "std_msgs/msg/Bool": boolean,
}
