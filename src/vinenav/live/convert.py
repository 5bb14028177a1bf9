"""vinenav messages as Foxglove's well-known schemas (pure functions, no I/O).

Each function maps one bus message (:mod:`vinenav.core.messages`) onto the
``foxglove.*`` schema the Foxglove 3D, Map and Plot panels read without
configuration (docs.foxglove.dev, "Message schemas"):

=======================  ==========================  =====================================
vinenav                  Foxglove                    notes
=======================  ==========================  =====================================
LaserScan                foxglove.LaserScan          angles evenly spaced, ``inf`` = no return
Odometry                 foxglove.PoseInFrame        pose of the child frame in the header frame
NavSatFix                foxglove.LocationFix        ENU covariance, row-major 3×3
TransformStamped         foxglove.FrameTransform     parent = header frame
Path, PoseArray          foxglove.PosesInFrame       planar poses, z = 0
PointCloud2              foxglove.PointCloud         x, y, z float32, 12-byte stride
RowLines                 foxglove.SceneUpdate        one line per wall over [x_min, x_max]
=======================  ==========================  =====================================

Planar values become 3D as the recorder does (z = 0, quaternion from yaw); stamps
are sim time, exact to the nanosecond.
"""

from __future__ import annotations

import math

import numpy as np
from foxglove.messages import (
    Color,
    FrameTransform,
    LinePrimitive,
    LinePrimitiveLineType,
    LocationFix,
    LocationFixPositionCovarianceType,
    PackedElementField,
    PackedElementFieldNumericType,
    Point3,
    PointCloud,
    Pose,
    PoseInFrame,
    PosesInFrame,
    Quaternion,
    SceneEntity,
    SceneUpdate,
    Timestamp,
    Vector3,
)
from foxglove.messages import LaserScan as FgLaserScan

from vinenav.core.clock import NS_PER_S, seconds_to_ns
from vinenav.core.geometry import FloatArray, Pose2D
from vinenav.core.messages import (
    LaserScan,
    NavSatFix,
    NavSatStatus,
    Odometry,
    PointCloud2,
    RowLine,
    RowLines,
    TransformStamped,
)

#: Row-line colours, as the recorder's markers: left green, right red.
LEFT_RGBA = (0.1, 0.8, 0.1, 1.0)
RIGHT_RGBA = (0.9, 0.2, 0.1, 1.0)
#: Entity id of the row lines in their SceneUpdate.
ROW_LINES_ENTITY = "row_lines"
#: Line width (m) of the row lines in the 3D panel.
ROW_LINE_WIDTH_M = 0.05


def timestamp(stamp_s: float) -> Timestamp:
    """A Foxglove timestamp of a sim time (s)."""
    return timestamp_ns(seconds_to_ns(stamp_s))


def timestamp_ns(stamp_ns: int) -> Timestamp:
    """A Foxglove timestamp of a sim time (ns)."""
    sec, nsec = divmod(stamp_ns, NS_PER_S)
    return Timestamp(sec, nsec)


def quaternion(yaw_rad: float) -> Quaternion:
    """Rotation about +z by ``yaw_rad``."""
    return Quaternion(x=0.0, y=0.0, z=math.sin(0.5 * yaw_rad), w=math.cos(0.5 * yaw_rad))


def pose(p: Pose2D) -> Pose:
    """A planar pose at z = 0."""
    return Pose(position=Vector3(x=p.x_m, y=p.y_m, z=0.0), orientation=quaternion(p.yaw_rad))


def color(rgba: tuple[float, float, float, float]) -> Color:
    """A Foxglove colour from (r, g, b, a) in 0–1."""
    r, g, b, a = rgba
    return Color(r=r, g=g, b=b, a=a)


def laser_scan(msg: LaserScan) -> FgLaserScan:
    """foxglove.LaserScan; beam i is at ``start + i·(end − start)/(n − 1)`` as in ROS."""
    n = len(msg.ranges)
    end = msg.angle_min_rad + msg.angle_increment_rad * (n - 1) if n > 1 else msg.angle_max_rad
    return FgLaserScan(
        timestamp=timestamp(msg.header.stamp_s),
        frame_id=msg.header.frame_id,
        pose=pose(Pose2D()),
        start_angle=msg.angle_min_rad,
        end_angle=end,
        ranges=msg.ranges.tolist(),
    )


def odometry_pose(msg: Odometry) -> PoseInFrame:
    """The pose of an Odometry message: ``child_frame_id`` in ``header.frame_id``."""
    return PoseInFrame(
        timestamp=timestamp(msg.header.stamp_s), frame_id=msg.header.frame_id, pose=pose(msg.pose)
    )


_COVARIANCE_TYPE = {
    0: LocationFixPositionCovarianceType.Unknown,
    1: LocationFixPositionCovarianceType.Approximated,
    2: LocationFixPositionCovarianceType.DiagonalKnown,
    3: LocationFixPositionCovarianceType.Known,
}


def location_fix(msg: NavSatFix) -> LocationFix:
    """foxglove.LocationFix (the Map panel); the ENU covariance row-major."""
    return LocationFix(
        timestamp=timestamp(msg.header.stamp_s),
        frame_id=msg.header.frame_id,
        latitude=msg.latitude_deg,
        longitude=msg.longitude_deg,
        altitude=msg.altitude_m,
        position_covariance=np.asarray(msg.position_covariance, dtype=np.float64)
        .reshape(9)
        .tolist(),
        position_covariance_type=_COVARIANCE_TYPE[int(msg.position_covariance_type)],
    )


def fix_quality(msg: NavSatFix) -> dict[str, object]:
    """What the layout plots of a fix: status name and code, horizontal σ (m)."""
    cov = np.asarray(msg.position_covariance, dtype=np.float64).reshape(3, 3)
    var = 0.5 * (float(cov[0, 0]) + float(cov[1, 1]))
    return {
        "t_s": msg.header.stamp_s,
        "status": NavSatStatus(int(msg.status)).name,
        "status_code": int(msg.status),
        "sigma_m": math.sqrt(var) if var > 0.0 else None,
    }


def frame_transform(msg: TransformStamped) -> FrameTransform:
    """foxglove.FrameTransform: the child frame's pose in the parent (header) frame."""
    t = msg.transform
    return FrameTransform(
        timestamp=timestamp(msg.header.stamp_s),
        parent_frame_id=msg.header.frame_id,
        child_frame_id=msg.child_frame_id,
        translation=Vector3(x=t.x_m, y=t.y_m, z=0.0),
        rotation=quaternion(t.yaw_rad),
    )


def poses_in_frame(stamp_s: float, frame_id: str, poses: FloatArray) -> PosesInFrame:
    """foxglove.PosesInFrame of an (N, 3) array of x_m, y_m, yaw_rad."""
    return PosesInFrame(
        timestamp=timestamp(stamp_s),
        frame_id=frame_id,
        poses=[pose(Pose2D(float(x), float(y), float(yaw))) for x, y, yaw in poses],
    )


_XYZ_FIELDS = (("x", 0), ("y", 4), ("z", 8))


def point_cloud(msg: PointCloud2) -> PointCloud:
    """foxglove.PointCloud with float32 x, y, z (the recorder's PointCloud2 layout)."""
    points = np.ascontiguousarray(np.asarray(msg.points, dtype="<f4").reshape(-1, 3))
    return PointCloud(
        timestamp=timestamp(msg.header.stamp_s),
        frame_id=msg.header.frame_id,
        pose=pose(Pose2D()),
        point_stride=12,
        fields=[
            PackedElementField(name=n, offset=o, type=PackedElementFieldNumericType.Float32)
            for n, o in _XYZ_FIELDS
        ],
        data=points.tobytes(),
    )


def _line(line: RowLine, rgba: tuple[float, float, float, float]) -> LinePrimitive:
    ends = [Point3(x=x, y=line.y_at(x), z=0.0) for x in (line.x_min_m, line.x_max_m)]
    return LinePrimitive(
        type=LinePrimitiveLineType.LineStrip,
        pose=pose(Pose2D()),
        thickness=ROW_LINE_WIDTH_M,
        scale_invariant=False,
        points=ends,
        color=color(rgba),
    )


def row_lines_scene(msg: RowLines) -> SceneUpdate:
    """The two walls as lines in the navigation frame; a missing wall draws nothing.

    One entity, replaced by every update (same id), so a wall that disappears goes.
    """
    lines = [
        _line(line, rgba)
        for line, rgba in ((msg.left, LEFT_RGBA), (msg.right, RIGHT_RGBA))
        if line is not None
    ]
    entity = SceneEntity(
        timestamp=timestamp(msg.header.stamp_s),
        frame_id=msg.header.frame_id,
        id=ROW_LINES_ENTITY,
        lines=lines,
    )
    return SceneUpdate(entities=[entity])


def lateral_offset(lines: RowLines, robot: Pose2D) -> dict[str, object]:
    """The robot's place between the walls, both expressed in the navigation frame.

    At the robot's x: ``d_left_m = y_left − y``, ``d_right_m = y − y_right`` (§3.2.3's
    d0, d1), ``lateral_offset_m = y − (y_left + y_right)/2`` (+ = left of the row's
    middle) and ``drift = (d0 − d1)/(d0 + d1)`` (eq. 3.4, with d0 the left wall).
    A missing wall leaves its values (and the offset) null.
    """
    x, y = robot.x_m, robot.y_m
    d_left = lines.left.y_at(x) - y if lines.left is not None else None
    d_right = y - lines.right.y_at(x) if lines.right is not None else None
    offset = drift = None
    if d_left is not None and d_right is not None:
        offset = 0.5 * (d_right - d_left)
        width = d_left + d_right
        drift = (d_left - d_right) / width if width > 0.0 else None
    return {
        "t_s": lines.header.stamp_s,
        "frame_id": lines.header.frame_id,
        "lateral_offset_m": offset,
        "d_left_m": d_left,
        "d_right_m": d_right,
        "drift": drift,
    }
