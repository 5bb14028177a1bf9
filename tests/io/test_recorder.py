"""The rosbag2/MCAP recorder: a bag written from bus and TF traffic reads back.

Read back twice, with two independent readers: ``mcap`` + ``mcap-ros2-support``
(what Foxglove's decoder does) and ``rosbags``' AnyReader (what ``ros2 bag`` and
PlotJuggler's rosbag2 loader see): topic list, ROS types, counts and values.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rosbags.highlevel import AnyReader

from vinenav.core.bus import Bus
from vinenav.core.clock import Clock
from vinenav.core.geometry import Pose2D
from vinenav.core.messages import (
    Bool,
    Header,
    Imu,
    LaserScan,
    NavSatFix,
    Odometry,
    PointCloud2,
    PoseArray,
    RowLine,
    RowLines,
    String,
    Twist,
)
from vinenav.core.messages import Path as PathMsg
from vinenav.core.tf import TfBuffer
from vinenav.io.recorder import Recorder, RecorderError, partial_path
from vinenav.io.ros_types import humble_typestore, row_line_of_marker, yaw_of_quaternion

EXPECTED_TYPES = {
    "/scan": "sensor_msgs/msg/LaserScan",
    "/odom": "nav_msgs/msg/Odometry",
    "/odometry/filtered": "nav_msgs/msg/Odometry",
    "/imu/data": "sensor_msgs/msg/Imu",
    "/gps/fix": "sensor_msgs/msg/NavSatFix",
    "/cmd_vel": "geometry_msgs/msg/Twist",
    "/tf": "tf2_msgs/msg/TFMessage",
    "/tf_static": "tf2_msgs/msg/TFMessage",
    "/row_lines": "visualization_msgs/msg/MarkerArray",
    "/row_walls": "sensor_msgs/msg/PointCloud2",
    "/plan": "nav_msgs/msg/Path",
    "/goals": "geometry_msgs/msg/PoseArray",
    "/navigation_mode": "std_msgs/msg/String",
    "/bt/trace": "std_msgs/msg/String",
    "/end_of_mission": "std_msgs/msg/Bool",
    "/ground_truth/odom": "nav_msgs/msg/Odometry",
    "/vinenav/run_info": "std_msgs/msg/String",
}

#: 2 s of synthetic traffic at the rates of DESIGN.md §1: 50 Hz odom/IMU/TF/ground
#: truth, 10 Hz scan and row lines, 5 Hz GNSS, 20 Hz cmd_vel.
STEPS = 100
EXPECTED_COUNTS = {
    "/scan": 20,
    "/odom": 100,
    "/odometry/filtered": 100,
    "/imu/data": 100,
    "/gps/fix": 10,
    "/cmd_vel": 50,
    "/tf": 200 + 1,  # odom→base_link and map→odom each step, plus map→local once
    "/tf_static": 2,  # imu_link (set before recording) and laser
    "/row_lines": 20,
    "/row_walls": 20,
    "/plan": 2,
    "/goals": 2,
    "/navigation_mode": 2,
    "/bt/trace": 20,
    "/end_of_mission": 1,
    "/ground_truth/odom": 100,
    "/vinenav/run_info": 1,
}


class _Unrecordable:
    """A message type without a ROS form."""


def _write_synthetic_bag(out: Path) -> Recorder:
    bus, tf, clock = Bus(), TfBuffer(), Clock()
    # Set before recording starts (as a mission does at startup): still recorded.
    tf.set_transform("base_link", "imu_link", Pose2D(0.0, 0.05, 0.0), 0.0, static=True)
    rec = Recorder(bus, tf, clock, out)
    tf.set_transform("base_link", "laser", Pose2D(0.12, 0.0, 0.0), 0.0, static=True)
    tf.set_transform("map", "local", Pose2D(1.0, 2.0, 0.3), 0.0)
    for k in range(STEPS):
        clock.advance_to(k * 20_000_000)
        t = clock.now_s
        pose = Pose2D(0.5 * t, 0.01 * t, 0.02 * t)
        cov = np.diag([0.01, 0.02, 0.003])
        bus.publish(
            "/odom",
            Odometry(Header(t, "odom"), "base_link", pose, Twist(0.5, 0.02), cov, cov * 2),
        )
        bus.publish(
            "/odometry/filtered", Odometry(Header(t, "odom"), "base_link", pose, Twist(0.5))
        )
        bus.publish("/imu/data", Imu(Header(t, "base_link"), pose.yaw_rad, 0.02, 0.1, 0.0, 1e-4))
        tf.set_transform("odom", "base_link", pose, t)
        tf.set_transform("map", "odom", Pose2D(0.1, -0.1, 0.01), t)
        rec.write_ground_truth(t, Pose2D(pose.x_m + 0.01, pose.y_m, pose.yaw_rad), Twist(0.5))
        if k % 2 == 0:
            bus.publish("/cmd_vel", Twist(0.5, 0.1 * math.sin(t)))
            bus.publish("/unrecordable", _Unrecordable())
        if k % 5 == 0:
            ranges = np.full(1081, np.inf)
            ranges[100:200] = 2.5
            bus.publish(
                "/scan",
                LaserScan(
                    Header(t, "laser"),
                    -2.356,
                    2.356,
                    math.radians(0.25),
                    0.0,
                    0.1,
                    0.02,
                    30.0,
                    ranges,
                ),
            )
            left = RowLine(0.01, 1.1 + 0.001 * k, 0.5, 6.0)
            right = None if k == 5 else RowLine(-0.02, -1.2, 0.4, 5.5)
            bus.publish("/row_lines", RowLines(Header(t, "map"), left, right))
            cloud = np.random.default_rng(k).normal(size=(30, 3))
            bus.publish("/row_walls", PointCloud2(Header(t, "map"), cloud))
            bus.publish("/bt/trace", String(f"tick {k}"))
        if k % 10 == 0:
            bus.publish(
                "/gps/fix",
                NavSatFix(
                    Header(t, "gps"), 45.0 + 1e-6 * k, 7.6, 240.0, position_covariance=np.eye(3)
                ),
            )
        if k % 50 == 0:
            poses = np.array([[0.0, 0.0, 0.0], [1.0, 0.1, 0.1], [2.0, 0.2, 0.2]])
            bus.publish("/plan", PathMsg(Header(t, "map"), poses))
            bus.publish("/goals", PoseArray(Header(t, "map"), poses[1:]))
            bus.publish("/navigation_mode", String("inrow" if k == 0 else "endrow"))
    bus.publish("/end_of_mission", Bool(True))
    rec.write_run_info(clock.now_s, {"algorithm": "lidar", "seed": 3})
    return rec


@pytest.fixture(scope="module")
def bag(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Recorder]:
    out = tmp_path_factory.mktemp("rec") / "bag"
    rec = _write_synthetic_bag(out)
    assert not out.exists(), "an open bag must not sit at its final path"
    assert partial_path(out).is_dir()
    rec.close()
    return out, rec


def test_bag_directory_is_rosbag2_mcap(bag: tuple[Path, Recorder]) -> None:
    out, rec = bag
    assert (out / "metadata.yaml").is_file()
    assert [p.name for p in out.glob("*.mcap")] == ["bag.mcap"]
    assert not partial_path(out).exists()
    assert rec.skipped_topics == {"/unrecordable": "_Unrecordable"}
    assert "storage_identifier: mcap" in (out / "metadata.yaml").read_text()


def test_mcap_ros2_decoder_reads_topics_types_counts(bag: tuple[Path, Recorder]) -> None:
    out, _ = bag
    counts: dict[str, int] = {}
    types: dict[str, str] = {}
    decoded: dict[str, list[object]] = {}
    with next(out.glob("*.mcap")).open("rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for schema, channel, _message, msg in reader.iter_decoded_messages():
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
            types[channel.topic] = schema.name
            decoded.setdefault(channel.topic, []).append(msg)
    assert types == EXPECTED_TYPES
    assert counts == EXPECTED_COUNTS
    odom = decoded["/odom"][-1]
    t_last = (STEPS - 1) * 0.02
    assert odom.header.stamp.sec + odom.header.stamp.nanosec * 1e-9 == pytest.approx(t_last)
    assert odom.pose.pose.position.x == pytest.approx(0.5 * t_last)
    q = odom.pose.pose.orientation
    assert yaw_of_quaternion(q.x, q.y, q.z, q.w) == pytest.approx(0.02 * t_last)
    cov = np.asarray(odom.pose.covariance).reshape(6, 6)
    assert cov[0, 0] == pytest.approx(0.01)
    assert cov[5, 5] == pytest.approx(0.003)
    assert cov[2, 2] == 0.0
    cloud = decoded["/row_walls"][0]
    assert [f.name for f in cloud.fields] == ["x", "y", "z"]
    pts = np.frombuffer(bytes(cloud.data), dtype="<f4").reshape(-1, 3)
    np.testing.assert_allclose(pts, np.random.default_rng(0).normal(size=(30, 3)), rtol=1e-6)
    scan = decoded["/scan"][0]
    assert len(scan.ranges) == 1081
    assert math.isinf(scan.ranges[0])


def test_rosbags_anyreader_reads_and_row_lines_round_trip(bag: tuple[Path, Recorder]) -> None:
    out, rec = bag
    typestore = humble_typestore()
    lines = []
    with AnyReader([out], default_typestore=typestore) as reader:
        topics = {c.topic: c.msgtype for c in reader.connections}
        counts = {c.topic: c.msgcount for c in reader.connections}
        assert topics == EXPECTED_TYPES
        assert counts == EXPECTED_COUNTS == rec.counts()
        conns = [c for c in reader.connections if c.topic == "/row_lines"]
        for conn, _t, raw in reader.messages(connections=conns):
            msg = reader.deserialize(raw, conn.msgtype)
            lines.append([row_line_of_marker(m) for m in msg.markers])
        tf_static = next(c for c in reader.connections if c.topic == "/tf_static")
        assert tf_static.ext.offered_qos_profiles[0].durability.name == "TRANSIENT_LOCAL"
    assert lines[0] == [RowLine(0.01, 1.1, 0.5, 6.0), RowLine(-0.02, -1.2, 0.4, 5.5)]
    assert lines[1][1] is None  # k = 5: the right wall was not found → DELETE marker
    assert lines[3][0] == RowLine(0.01, 1.1 + 0.001 * 15, 0.5, 6.0)


def test_existing_bag_is_never_overwritten(bag: tuple[Path, Recorder]) -> None:
    out, _ = bag
    with pytest.raises(RecorderError, match="exists already"):
        Recorder(Bus(), TfBuffer(), Clock(), out)


def test_aborted_bag_leaves_nothing(tmp_path: Path) -> None:
    out = tmp_path / "bag"
    bus, tf, clock = Bus(), TfBuffer(), Clock()
    rec = Recorder(bus, tf, clock, out)
    bus.publish("/cmd_vel", Twist(0.5))
    with pytest.raises(RuntimeError), rec:
        raise RuntimeError("mission crashed")
    assert not out.exists()
    assert not partial_path(out).exists()


def test_planar_covariance_goes_to_x_y_yaw_of_the_6x6() -> None:
    from vinenav.io.ros_types import covariance_3x3, covariance_6x6

    cov = np.arange(1.0, 10.0).reshape(3, 3)
    full = covariance_6x6(cov).reshape(6, 6)
    idx = [0, 1, 5]  # x, y, yaw in ROS' (x, y, z, roll, pitch, yaw)
    np.testing.assert_array_equal(full[np.ix_(idx, idx)], cov)
    assert np.count_nonzero(full) == 9
    np.testing.assert_array_equal(covariance_3x3(full.reshape(36)), cov)


@pytest.mark.parametrize("yaw", [0.0, 0.7, -2.5, math.pi - 1e-9])
def test_quaternion_round_trips_yaw(yaw: float) -> None:
    from vinenav.io.ros_types import RosConverter

    q = RosConverter().quaternion(yaw)
    assert math.hypot(q.z, q.w) == pytest.approx(1.0)
    assert yaw_of_quaternion(q.x, q.y, q.z, q.w) == pytest.approx(yaw, abs=1e-12)
