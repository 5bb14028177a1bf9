"""Helpers of the bridge tests: unique DDS domains, a discovery reader, an in-process rig."""

from __future__ import annotations

import itertools
import os
import time
from pathlib import Path
from typing import Any

import yaml
from cyclonedds.builtin import (
    BuiltinDataReader,
    BuiltinTopicDcpsParticipant,
    BuiltinTopicDcpsPublication,
    BuiltinTopicDcpsSubscription,
)
from cyclonedds.domain import DomainParticipant

from vinenav.bridge.config import DriveSpec, RobotSpec
from vinenav.bridge.cyclone import select_config
from vinenav.bridge.drive import DriveSession, Log
from vinenav.bridge.robot import RobotSession
from vinenav.bridge.transport import DdsTransport

#: Humble's names and DDS type names of the wire, written out from the .msg packages
#: (sensor_msgs, nav_msgs, geometry_msgs, tf2_msgs, std_msgs, visualization_msgs,
#: rosgraph_msgs) and rmw_cyclonedds' mangling (``rt`` prefix, ``pkg::msg::dds_::T_``).
HUMBLE_WIRE: dict[str, tuple[str, str]] = {
    "/scan": ("rt/scan", "sensor_msgs::msg::dds_::LaserScan_"),
    "/odom": ("rt/odom", "nav_msgs::msg::dds_::Odometry_"),
    "/imu/data": ("rt/imu/data", "sensor_msgs::msg::dds_::Imu_"),
    "/gps/fix": ("rt/gps/fix", "sensor_msgs::msg::dds_::NavSatFix_"),
    "/tf": ("rt/tf", "tf2_msgs::msg::dds_::TFMessage_"),
    "/tf_static": ("rt/tf_static", "tf2_msgs::msg::dds_::TFMessage_"),
    "/clock": ("rt/clock", "rosgraph_msgs::msg::dds_::Clock_"),
    "/cmd_vel": ("rt/cmd_vel", "geometry_msgs::msg::dds_::Twist_"),
    "/plan": ("rt/plan", "nav_msgs::msg::dds_::Path_"),
    "/goals": ("rt/goals", "geometry_msgs::msg::dds_::PoseArray_"),
    "/row_lines": ("rt/row_lines", "visualization_msgs::msg::dds_::MarkerArray_"),
    "/row_lines_raw": ("rt/row_lines_raw", "visualization_msgs::msg::dds_::MarkerArray_"),
    "/row_walls": ("rt/row_walls", "sensor_msgs::msg::dds_::PointCloud2_"),
    "/navigation_mode": ("rt/navigation_mode", "std_msgs::msg::dds_::String_"),
    "/bt/trace": ("rt/bt/trace", "std_msgs::msg::dds_::String_"),
    "/end_of_mission": ("rt/end_of_mission", "std_msgs::msg::dds_::Bool_"),
    "/odometry/filtered": ("rt/odometry/filtered", "nav_msgs::msg::dds_::Odometry_"),
    "/odometry/global": ("rt/odometry/global", "nav_msgs::msg::dds_::Odometry_"),
}


#: DDS domains the bridge tests may use (Cyclone's port mapping allows 0..232).
DOMAINS = range(1, 231)
_taken = itertools.count()


def unique_domain_id() -> int:
    """A domain no other bridge test of this run uses, even on another pytest-xdist worker.

    Each worker owns a slice of :data:`DOMAINS` and hands its domains out in turn, so
    two tests never share one. On a shared domain a drive hears the other test's robot
    as well: two ``/gps/fix`` streams metres apart read as a run towards the geofence.
    """
    workers = max(1, int(os.environ.get("PYTEST_XDIST_WORKER_COUNT", "1")))
    worker = int(os.environ.get("PYTEST_XDIST_WORKER", "gw0").removeprefix("gw") or 0)
    span = len(DOMAINS) // workers
    n = next(_taken)
    if n >= span:
        raise RuntimeError(f"the bridge tests need more than {span} DDS domains per worker")
    return DOMAINS[(worker % workers) * span + n]


def discovered(
    participant: DomainParticipant,
    want: set[str],
    *,
    timeout_s: float = 20.0,
    kind: str = "publication",
) -> dict[str, Any]:
    """DcpsEndpoint per DDS topic name, polled until every name of ``want`` was seen."""
    topic = BuiltinTopicDcpsPublication if kind == "publication" else BuiltinTopicDcpsSubscription
    reader = BuiltinDataReader(participant, topic)
    found: dict[str, Any] = {}
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline and not want <= set(found):
        for ep in reader.take(N=256):
            name = getattr(ep, "topic_name", None)
            if name is not None:
                found.setdefault(name, ep)
        time.sleep(0.05)
    return found


def participants(participant: DomainParticipant) -> list[Any]:
    """The participants discovered so far (DcpsParticipant samples)."""
    reader = BuiltinDataReader(participant, BuiltinTopicDcpsParticipant)
    return list(reader.take(N=256))


def hand_stepped_rig(tmp_path: Path, log: Log = str) -> tuple[RobotSession, DriveSession, int]:
    """A robot in a world of one 12 m row, to be stepped by hand (its sim and
    ``/clock``), and a lidar drive on ``/clock`` (``use_sim_time``), both on a fresh
    loopback domain (returned too): not yet attached nor started."""
    world = tmp_path / "world.yaml"
    world.write_text(yaml.safe_dump({"name": "w", "vineyard": {"rows": 1, "row_length_m": 12.0}}))
    domain = unique_domain_id()
    config = select_config(None, {})
    robot = RobotSession(
        RobotSpec(world_file=str(world)), DdsTransport(domain_id=domain, config=config), log=str
    )
    drive = DriveSession(
        DriveSpec(algorithm="lidar", rows=1, use_sim_time=True),
        DdsTransport(domain_id=domain, config=config),
        log=log,
    )
    return robot, drive, domain
