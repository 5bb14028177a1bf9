"""The DDS bridge (issue 16): message encode/decode cost, and the drive's loop on wall time.

The second part runs ``vinenav robot`` and ``vinenav drive --algorithm gnss`` as two
processes on the loopback interface (2 rows of 5 m, about 30 s of wall time) and
prints the drive's own timing lines: achieved rate, period jitter and lateness of
the 20 Hz controller and the 10 Hz main tree.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import yaml
from cyclonedds.idl import IdlStruct

from benchmarks.timing import median_s, report
from vinenav.bridge.codec import IDL_TYPES, Codec
from vinenav.core.geometry import Pose2D
from vinenav.core.messages import Header, Imu, LaserScan, Odometry, Twist

DOMAIN_ID = 211
WORLD = {"name": "bench", "vineyard": {"rows": 2, "row_length_m": 5.0}}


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


def main() -> None:
    """Print the codec costs and one HIL run's timing."""
    _codec()
    _hil()


if __name__ == "__main__":
    main()
