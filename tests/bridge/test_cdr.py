"""The bridge's bytes on the wire equal what ROS 2 Humble writes for the same message.

Oracle: ``rosbags`` serialises the Humble message (its own typestore of the Humble
``.msg`` definitions) that the recorder's converter builds from the planar message;
the bridge's IDL struct must serialise to the same CDR bytes, header included
(XCDR1 little endian, ``00 01 00 00``). Decoding rosbags' bytes gives back the
planar message.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from rosbags.typesys import Stores, get_typestore

from vinenav.bridge import idl
from vinenav.bridge.codec import IDL_TYPES, Codec, TimeBase, ros_time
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
from vinenav.io.ros_types import RosConverter

STORE = get_typestore(Stores.ROS2_HUMBLE)
H = Header(12.345678901, "laser")


def _cov(seed: int) -> np.ndarray:
    a = np.random.default_rng(seed).normal(size=(3, 3))
    return a @ a.T


def _ranges() -> np.ndarray:
    r = np.linspace(0.5, 29.0, 1081)
    r[10], r[20] = np.inf, -np.inf
    return r


MESSAGES: dict[str, object] = {
    "LaserScan": LaserScan(H, -2.356, 2.356, 0.00436, 0.0, 0.1, 0.02, 30.0, _ranges()),
    "Odometry": Odometry(
        Header(3.0, "odom"), "base_link", Pose2D(1.5, -2.0, 0.7), Twist(0.5, -0.1), _cov(1), _cov(2)
    ),
    "Imu": Imu(H, -1.2, 0.03, 0.4, -0.2, 1e-4, 1e-6),
    "NavSatFix": NavSatFix(
        H, 45.0628, 7.6616, 240.5, NavSatStatus.GBAS_FIX, np.diag([1e-4, 1e-4, 4e-4])
    ),
    "Twist": Twist(0.5, -0.25, 0.01),
    "TFMessage": TFMessage(
        (
            TransformStamped(Header(1.0, "odom"), "base_link", Pose2D(1.0, 2.0, -3.0)),
            TransformStamped(Header(1.0, "map"), "local", Pose2D(0.1, 0.2, 0.3)),
        )
    ),
    "Path": Path(Header(2.0, "map"), np.array([[0.0, 0.0, 0.0], [1.0, 0.5, 0.4], [2.0, 1.0, 0.8]])),
    "PoseArray": PoseArray(Header(2.0, "local"), np.array([[1.0, 2.0, 0.1], [3.0, 4.0, -0.2]])),
    "String": String("inrow — ünïcode"),
    "Bool": Bool(True),
    "PointCloud2": PointCloud2(
        Header(2.0, "local"), np.random.default_rng(3).uniform(-5, 5, size=(50, 3))
    ),
    "RowLines": RowLines(Header(2.0, "local"), RowLine(0.01, 1.4, 0.2, 6.0), None),
}


@pytest.mark.parametrize("name", MESSAGES)
def test_cdr_bytes_equal_rosbags_serialisation(name: str) -> None:
    msg = MESSAGES[name]
    ros_type, ros_msg = RosConverter().to_ros(msg)  # type: ignore[misc]
    expected = bytes(STORE.serialize_cdr(ros_msg, ros_type))
    encoded = Codec().encode(msg)
    assert encoded is not None
    assert encoded[0] == ros_type
    assert encoded[1].serialize() == expected
    assert expected[:4] == b"\x00\x01\x00\x00"  # XCDR1, little endian


def test_every_wire_type_is_a_humble_type_with_the_same_fields() -> None:
    for ros_type, cls in IDL_TYPES.items():
        humble = [name for name, _ in STORE.fielddefs[ros_type][1]]
        assert list(cls.__dataclass_fields__) == humble, ros_type


def test_clock_serialises_as_rosgraph_clock() -> None:
    clock = Codec(TimeBase(1_700_000_000_123_456_789)).clock(2.5)
    cls = STORE.types["rosgraph_msgs/msg/Clock"]
    time_cls = STORE.types["builtin_interfaces/msg/Time"]
    ref = cls(clock=time_cls(sec=1_700_000_002, nanosec=623_456_789))
    assert clock.serialize() == bytes(STORE.serialize_cdr(ref, "rosgraph_msgs/msg/Clock"))


def _decoded(name: str, codec: Codec) -> object:
    msg = MESSAGES[name]
    ros_type, ros_msg = RosConverter().to_ros(msg)  # type: ignore[misc]
    raw = bytes(STORE.serialize_cdr(ros_msg, ros_type))
    return codec.decode(IDL_TYPES[ros_type].deserialize(raw))


def test_laser_scan_decodes_with_float32_ranges_and_inf_kept() -> None:
    scan = _decoded("LaserScan", Codec())
    assert isinstance(scan, LaserScan)
    orig = MESSAGES["LaserScan"]
    assert isinstance(orig, LaserScan)
    np.testing.assert_array_equal(scan.ranges, orig.ranges.astype(np.float32).astype(np.float64))
    assert scan.header == orig.header
    assert scan.angle_increment_rad == pytest.approx(orig.angle_increment_rad, rel=1e-7)


def test_odometry_decodes_pose_twist_and_planar_covariance() -> None:
    odom = _decoded("Odometry", Codec())
    orig = MESSAGES["Odometry"]
    assert isinstance(odom, Odometry)
    assert isinstance(orig, Odometry)
    assert odom.child_frame_id == "base_link"
    assert odom.pose.x_m == orig.pose.x_m
    assert odom.pose.y_m == orig.pose.y_m
    assert odom.pose.yaw_rad == pytest.approx(orig.pose.yaw_rad, abs=1e-12)
    assert odom.twist == orig.twist
    np.testing.assert_allclose(odom.pose_covariance, orig.pose_covariance)
    np.testing.assert_allclose(odom.twist_covariance, orig.twist_covariance)


def test_imu_fix_twist_tf_decode() -> None:
    codec = Codec()
    imu = _decoded("Imu", codec)
    assert isinstance(imu, Imu)
    assert imu.orientation_yaw_rad == pytest.approx(-1.2, abs=1e-12)
    assert (imu.angular_velocity_z_radps, imu.orientation_variance_rad2) == (0.03, 1e-4)
    fix = _decoded("NavSatFix", codec)
    assert isinstance(fix, NavSatFix)
    assert (fix.latitude_deg, fix.status) == (45.0628, NavSatStatus.GBAS_FIX)
    assert fix.position_covariance_type is CovarianceType.DIAGONAL_KNOWN
    assert _decoded("Twist", codec) == MESSAGES["Twist"]
    tf = _decoded("TFMessage", codec)
    assert isinstance(tf, TFMessage)
    assert [t.child_frame_id for t in tf.transforms] == ["base_link", "local"]
    assert tf.transforms[0].transform.yaw_rad == pytest.approx(-3.0, abs=1e-12)


def test_time_base_maps_stamps_both_ways_to_the_nanosecond() -> None:
    base = TimeBase(1_700_000_000_999_999_999)
    codec = Codec(base)
    encoded = codec.encode(Twist())
    assert encoded is not None
    ns = base.to_ros_ns(12.345678901)
    assert ns == 1_700_000_000_999_999_999 + 12_345_678_901
    stamp = ros_time(ns)
    assert (stamp.sec, stamp.nanosec) == divmod(ns, 1_000_000_000)
    assert base.to_stack_s(stamp) == 12.345678901
    header = codec.header(idl.Header(stamp=stamp, frame_id="laser"))
    assert header == Header(12.345678901, "laser")


def test_stamps_before_the_origin_are_negative_stack_times() -> None:
    base = TimeBase(10 * 1_000_000_000)
    assert base.to_stack_s(idl.Time(sec=9, nanosec=500_000_000)) == -0.5
    assert math.isclose(base.to_stack_s(idl.Time(sec=10, nanosec=1)), 1e-9)


def test_graph_info_serialises_as_rmw_dds_common() -> None:
    gid = list(range(16)) + [0] * 8
    t = STORE.types
    ref_gid = t["rmw_dds_common/msg/Gid"](data=np.array(gid, dtype=np.uint8))
    ref = t["rmw_dds_common/msg/ParticipantEntitiesInfo"](
        gid=ref_gid,
        node_entities_info_seq=[
            t["rmw_dds_common/msg/NodeEntitiesInfo"](
                node_namespace="/",
                node_name="vinenav_drive",
                reader_gid_seq=[ref_gid],
                writer_gid_seq=[],
            )
        ],
    )
    expected = bytes(STORE.serialize_cdr(ref, "rmw_dds_common/msg/ParticipantEntitiesInfo"))
    mine = idl.ParticipantEntitiesInfo(
        gid=idl.Gid(gid),
        node_entities_info_seq=[idl.NodeEntitiesInfo("/", "vinenav_drive", [idl.Gid(gid)], [])],
    )
    assert mine.serialize() == expected
