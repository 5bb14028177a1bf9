"""The rosbag2/MCAP recorder: what ``ros2 bag record -a`` did in the thesis (§4.2.2).

A :class:`Recorder` taps the bus (every published message) and the TF buffer
(every ``set_transform``) and writes a rosbag2 directory with MCAP storage and the
standard ROS 2 Humble message types, so Foxglove, PlotJuggler and ``ros2 bag``
open it. Conversions: :mod:`vinenav.io.ros_types`.

What is recorded:

=======================  ===================================  ==========================
topic                    ROS 2 type                           source
=======================  ===================================  ==========================
``/scan``                sensor_msgs/msg/LaserScan            bus
``/odom``                nav_msgs/msg/Odometry                bus
``/odometry/filtered``   nav_msgs/msg/Odometry                bus (also ``/odometry/global``)
``/imu/data``            sensor_msgs/msg/Imu                  bus
``/gps/fix``             sensor_msgs/msg/NavSatFix            bus
``/cmd_vel``             geometry_msgs/msg/Twist              bus
``/row_lines``           visualization_msgs/msg/MarkerArray   bus (``RowLines``)
``/row_walls``           sensor_msgs/msg/PointCloud2          bus (x, y, z float32)
``/plan``                nav_msgs/msg/Path                    bus
``/goals``               geometry_msgs/msg/PoseArray          bus
``/navigation_mode``     std_msgs/msg/String                  bus (and ``/bt/trace``)
``/end_of_mission``      std_msgs/msg/Bool                    bus
``/tf``                  tf2_msgs/msg/TFMessage               TF buffer (incl. ``local``)
``/tf_static``           tf2_msgs/msg/TFMessage               TF buffer, transient local
``/ground_truth/odom``   nav_msgs/msg/Odometry                :meth:`write_ground_truth`
``/vinenav/run_info``    std_msgs/msg/String (JSON)           :meth:`write_run_info`
=======================  ===================================  ==========================

Every bus topic whose message type has a ROS form is recorded under its own
name; a topic whose type has none is skipped and listed in
:attr:`Recorder.skipped_topics`. Ground truth never travels on the stack's bus:
the mission hands it to :meth:`write_ground_truth`.

Transforms already in the TF buffer when recording starts (static ones set at
startup) are written first. Log times are sim time (``Clock.now_ns``), header
stamps the messages' own sim stamps. The bag is written inside a hidden
``.<name>.partial`` sibling and moved to ``out_dir`` by :meth:`close`, so a bag
directory that exists is complete.
"""

from __future__ import annotations

import json
import shutil
from collections.abc import Mapping
from pathlib import Path
from types import TracebackType
from typing import Any, Final, Literal, Self

from rosbags.interfaces import (
    Connection,
    Qos,
    QosDurability,
    QosHistory,
    QosLiveliness,
    QosReliability,
    QosTime,
)
from rosbags.rosbag2 import StoragePlugin, Writer

from vinenav.core.bus import Bus
from vinenav.core.clock import Clock, seconds_to_ns
from vinenav.core.errors import VinenavError
from vinenav.core.geometry import Pose2D
from vinenav.core.messages import Header, Odometry, TransformStamped, Twist
from vinenav.core.tf import TfBuffer
from vinenav.io.ros_types import RosConverter

GROUND_TRUTH_TOPIC = "/ground_truth/odom"
RUN_INFO_TOPIC = "/vinenav/run_info"
TF_TOPIC = "/tf"
TF_STATIC_TOPIC = "/tf_static"

#: rosbag2 metadata version written (the oldest rosbags writes; Humble reads it).
BAG_VERSION: Final[Literal[8]] = 8


class RecorderError(VinenavError):
    """The bag cannot be written (its directory exists, or it was closed)."""


def _qos(durability: QosDurability) -> Qos:
    zero = QosTime(sec=0, nsec=0)
    return Qos(
        history=QosHistory.KEEP_LAST,
        depth=1 if durability is QosDurability.TRANSIENT_LOCAL else 10,
        reliability=QosReliability.RELIABLE,
        durability=durability,
        deadline=zero,
        lifespan=zero,
        liveliness=QosLiveliness.AUTOMATIC,
        liveliness_lease_duration=zero,
        avoid_ros_namespace_conventions=False,
    )


def partial_path(out_dir: Path) -> Path:
    """The hidden sibling a bag is written in until :meth:`Recorder.close` renames it.

    The bag itself is ``partial_path(out)/<out.name>`` so that its MCAP file already
    has its final name (rosbags names it after the bag directory).
    """
    return out_dir.with_name(f".{out_dir.name}.partial")


class Recorder:
    """Writes a rosbag2 (MCAP) directory from bus and TF traffic.

    Usage::

        with Recorder(bus, tf, clock, run_dir / "bag") as rec:
            executor.run_until(...)      # every publish and set_transform is recorded
            rec.write_ground_truth(t_s, sim.ground_truth, sim.true_twist)
    """

    def __init__(self, bus: Bus, tf: TfBuffer, clock: Clock, out_dir: Path | str) -> None:
        self.out_dir = Path(out_dir)
        if self.out_dir.exists():
            raise RecorderError(f"bag directory {self.out_dir} exists already")
        self._partial = partial_path(self.out_dir)
        if self._partial.exists():
            shutil.rmtree(self._partial)  # left by an interrupted run: never complete
        self._partial.mkdir(parents=True)
        self._clock = clock
        self._convert = RosConverter()
        self._writer = Writer(
            self._partial / self.out_dir.name,
            version=BAG_VERSION,
            storage_plugin=StoragePlugin.MCAP,
        )
        self._writer.open()
        self._connections: dict[str, Connection] = {}
        self._types: dict[str, str] = {}
        self._counts: dict[str, int] = {}
        self.skipped_topics: dict[str, str] = {}
        """Bus topics not recorded (no ROS form), with their vinenav type name."""
        self._closed = False
        for transform in tf.transforms():  # set before recording began (static ones)
            self._on_tf(transform, tf.is_static(transform.child_frame_id))
        bus.tap(self._on_bus)
        tf.listen(self._on_tf)

    # ------------------------------------------------------------------ inputs

    def write_ground_truth(self, t_s: float, pose: Pose2D, twist: Twist) -> None:
        """Record the true pose in ``map`` and body twist on ``/ground_truth/odom``."""
        msg = Odometry(Header(t_s, "map"), "base_link", pose, twist)
        self._write(GROUND_TRUTH_TOPIC, msg, seconds_to_ns(t_s))

    def write_run_info(self, t_s: float, info: Mapping[str, Any]) -> None:
        """Record run metadata (algorithm, scenario, seed, events ...) as JSON."""
        text = json.dumps(info, sort_keys=True, allow_nan=False)
        self._write_ros(RUN_INFO_TOPIC, "std_msgs/msg/String", self._convert.string(text), t_s)

    def counts(self) -> dict[str, int]:
        """Messages written so far, per topic."""
        return dict(self._counts)

    def topic_types(self) -> dict[str, str]:
        """ROS type of every recorded topic."""
        return dict(self._types)

    # ------------------------------------------------------------------ lifecycle

    def close(self) -> Path:
        """Finalise the bag (index, metadata.yaml) and move it to ``out_dir``."""
        if not self._closed:
            self._closed = True
            self._writer.close()
            (self._partial / self.out_dir.name).rename(self.out_dir)
            self._partial.rmdir()
        return self.out_dir

    def abort(self) -> None:
        """Stop recording and delete the unfinished bag."""
        if not self._closed:
            self._closed = True
            self._writer.abort()
            shutil.rmtree(self._partial, ignore_errors=True)

    def __enter__(self) -> Self:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        if exc_type is None:
            self.close()
        else:
            self.abort()

    # ------------------------------------------------------------------ internals

    def _on_bus(self, topic: str, msg: object) -> None:
        if self._closed or topic in self.skipped_topics:
            return
        self._write(topic, msg, self._clock.now_ns)

    def _on_tf(self, transform: TransformStamped, is_static: bool) -> None:
        if self._closed:
            return
        topic = TF_STATIC_TOPIC if is_static else TF_TOPIC
        ros = self._convert.tf_message((transform,))
        self._write_ros_ns(topic, "tf2_msgs/msg/TFMessage", ros, self._clock.now_ns)

    def _write(self, topic: str, msg: object, log_time_ns: int) -> None:
        converted = self._convert.to_ros(msg)
        if converted is None:
            self.skipped_topics[topic] = type(msg).__name__
            return
        ros_type, ros_msg = converted
        self._write_ros_ns(topic, ros_type, ros_msg, log_time_ns)

    def _write_ros(self, topic: str, ros_type: str, ros_msg: Any, t_s: float) -> None:
        self._write_ros_ns(topic, ros_type, ros_msg, seconds_to_ns(t_s))

    def _write_ros_ns(self, topic: str, ros_type: str, ros_msg: Any, log_time_ns: int) -> None:
        if self._closed:
            raise RecorderError(f"bag {self.out_dir} is closed")
        conn = self._connections.get(topic)
        if conn is None:
            durability = (
                QosDurability.TRANSIENT_LOCAL
                if topic == TF_STATIC_TOPIC
                else QosDurability.VOLATILE
            )
            conn = self._writer.add_connection(
                topic,
                ros_type,
                typestore=self._convert.typestore,
                offered_qos_profiles=[_qos(durability)],
            )
            self._connections[topic] = conn
            self._types[topic] = ros_type
        data = self._convert.typestore.serialize_cdr(ros_msg, ros_type)
        self._writer.write(conn, log_time_ns, data)
        self._counts[topic] = self._counts.get(topic, 0) + 1
