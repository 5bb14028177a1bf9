"""A bag recorded from a real simulator run: every published message is in it, typed."""

from __future__ import annotations

from pathlib import Path

from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

from vinenav.core.bus import Bus
from vinenav.core.clock import Clock
from vinenav.core.executor import Executor
from vinenav.core.messages import Twist
from vinenav.core.tf import TfBuffer
from vinenav.io.recorder import Recorder
from vinenav.sim import Simulator
from vinenav.world import load_world

SIM_TYPES = {
    "/scan": "sensor_msgs/msg/LaserScan",
    "/odom": "nav_msgs/msg/Odometry",
    "/imu/data": "sensor_msgs/msg/Imu",
    "/gps/fix": "sensor_msgs/msg/NavSatFix",
    "/cmd_vel": "geometry_msgs/msg/Twist",
    "/tf": "tf2_msgs/msg/TFMessage",
    "/tf_static": "tf2_msgs/msg/TFMessage",
}


def test_sim_run_recorded_message_for_message(tmp_path: Path) -> None:
    world = load_world(None)
    bus, tf, clock = Bus(), TfBuffer(), Clock()
    executor = Executor(clock)
    sim = Simulator(world, bus, tf, clock, seed=1, tf_mode="ground_truth")
    rec = Recorder(bus, tf, clock, tmp_path / "bag")
    sim.attach(executor)
    executor.add_task(
        "drive", 20.0, lambda _t: bus.publish("/cmd_vel", Twist(0.5, 0.0)), priority=40
    )
    executor.run_until(2.0)
    bag = rec.close()
    counts: dict[str, int] = {}
    types: dict[str, str] = {}
    last_odom_x = None
    with (bag / "bag.mcap").open("rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for schema, channel, message, msg in reader.iter_decoded_messages():
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
            types[channel.topic] = schema.name
            assert message.log_time <= 2_000_000_000
            if channel.topic == "/odom":
                last_odom_x = msg.pose.pose.position.x
    assert types == SIM_TYPES
    for topic in SIM_TYPES:
        if topic.startswith("/tf"):
            continue
        assert counts[topic] == bus.count(topic), topic
    assert counts["/odom"] >= 100  # 50 Hz for 2 s
    assert counts["/scan"] >= 20
    assert last_odom_x is not None
    assert 0.5 < last_odom_x < 1.1  # drove forward at up to 0.5 m/s for 2 s
    assert rec.skipped_topics == {}
