"""The DDS bridge (issue 16): message encode/decode cost, and the drive's loop on wall time.

The second part runs ``vinenav robot`` and ``vinenav drive --algorithm gnss`` as two
processes on the loopback interface (2 rows of 5 m, about 30 s of wall time) and
prints the drive's own timing lines: achieved rate, period jitter and lateness of
the 20 Hz controller and the 10 Hz main tree. The third kills ``vinenav drive
--algorithm lidar`` with SIGKILL, ``KILLS`` times, each once the robot drives, and
prints the time from each kill to the robot at rest (its ``robot.json`` stop events,
on the system clock: the robot's stamps are its system time at start + sim time).
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from cyclonedds.idl import IdlStruct
from cyclonedds.sub import DataReader

from benchmarks.timing import median_s, report
from vinenav.bridge import idl
from vinenav.bridge.codec import IDL_TYPES, Codec
from vinenav.bridge.cyclone import select_config
from vinenav.bridge.transport import DdsTransport, take_samples
from vinenav.core.geometry import Pose2D
from vinenav.core.messages import Header, Imu, LaserScan, Odometry, Twist

DOMAIN_ID = 211
WORLD = {"name": "bench", "vineyard": {"rows": 2, "row_length_m": 5.0}}
KILLS = 3
KILL_WORLD = {"name": "bench-kill", "vineyard": {"rows": 1, "row_length_m": 40.0}}


def _codec() -> None:
    codec = Codec()
    h = Header(1.0, "laser")
    messages: dict[str, object] = {
        "LaserScan (1081 beams)": LaserScan(
            h, -2.35, 2.35, 0.00436, 0.0, 0.1, 0.02, 30.0, np.linspace(1.0, 5.0, 1081)
        ),
        "Odometry": Odometry(Header(1.0, "odom"), "base_link", Pose2D(1, 2, 0.3), Twist(0.5, 0.1)),
        "Imu": Imu(h, 0.3, 0.01),
        "Twist": Twist(0.5, 0.1),
    }
    for name, msg in messages.items():
        encoded = codec.encode(msg)
        assert encoded is not None
        cls = IDL_TYPES[encoded[0]]
        raw = encoded[1].serialize()

        def enc(m: object = msg) -> None:
            e = codec.encode(m)
            assert e is not None
            e[1].serialize()

        def dec(r: bytes = raw, c: type[IdlStruct] = cls) -> None:
            codec.decode(c.deserialize(r))

        report(f"bridge: encode+serialise {name}", median_s(enc) * 1e6, "us", "< 1000")
        report(f"bridge: deserialise+decode {name}", median_s(dec) * 1e6, "us", "< 1000")


def _vinenav(*args: str) -> subprocess.Popen[str]:
    env = {k: v for k, v in os.environ.items() if k != "CYCLONEDDS_URI"}
    return subprocess.Popen(
        [sys.executable, "-m", "vinenav.cli.main", *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        env=env,
    )


def _hil() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        world = Path(tmp) / "world.yaml"
        world.write_text(yaml.safe_dump(WORLD))
        wp = Path(tmp) / "waypoints.yaml"
        cmd = [sys.executable, "-m", "vinenav.cli.main", "world", "waypoints", str(world)]
        wp.write_text(subprocess.run(cmd, capture_output=True, text=True, check=True).stdout)
        dds = ("--domain-id", str(DOMAIN_ID))
        robot = _vinenav("robot", "--world", str(world), *dds)
        drive = _vinenav("drive", "--algorithm", "gnss", "--waypoints", str(wp), *dds)
        try:
            out, _ = drive.communicate(timeout=300)
        finally:
            drive.kill()
            robot.send_signal(signal.SIGINT)
            try:
                robot.communicate(timeout=30)
            except subprocess.TimeoutExpired:
                robot.kill()
                robot.communicate()
        for line in out.splitlines():
            if line.startswith(("drive: mission", "drive: stopped", "  timing:")):
                print(f"bridge HIL (gnss, 2 rows of 5 m, wall time): {line.strip()}")


def _moving_stamp_ns(reader: DataReader[Any], proc: subprocess.Popen[str]) -> int | None:
    take_samples(reader, idl.Odometry)
    deadline = time.monotonic() + 120.0
    while time.monotonic() < deadline and proc.poll() is None:
        for odom in take_samples(reader, idl.Odometry):
            if abs(odom.twist.twist.linear.x) > 0.3:
                return int(odom.header.stamp.sec) * 1_000_000_000 + int(odom.header.stamp.nanosec)
        time.sleep(0.02)
    return None


def _kill_to_rest() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        world = Path(tmp) / "world.yaml"
        world.write_text(yaml.safe_dump(KILL_WORLD))
        dds = ("--domain-id", str(DOMAIN_ID + 1))
        observer = DdsTransport(domain_id=DOMAIN_ID + 1, config=select_config(None, {}))
        odom = observer.reader("/odom")
        robot = _vinenav("robot", "--world", str(world), "--out", tmp, *dds)
        kills: list[tuple[int, int]] = []
        try:
            for _ in range(KILLS):
                drive = _vinenav("drive", "--algorithm", "lidar", "--rows", "1", *dds)
                moving = _moving_stamp_ns(odom, drive)
                kill_ns = time.time_ns()
                drive.kill()
                drive.communicate()
                if moving is not None:
                    kills.append((moving, kill_ns))
                time.sleep(1.0)
        finally:
            robot.send_signal(signal.SIGINT)
            try:
                robot.communicate(timeout=30)
            except subprocess.TimeoutExpired:
                robot.kill()
                robot.communicate()
        doc = json.loads((Path(tmp) / "robot.json").read_text())
        origin_ns, stops = doc["stamp_origin_ns"], doc["stops"]
        for k, (moving, kill_ns) in enumerate(kills):
            rest = next(s for s in stops if origin_ns + s["t_s"] * 1e9 > moving)
            after_kill_s = (origin_ns + rest["t_s"] * 1e9 - kill_ns) / 1e9
            report(
                f"bridge: SIGKILL {k + 1} -> at rest ({rest['by']})", after_kill_s, "s", "<= 0.5"
            )
            report(
                f"bridge: SIGKILL {k + 1}: last command -> at rest",
                rest["after_last_motion_command_s"],
                "s",
                "<= 0.5",
            )


def main() -> None:
    """Print the codec costs, one HIL run's timing and the robot's stops after SIGKILL."""
    _codec()
    _hil()
    _kill_to_rest()


if __name__ == "__main__":
    main()
