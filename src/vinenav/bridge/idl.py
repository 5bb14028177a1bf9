"""The ROS 2 Humble messages the bridge speaks, as Cyclone DDS IDL structs.

Each class is the IDL that ``rosidl`` generates from the Humble ``.msg`` file
(ros2/common_interfaces, rcl_interfaces/builtin_interfaces, geometry2/tf2_msgs):
same fields, same order, same IDL types, and the DDS type name ROS 2 puts on the
wire — ``<package>::msg::dds_::<Name>_`` (rosidl_typesupport_introspection / the
rmw's name mangling). Structs are ``final`` and serialised as XCDR1 (plain CDR),
as rmw_cyclonedds does in Humble, so the bytes equal what a ROS 2 node and
``rosbags`` write (``tests/bridge/test_cdr.py`` checks every type).

``float32``/``float64`` are the ``.msg`` ``float32``/``float64``; ``uint8[]`` is
``sequence<uint8>``; fixed arrays (``float64[9]``) are IDL arrays.
"""

# No ``from __future__ import annotations`` here: Cyclone resolves string annotations
# by importing their module by name, so the IDL annotations must stay live objects.
from dataclasses import dataclass, field

import cyclonedds.idl.types as t
from cyclonedds.idl import IdlStruct


def _dds(package: str, name: str) -> str:
    """The DDS type name rosidl gives ``package/msg/name``."""
    return f"{package}::msg::dds_::{name}_"


# ---------------------------------------------------------------- builtin_interfaces


@dataclass
class Time(IdlStruct, typename=_dds("builtin_interfaces", "Time")):
    """builtin_interfaces/Time: seconds and nanoseconds since the clock's epoch."""

    sec: t.int32 = 0
    nanosec: t.uint32 = 0


@dataclass
class Duration(IdlStruct, typename=_dds("builtin_interfaces", "Duration")):
    """builtin_interfaces/Duration."""

    sec: t.int32 = 0
    nanosec: t.uint32 = 0


# ---------------------------------------------------------------- std_msgs


@dataclass
class Header(IdlStruct, typename=_dds("std_msgs", "Header")):
    """std_msgs/Header."""

    stamp: Time = field(default_factory=Time)
    frame_id: str = ""


@dataclass
class String(IdlStruct, typename=_dds("std_msgs", "String")):
    """std_msgs/String."""

    data: str = ""


@dataclass
class Bool(IdlStruct, typename=_dds("std_msgs", "Bool")):
    """std_msgs/Bool."""

    data: bool = False


@dataclass
class ColorRGBA(IdlStruct, typename=_dds("std_msgs", "ColorRGBA")):
    """std_msgs/ColorRGBA."""

    r: t.float32 = 0.0
    g: t.float32 = 0.0
    b: t.float32 = 0.0
    a: t.float32 = 0.0


# ---------------------------------------------------------------- rosgraph_msgs


@dataclass
class Clock(IdlStruct, typename=_dds("rosgraph_msgs", "Clock")):
    """rosgraph_msgs/Clock: the time of ``/clock`` (``use_sim_time``)."""

    clock: Time = field(default_factory=Time)


# ---------------------------------------------------------------- geometry_msgs


@dataclass
class Vector3(IdlStruct, typename=_dds("geometry_msgs", "Vector3")):
    """geometry_msgs/Vector3."""

    x: t.float64 = 0.0
    y: t.float64 = 0.0
    z: t.float64 = 0.0


@dataclass
class Point(IdlStruct, typename=_dds("geometry_msgs", "Point")):
    """geometry_msgs/Point."""

    x: t.float64 = 0.0
    y: t.float64 = 0.0
    z: t.float64 = 0.0


@dataclass
class Quaternion(IdlStruct, typename=_dds("geometry_msgs", "Quaternion")):
    """geometry_msgs/Quaternion (the .msg default is the identity, w = 1)."""

    x: t.float64 = 0.0
    y: t.float64 = 0.0
    z: t.float64 = 0.0
    w: t.float64 = 1.0


@dataclass
class Pose(IdlStruct, typename=_dds("geometry_msgs", "Pose")):
    """geometry_msgs/Pose."""

    position: Point = field(default_factory=Point)
    orientation: Quaternion = field(default_factory=Quaternion)


@dataclass
class PoseStamped(IdlStruct, typename=_dds("geometry_msgs", "PoseStamped")):
    """geometry_msgs/PoseStamped."""

    header: Header = field(default_factory=Header)
    pose: Pose = field(default_factory=Pose)


@dataclass
class PoseArray(IdlStruct, typename=_dds("geometry_msgs", "PoseArray")):
    """geometry_msgs/PoseArray."""

    header: Header = field(default_factory=Header)
    poses: t.sequence[Pose] = field(default_factory=list)


@dataclass
class PoseWithCovariance(IdlStruct, typename=_dds("geometry_msgs", "PoseWithCovariance")):
    """geometry_msgs/PoseWithCovariance: row-major 6×6 over (x, y, z, roll, pitch, yaw)."""

    pose: Pose = field(default_factory=Pose)
    covariance: t.array[t.float64, 36] = field(default_factory=lambda: [0.0] * 36)


@dataclass
class Twist(IdlStruct, typename=_dds("geometry_msgs", "Twist")):
    """geometry_msgs/Twist (``/cmd_vel`` in Humble)."""

    linear: Vector3 = field(default_factory=Vector3)
    angular: Vector3 = field(default_factory=Vector3)


@dataclass
class TwistWithCovariance(IdlStruct, typename=_dds("geometry_msgs", "TwistWithCovariance")):
    """geometry_msgs/TwistWithCovariance."""

    twist: Twist = field(default_factory=Twist)
    covariance: t.array[t.float64, 36] = field(default_factory=lambda: [0.0] * 36)


@dataclass
class Transform(IdlStruct, typename=_dds("geometry_msgs", "Transform")):
    """geometry_msgs/Transform."""

    translation: Vector3 = field(default_factory=Vector3)
    rotation: Quaternion = field(default_factory=Quaternion)


@dataclass
class TransformStamped(IdlStruct, typename=_dds("geometry_msgs", "TransformStamped")):
    """geometry_msgs/TransformStamped."""

    header: Header = field(default_factory=Header)
    child_frame_id: str = ""
    transform: Transform = field(default_factory=Transform)


# ---------------------------------------------------------------- tf2_msgs


@dataclass
class TFMessage(IdlStruct, typename=_dds("tf2_msgs", "TFMessage")):
    """tf2_msgs/TFMessage (``/tf`` and ``/tf_static``)."""

    transforms: t.sequence[TransformStamped] = field(default_factory=list)


# ---------------------------------------------------------------- nav_msgs


@dataclass
class Odometry(IdlStruct, typename=_dds("nav_msgs", "Odometry")):
    """nav_msgs/Odometry."""

    header: Header = field(default_factory=Header)
    child_frame_id: str = ""
    pose: PoseWithCovariance = field(default_factory=PoseWithCovariance)
    twist: TwistWithCovariance = field(default_factory=TwistWithCovariance)


@dataclass
class Path(IdlStruct, typename=_dds("nav_msgs", "Path")):
    """nav_msgs/Path."""

    header: Header = field(default_factory=Header)
    poses: t.sequence[PoseStamped] = field(default_factory=list)


# ---------------------------------------------------------------- sensor_msgs


@dataclass
class LaserScan(IdlStruct, typename=_dds("sensor_msgs", "LaserScan")):
    """sensor_msgs/LaserScan."""

    header: Header = field(default_factory=Header)
    angle_min: t.float32 = 0.0
    angle_max: t.float32 = 0.0
    angle_increment: t.float32 = 0.0
    time_increment: t.float32 = 0.0
    scan_time: t.float32 = 0.0
    range_min: t.float32 = 0.0
    range_max: t.float32 = 0.0
    ranges: t.sequence[t.float32] = field(default_factory=list)
    intensities: t.sequence[t.float32] = field(default_factory=list)


@dataclass
class Imu(IdlStruct, typename=_dds("sensor_msgs", "Imu")):
    """sensor_msgs/Imu: covariances row-major 3×3 about x, y, z."""

    header: Header = field(default_factory=Header)
    orientation: Quaternion = field(default_factory=Quaternion)
    orientation_covariance: t.array[t.float64, 9] = field(default_factory=lambda: [0.0] * 9)
    angular_velocity: Vector3 = field(default_factory=Vector3)
    angular_velocity_covariance: t.array[t.float64, 9] = field(default_factory=lambda: [0.0] * 9)
    linear_acceleration: Vector3 = field(default_factory=Vector3)
    linear_acceleration_covariance: t.array[t.float64, 9] = field(default_factory=lambda: [0.0] * 9)


@dataclass
class NavSatStatus(IdlStruct, typename=_dds("sensor_msgs", "NavSatStatus")):
    """sensor_msgs/NavSatStatus: ``status`` −1 NO_FIX … 2 GBAS_FIX, ``service`` bit mask."""

    status: t.int8 = 0
    service: t.uint16 = 0


#: sensor_msgs/NavSatStatus.SERVICE_GPS.
SERVICE_GPS = 1


@dataclass
class NavSatFix(IdlStruct, typename=_dds("sensor_msgs", "NavSatFix")):
    """sensor_msgs/NavSatFix: WGS84 degrees, ellipsoidal altitude, ENU covariance (m²)."""

    header: Header = field(default_factory=Header)
    status: NavSatStatus = field(default_factory=NavSatStatus)
    latitude: t.float64 = 0.0
    longitude: t.float64 = 0.0
    altitude: t.float64 = 0.0
    position_covariance: t.array[t.float64, 9] = field(default_factory=lambda: [0.0] * 9)
    position_covariance_type: t.uint8 = 0


@dataclass
class PointField(IdlStruct, typename=_dds("sensor_msgs", "PointField")):
    """sensor_msgs/PointField."""

    name: str = ""
    offset: t.uint32 = 0
    datatype: t.uint8 = 0
    count: t.uint32 = 0


#: sensor_msgs/PointField.FLOAT32.
FLOAT32 = 7


@dataclass
class PointCloud2(IdlStruct, typename=_dds("sensor_msgs", "PointCloud2")):
    """sensor_msgs/PointCloud2."""

    header: Header = field(default_factory=Header)
    height: t.uint32 = 0
    width: t.uint32 = 0
    fields: t.sequence[PointField] = field(default_factory=list)
    is_bigendian: bool = False
    point_step: t.uint32 = 0
    row_step: t.uint32 = 0
    data: t.sequence[t.uint8] = field(default_factory=list)
    is_dense: bool = False


@dataclass
class CompressedImage(IdlStruct, typename=_dds("sensor_msgs", "CompressedImage")):
    """sensor_msgs/CompressedImage (inside Marker)."""

    header: Header = field(default_factory=Header)
    format: str = ""
    data: t.sequence[t.uint8] = field(default_factory=list)


# ---------------------------------------------------------------- visualization_msgs


@dataclass
class UVCoordinate(IdlStruct, typename=_dds("visualization_msgs", "UVCoordinate")):
    """visualization_msgs/UVCoordinate."""

    u: t.float32 = 0.0
    v: t.float32 = 0.0


@dataclass
class MeshFile(IdlStruct, typename=_dds("visualization_msgs", "MeshFile")):
    """visualization_msgs/MeshFile."""

    filename: str = ""
    data: t.sequence[t.uint8] = field(default_factory=list)


@dataclass
class Marker(IdlStruct, typename=_dds("visualization_msgs", "Marker")):
    """visualization_msgs/Marker (Humble: with texture, UV coordinates and mesh file)."""

    header: Header = field(default_factory=Header)
    ns: str = ""
    id: t.int32 = 0
    type: t.int32 = 0
    action: t.int32 = 0
    pose: Pose = field(default_factory=Pose)
    scale: Vector3 = field(default_factory=Vector3)
    color: ColorRGBA = field(default_factory=ColorRGBA)
    lifetime: Duration = field(default_factory=Duration)
    frame_locked: bool = False
    points: t.sequence[Point] = field(default_factory=list)
    colors: t.sequence[ColorRGBA] = field(default_factory=list)
    texture_resource: str = ""
    texture: CompressedImage = field(default_factory=CompressedImage)
    uv_coordinates: t.sequence[UVCoordinate] = field(default_factory=list)
    text: str = ""
    mesh_resource: str = ""
    mesh_file: MeshFile = field(default_factory=MeshFile)
    mesh_use_embedded_materials: bool = False


@dataclass
class MarkerArray(IdlStruct, typename=_dds("visualization_msgs", "MarkerArray")):
    """visualization_msgs/MarkerArray (``/row_lines``)."""

    markers: t.sequence[Marker] = field(default_factory=list)


# ---------------------------------------------------------------- rmw_dds_common


@dataclass
class Gid(IdlStruct, typename=_dds("rmw_dds_common", "Gid")):
    """rmw_dds_common/Gid: an entity's DDS GUID (16 bytes), zero-padded to 24."""

    data: t.array[t.uint8, 24] = field(default_factory=lambda: [0] * 24)


@dataclass
class NodeEntitiesInfo(IdlStruct, typename=_dds("rmw_dds_common", "NodeEntitiesInfo")):
    """rmw_dds_common/NodeEntitiesInfo: one node and the readers and writers it owns."""

    node_namespace: t.bounded_str[256] = ""
    node_name: t.bounded_str[256] = ""
    reader_gid_seq: t.sequence[Gid] = field(default_factory=list)
    writer_gid_seq: t.sequence[Gid] = field(default_factory=list)


@dataclass
class ParticipantEntitiesInfo(
    IdlStruct, typename=_dds("rmw_dds_common", "ParticipantEntitiesInfo")
):
    """rmw_dds_common/ParticipantEntitiesInfo, on ``ros_discovery_info``: the ROS graph."""

    gid: Gid = field(default_factory=Gid)
    node_entities_info_seq: t.sequence[NodeEntitiesInfo] = field(default_factory=list)
