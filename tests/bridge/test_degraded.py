"""A late or missing scan degrades safely: the drive holds the robot, then resumes.

The test is the robot: a :class:`RobotSession` stepped by hand (its sim and
``/clock``, about real time), so it can silence ``/scan`` for 2 s of sim time;
``vinenav drive``'s session runs in a thread on ``/clock`` (``use_sim_time``) over
DDS on the loopback interface. While the scan is silent beyond its timeout the
robot must receive zero commands and come to rest; when the scans return, it must
drive again.
"""

from __future__ import annotations

import threading
import time
from pathlib import Path

from tests.bridge.wire import hand_stepped_rig
from vinenav.core.messages import Twist

STEP_S = 0.01


def test_silent_scan_stops_the_robot_and_its_return_resumes(tmp_path: Path) -> None:
    log: list[str] = []
    robot, drive, _domain = hand_stepped_rig(tmp_path, log.append)
    thread = threading.Thread(target=drive.run, daemon=True)
    robot.attach()
    lidar_hz = robot.sim.config.lidar.rate_hz
    thread.start()
    samples: list[tuple[float, float, Twist]] = []  # (sim t, true speed, last command)
    moving_since: float | None = None
    silent_at: float | None = None
    back_at: float | None = None
    t = 0.0
    try:
        while t < 120.0:  # sim s; the phases end far earlier
            robot.link.pump()
            t += STEP_S
            robot.executor.run_until(t)
            speed = robot.sim.true_twist.linear_x_mps
            samples.append((t, speed, robot.commands.last))
            if moving_since is None and speed > 0.2:
                moving_since = t
            elif silent_at is None and moving_since is not None and t > moving_since + 1.0:
                robot.executor.remove_task("sim.lidar")  # the LiDAR goes silent
                silent_at = t
            elif back_at is None and silent_at is not None and t > silent_at + 2.0:
                robot.executor.add_task("sim.lidar", lidar_hz, robot.sim.publish_scan, priority=10)
                back_at = t
            elif back_at is not None and (t > back_at + 15.0 or (speed > 0.2 and t > back_at + 1)):
                break
            time.sleep(STEP_S)
    finally:
        drive.request_stop()
        thread.join(timeout=30.0)
    assert not thread.is_alive()
    assert silent_at is not None
    assert back_at is not None
    # Scan timeout 0.5 s; the gate sends zero at once; allow 0.3 s of loop and link lag.
    held = [cmd for (ts, _v, cmd) in samples if silent_at + 0.8 <= ts <= back_at]
    assert held
    assert all(cmd == Twist() for cmd in held)
    at_rest = [v for (ts, v, _c) in samples if back_at - 0.1 <= ts <= back_at]
    assert max(abs(v) for v in at_rest) < 0.01
    assert any(v > 0.2 for (ts, v, _c) in samples if ts > back_at)
    assert any("watchdog: /scan silent" in line for line in log)
    assert any("sensors back, resuming" in line for line in log)
