"""Two publishers on a sensor topic (another robot on the domain): the drive stops.

The robot is a :class:`RobotSession` stepped by hand, as in test_degraded; a second
participant on the same domain also writes ``/scan`` (another robot, a bag played).
Whose scans are whose cannot be told apart, so the drive must end with a named error
within a check period, and the robot must not drive off.
"""

from __future__ import annotations

import threading
import time
from pathlib import Path

from tests.bridge.wire import hand_stepped_rig
from vinenav.bridge.cyclone import select_config
from vinenav.bridge.drive import DriveResult
from vinenav.bridge.transport import DdsTransport
from vinenav.mission.record import EndedBy

STEP_S = 0.01


def test_a_second_scan_publisher_on_the_domain_stops_the_drive(tmp_path: Path) -> None:
    robot, drive, domain = hand_stepped_rig(tmp_path)
    other = DdsTransport(domain_id=domain, config=select_config(None, {}))
    other.writer("/scan")  # matched by the drive's reader; it need not write
    results: list[DriveResult] = []
    thread = threading.Thread(target=lambda: results.append(drive.run()), daemon=True)
    robot.attach()
    thread.start()
    fastest = 0.0
    t = 0.0
    try:
        while t < 30.0 and thread.is_alive():
            robot.link.pump()
            t += STEP_S
            robot.executor.run_until(t)
            fastest = max(fastest, abs(robot.sim.true_twist.linear_x_mps))
            time.sleep(STEP_S)
    finally:
        drive.request_stop()
        thread.join(timeout=30.0)
    assert not thread.is_alive()
    (result,) = results
    assert result.ended_by is EndedBy.ERROR
    assert result.error is not None
    assert "more than one publisher on /scan (2)" in result.error
    assert f"domain {domain}" in result.error
    assert result.t_s <= 2.5  # the first check, or the one a period later
    assert fastest < 0.3  # it never drove off
