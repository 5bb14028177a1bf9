"""The wire: ROS 2 topic names, DDS names and types, and QoS as rmw_cyclonedds sets them.

A ROS 2 topic ``/scan`` is the DDS topic ``rt/scan`` (rmw_cyclonedds
``make_fqtopic``: the ``rt`` prefix for topics), its type
``sensor_msgs::msg::dds_::LaserScan_``. QoS follows the profiles of rmw/rclcpp
Humble and rmw_cyclonedds' ``create_readwrite_qos``:

==============  ===========  =========  ================  =======================
profile         reliability  history    durability        used by
==============  ===========  =========  ================  =======================
``SENSOR_DATA`` best effort  last 5     volatile          scan, IMU, GNSS fix
``DEFAULT``     reliable     last 10    volatile          cmd_vel, odom, the rest
``TF``          reliable     last 100   volatile          ``/tf`` (tf2 broadcaster)
``TF_STATIC``   reliable     last 1     transient local   ``/tf_static``
``CLOCK``       best effort  last 1     volatile          ``/clock`` (ClockQoS)
==============  ===========  =========  ================  =======================

Reliable means ``max_blocking_time`` infinite, liveliness automatic with an
infinite lease, and writers do not auto-dispose (rmw_cyclonedds). The bridge
*reads* sensors best effort, which matches both best-effort and reliable writers
(a Jackal's odometry is reliable, most LiDAR drivers best effort).
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum

from cyclonedds.qos import Policy, Qos
from cyclonedds.util import duration

from vinenav.core.errors import VinenavError

#: rmw_cyclonedds' prefix of ROS topics in DDS topic names.
ROS_TOPIC_PREFIX = "rt"


class TopicNameError(VinenavError):
    """A ROS name or namespace that ROS 2 would refuse."""


class QosProfile(StrEnum):
    """The QoS profiles of the wire (table in the module docstring)."""

    SENSOR_DATA = "sensor_data"
    """rmw_qos_profile_sensor_data: best effort, keep last 5."""
    DEFAULT = "default"
    """rmw_qos_profile_default: reliable, keep last 10."""
    TF = "tf"
    """tf2_ros DynamicBroadcasterQoS: reliable, keep last 100."""
    TF_STATIC = "tf_static"
    """tf2_ros StaticBroadcasterQoS: reliable, transient local, keep last 1."""
    CLOCK = "clock"
    """rclcpp ClockQoS: best effort, keep last 1."""


@dataclass(frozen=True, slots=True)
class WireTopic:
    """One ROS 2 topic the bridge writes or reads."""

    name: str
    """ROS name before namespacing and remapping, e.g. ``/scan``."""
    ros_type: str
    """``pkg/msg/Name``."""
    writer_qos: QosProfile
    reader_qos: QosProfile


def _t(name: str, ros_type: str, qos: QosProfile, reader: QosProfile | None = None) -> WireTopic:
    return WireTopic(name, ros_type, qos, reader or qos)


_SD, _DEF = QosProfile.SENSOR_DATA, QosProfile.DEFAULT

#: Every topic of the wire, by ROS name.
TOPICS: dict[str, WireTopic] = {
    t.name: t
    for t in (
        # robot → stack
        _t("/scan", "sensor_msgs/msg/LaserScan", _SD),
        _t("/odom", "nav_msgs/msg/Odometry", _DEF, _SD),
        _t("/imu/data", "sensor_msgs/msg/Imu", _SD),
        _t("/gps/fix", "sensor_msgs/msg/NavSatFix", _SD),
        _t("/tf", "tf2_msgs/msg/TFMessage", QosProfile.TF),
        _t("/tf_static", "tf2_msgs/msg/TFMessage", QosProfile.TF_STATIC),
        _t("/clock", "rosgraph_msgs/msg/Clock", QosProfile.CLOCK),
        # stack → robot
        _t("/cmd_vel", "geometry_msgs/msg/Twist", _DEF),
        _t("/plan", "nav_msgs/msg/Path", _DEF),
        _t("/goals", "geometry_msgs/msg/PoseArray", _DEF),
        _t("/row_lines", "visualization_msgs/msg/MarkerArray", _DEF),
        _t("/row_lines_raw", "visualization_msgs/msg/MarkerArray", _DEF),
        _t("/row_walls", "sensor_msgs/msg/PointCloud2", _DEF),
        _t("/navigation_mode", "std_msgs/msg/String", _DEF),
        _t("/bt/trace", "std_msgs/msg/String", _DEF),
        _t("/end_of_mission", "std_msgs/msg/Bool", _DEF),
        _t("/odometry/filtered", "nav_msgs/msg/Odometry", _DEF),
        _t("/odometry/global", "nav_msgs/msg/Odometry", _DEF),
    )
}


def dds_type_name(ros_type: str) -> str:
    """``sensor_msgs/msg/LaserScan`` → ``sensor_msgs::msg::dds_::LaserScan_``."""
    package, kind, name = ros_type.split("/")
    return f"{package}::{kind}::dds_::{name}_"


def _check_name(name: str, what: str) -> None:
    body = name.strip("/")
    parts = body.split("/") if body else []
    for part in parts:
        if (
            not part
            or not (part[0].isalpha() or part[0] == "_")
            or not all(c.isalnum() or c == "_" for c in part)
        ):
            raise TopicNameError(
                f"{what} {name!r}: ROS names are /-separated [A-Za-z_][A-Za-z0-9_]*"
            )


def resolve_name(name: str, namespace: str = "", remap: dict[str, str] | None = None) -> str:
    """The ROS name that ``name`` (one of :data:`TOPICS`) has on the wire.

    ``remap`` maps our names to the robot's (``/scan`` → ``/front/scan``, the
    ``from:=to`` rules of ``--remap``): an absolute target is used as it is, a
    relative one goes under ``namespace``. A name not remapped goes under
    ``namespace`` (``/scan`` → ``/j100_0000/scan``), as every topic of a namespaced
    robot does.
    """
    target = (remap or {}).get(name)
    ns = namespace.strip("/")
    if namespace:
        _check_name(namespace, "namespace")
    if target is not None:
        _check_name(target, "remapped topic")
        if target.startswith("/"):
            return target
        name = target
    rel = name.strip("/")
    return f"/{ns}/{rel}" if ns else f"/{rel}"


def dds_topic_name(ros_name: str) -> str:
    """``/scan`` → ``rt/scan`` (rmw_cyclonedds ``make_fqtopic``)."""
    return ROS_TOPIC_PREFIX + ros_name


def qos(profile: QosProfile, *, reader: bool = False) -> Qos:
    """The Cyclone QoS of ``profile`` as rmw_cyclonedds builds it."""
    policies: list[object] = [
        Policy.WriterDataLifecycle(autodispose=False),
        Policy.Liveliness.Automatic(lease_duration=duration(infinite=True)),
    ]
    depth = {
        QosProfile.SENSOR_DATA: 5,
        QosProfile.DEFAULT: 10,
        QosProfile.TF: 100,
        QosProfile.TF_STATIC: 100 if reader else 1,
        QosProfile.CLOCK: 1,
    }[profile]
    history = Policy.History.KeepLast(depth)
    policies.append(history)
    if profile in (QosProfile.SENSOR_DATA, QosProfile.CLOCK):
        policies.append(Policy.Reliability.BestEffort)
    else:
        policies.append(Policy.Reliability.Reliable(max_blocking_time=duration(infinite=True)))
    if profile is QosProfile.TF_STATIC:
        policies.append(Policy.Durability.TransientLocal)
        policies.append(
            Policy.DurabilityService(
                cleanup_delay=0,
                history=history,
                max_samples=-1,
                max_instances=-1,
                max_samples_per_instance=-1,
            )
        )
    else:
        policies.append(Policy.Durability.Volatile)
    if reader:
        policies.append(Policy.IgnoreLocal.Participant)
    return Qos(*policies)


def parse_remap(rules: list[str]) -> dict[str, str]:
    """``["/scan:=/front/scan", ...]`` (ROS' ``from:=to``) → ``{"/scan": "/front/scan"}``."""
    out: dict[str, str] = {}
    for rule in rules:
        src, sep, dst = rule.partition(":=")
        if not sep or not src or not dst:
            raise TopicNameError(f"--remap {rule!r}: expected FROM:=TO, e.g. /scan:=/front/scan")
        if src in out:
            raise TopicNameError(f"--remap {src}: given twice")
        out[src] = dst
    return out
