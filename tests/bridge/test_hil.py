"""Hardware in the loop: ``vinenav robot`` and ``vinenav drive`` as two processes over DDS.

One rig (a module fixture), on the loopback interface and a domain of its own, on
wall time (``--time-scale 1``, as on a robot):

1. ``vinenav robot`` simulates the Jackal in a world of 2 rows of 5 m; ``vinenav
   drive --algorithm gnss`` drives row 1, its end-of-row turn and row 2 (the baseline
   ends a mission at the last row's exit, so the turn needs a second row) and exits 0.
   Meanwhile the test's own participant reads the DDS discovery data.
   The robot gets SIGINT and writes ``metrics.json`` (ground truth and the mode the
   stack announced, through the thesis' metrics).
2. A second robot at the start; ``vinenav drive --algorithm lidar`` is killed with
   SIGKILL once the robot moves: only the robot's command timeout can stop it (it
   brakes to rest; the test notes the system time of the kill, the robot's stamps
   are its system time at start + sim time).
3. Again, stopped with SIGTERM: the drive sends a zero command as it exits. The
   robot's ``robot.json`` logs each time it came to rest after moving.
The oracle of the metrics is the in-process ``vinenav run`` of the same world and
seed (``run_mission``); wall time makes the two differ, within the tolerances below
(docs/decisions.md, "The stack on the wire").
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pytest
import yaml
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic

from tests.bridge.wire import HUMBLE_WIRE, discovered, unique_domain_id
from vinenav.bridge import idl
from vinenav.bridge.cyclone import select_config
from vinenav.bridge.topics import QosProfile, qos
from vinenav.bridge.transport import GRAPH_TOPIC, DdsTransport, take_samples
from vinenav.evaluation.metrics import compute_metrics
from vinenav.mission.runner import run_mission
from vinenav.mission.spec import MissionSpec

WORLD = {"name": "hil", "vineyard": {"rows": 2, "row_length_m": 5.0}}
#: Wall-time budget of each process (they always end: SIGKILL after this).
PROCESS_TIMEOUT_S = 240.0
MOVING_MPS = 0.2
#: The two processes' ROS node names, and how long the graph may take to name them.
NODES = {"/vinenav_drive", "/vinenav_robot"}
GRAPH_TIMEOUT_S = 30.0


@dataclass
class Rig:
    """What the rig's run left: outputs of each phase and the robot's files."""

    out: Path
    kill_out: Path
    world_file: Path
    mission_code: int | None = None
    mission_stdout: str = ""
    sigterm_code: int | None = None
    sigterm_stdout: str = ""
    killed_moving: bool = False
    moving_stamp_ns: int | None = None
    """Stamp of the /odom that showed the robot moving before the kill."""
    kill_ns: int | None = None
    """System time of the SIGKILL."""
    terminated_moving: bool = False
    publications: dict[str, Any] = field(default_factory=dict)
    nodes: set[str] = field(default_factory=set)
    robot_stdout: str = ""

    def metrics(self) -> dict[str, Any]:
        return dict(json.loads((self.out / "metrics.json").read_text()))

    def robot(self) -> dict[str, Any]:
        return dict(json.loads((self.kill_out / "robot.json").read_text()))


def _env() -> dict[str, str]:
    env = dict(os.environ)
    env.pop("CYCLONEDDS_URI", None)  # the packaged loopback configuration
    env["PYTHONUNBUFFERED"] = "1"
    return env


def _vinenav(*args: str) -> subprocess.Popen[str]:
    return subprocess.Popen(
        [sys.executable, "-m", "vinenav.cli.main", *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        env=_env(),
    )


def _wait_moving(reader: Any, proc: subprocess.Popen[str]) -> int | None:
    """Watch the robot's /odom until it drives (or the drive process ended): the stamp
    (ns) of the /odom that showed it moving, None if it never did."""
    take_samples(reader, idl.Odometry)  # what came before this drive
    deadline = time.monotonic() + PROCESS_TIMEOUT_S
    while time.monotonic() < deadline and proc.poll() is None:
        for odom in take_samples(reader, idl.Odometry):
            if abs(odom.twist.twist.linear.x) > MOVING_MPS:
                stamp = odom.header.stamp
                return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)
        time.sleep(0.02)
    return None


def _finish(proc: subprocess.Popen[str]) -> tuple[int | None, str]:
    try:
        out, _ = proc.communicate(timeout=PROCESS_TIMEOUT_S)
    except subprocess.TimeoutExpired:
        proc.kill()
        out, _ = proc.communicate()
    return proc.returncode, out


@pytest.fixture(scope="module")
def rig(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Rig]:
    root = tmp_path_factory.mktemp("hil")
    world_file = root / "world.yaml"
    world_file.write_text(yaml.safe_dump(WORLD))
    waypoints = root / "waypoints.yaml"
    wp = subprocess.run(
        [sys.executable, "-m", "vinenav.cli.main", "world", "waypoints", str(world_file)],
        capture_output=True,
        text=True,
        check=True,
    )
    waypoints.write_text(wp.stdout)
    rig = Rig(out=root / "robot", kill_out=root / "robot-kill", world_file=world_file)
    domain = unique_domain_id()
    observer = DdsTransport(domain_id=domain, config=select_config(None, {}))
    graph_topic = Topic(observer.participant, GRAPH_TOPIC, idl.ParticipantEntitiesInfo)
    graph = DataReader(
        observer.participant, graph_topic, qos=qos(QosProfile.TF_STATIC, reader=True)
    )
    procs: list[subprocess.Popen[str]] = []
    try:
        dds = ("--domain-id", str(domain))
        world = ("--world", str(world_file), "--rows", "2")
        robot = _vinenav("robot", *world, "--out", str(rig.out), *dds)
        procs.append(robot)
        gnss = ("--algorithm", "gnss", "--waypoints", str(waypoints), "--rows", "2")
        drive = _vinenav("drive", *gnss, *dds)
        procs.append(drive)
        want = {n for n, _ in HUMBLE_WIRE.values()}
        rig.publications = discovered(observer.participant, want, timeout_s=PROCESS_TIMEOUT_S)
        # The graph's samples may come after the endpoints were discovered: read on.
        deadline = time.monotonic() + GRAPH_TIMEOUT_S
        while not rig.nodes >= NODES and time.monotonic() < deadline:
            for info in take_samples(graph, idl.ParticipantEntitiesInfo):
                entities = info.node_entities_info_seq
                rig.nodes.update(n.node_namespace + n.node_name for n in entities)
            time.sleep(0.05)
        rig.mission_code, rig.mission_stdout = _finish(drive)
        robot.send_signal(signal.SIGINT)
        _, rig.robot_stdout = _finish(robot)
        # A second robot at the start, for the two ways a drive can die mid-row.
        odom = observer.reader("/odom")
        robot = _vinenav("robot", *world, "--out", str(rig.kill_out), *dds)
        procs.append(robot)
        lidar = ("drive", "--algorithm", "lidar", "--rows", "1", *dds)
        killed = _vinenav(*lidar)
        procs.append(killed)
        rig.moving_stamp_ns = _wait_moving(odom, killed)
        rig.killed_moving = rig.moving_stamp_ns is not None
        rig.kill_ns = time.time_ns()
        killed.kill()
        _finish(killed)
        time.sleep(1.5)  # the robot's command timeout acts alone
        terminated = _vinenav(*lidar)
        procs.append(terminated)
        rig.terminated_moving = _wait_moving(odom, terminated) is not None
        terminated.send_signal(signal.SIGTERM)
        rig.sigterm_code, rig.sigterm_stdout = _finish(terminated)
        time.sleep(1.0)
        robot.send_signal(signal.SIGINT)
        _finish(robot)
        yield rig
    finally:
        for p in procs:
            if p.poll() is None:
                p.kill()
                p.communicate()


@pytest.fixture(scope="module")
def in_process(rig: Rig) -> dict[str, Any]:
    spec = MissionSpec(algorithm="gnss", world_file=str(rig.world_file), rows=2)
    result = run_mission(spec)
    return compute_metrics(result.record, result.world)


def test_hil_mission_completes_the_row_and_its_turn_without_collision(rig: Rig) -> None:
    assert rig.mission_code == 0, rig.mission_stdout
    assert "mission_complete" in rig.mission_stdout
    m = rig.metrics()
    assert m["success"], (m["failure_reason"], rig.robot_stdout)
    assert m["collisions"] == 0
    assert m["rows_completed"] == 2
    # The turn: the robot left row 1 and announced end-row, then entered the next row.
    assert "endrow (row ends 1)" in rig.mission_stdout
    assert "inrow (row ends 1)" in rig.mission_stdout


def test_hil_metrics_agree_with_the_in_process_run(rig: Rig, in_process: dict[str, Any]) -> None:
    hil = rig.metrics()
    ref = in_process
    assert ref["success"]
    # Same path within 10 %, mission time within ×[0.8, 2] (wall time: a loaded machine
    # runs the loop late, and the watchdog may hold the robot while a sensor is late).
    assert hil["path_length_m"] == pytest.approx(ref["path_length_m"], rel=0.10)
    assert 0.8 * ref["mission_time_s"] <= hil["mission_time_s"] <= 2.0 * ref["mission_time_s"]
    dev, ref_dev = hil["center_deviation_m"], ref["center_deviation_m"]
    assert dev["mean"] <= ref_dev["mean"] + 0.05
    assert dev["max"] <= ref_dev["max"] + 0.15
    err = hil["endrow"]["distance_error_m"]["mean"]
    assert err == pytest.approx(ref["endrow"]["distance_error_m"]["mean"], abs=0.3)


def test_hil_wire_names_and_types_are_humble_s(rig: Rig) -> None:
    found = rig.publications
    for name, (dds_name, dds_type) in HUMBLE_WIRE.items():
        assert dds_name in found, name
        assert found[dds_name].type_name == dds_type, name
    # And the ROS graph (ros_discovery_info) names both processes as nodes.
    assert rig.nodes >= NODES


def test_killed_drive_leaves_the_robot_at_rest_within_half_a_second(rig: Rig) -> None:
    assert rig.killed_moving
    assert rig.moving_stamp_ns is not None
    assert rig.kill_ns is not None
    robot = rig.robot()
    origin_ns = robot["stamp_origin_ns"]
    # The first rest after the /odom that showed the robot moving (stamps: origin + t).
    stops = [s for s in robot["stops"] if origin_ns + s["t_s"] * 1e9 > rig.moving_stamp_ns]
    assert stops, robot["stops"]
    stop = stops[0]
    assert stop["by"] == "command timeout"
    # The robot's watchdog (4 periods of the 20 Hz controller) fires 0.2 s after the
    # last command and brakes at 2.5 m/s²: at 0.5 m/s at rest 0.4 s after that command.
    assert stop["command_zeroed_after_s"] <= 0.25
    assert stop["after_last_motion_command_s"] <= 0.5
    # At rest (< 1 cm/s, < 0.01 rad/s) within 0.5 s of the SIGKILL, on the system clock.
    rest_after_kill_s = (origin_ns + stop["t_s"] * 1e9 - rig.kill_ns) / 1e9
    assert rest_after_kill_s <= 0.5, stop


def test_sigterm_drive_sends_zero_and_the_robot_stops_within_half_a_second(rig: Rig) -> None:
    assert rig.terminated_moving
    assert rig.sigterm_code == 130, rig.sigterm_stdout
    assert "final zero acknowledged" in rig.sigterm_stdout
    robot = rig.robot()
    assert robot["last_command"] == {"linear_x_mps": 0.0, "angular_z_radps": 0.0}
    last = robot["stops"][-1]
    assert last["by"] == "zero command"
    assert last["after_last_motion_command_s"] <= 0.5
