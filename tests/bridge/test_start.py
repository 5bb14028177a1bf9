"""The drive's clock starts at 0 once the robot is heard: nothing it holds is stamped
on the time base it had while it waited.

While ``vinenav drive`` waits for the robot it converts stamps with a time base whose
zero is the first ``/clock`` (or its start, on wall time); at the start the zero moves
to now. A message latched before would then be stamped in the stack's future by the
whole wait — the geofence once read a fix from before and one from after as a few
ms apart and stopped a robot at rest ("the fix heads 4.50 m beyond the field outline").
"""

from __future__ import annotations

import time
from pathlib import Path

from tests.bridge.wire import hand_stepped_rig
from vinenav.bridge.drive import DriveSession
from vinenav.bridge.pacing import WallTime
from vinenav.bridge.robot import RobotSession
from vinenav.core.messages import Header, Odometry

STEP_S = 0.01


def _step(robot: RobotSession, drive: DriveSession, t_s: float, seconds: float) -> float:
    """Step the robot's sim by ``seconds`` (and let the drive take what it sent)."""
    end_s = t_s + seconds
    while t_s < end_s - 1e-9:
        t_s += STEP_S
        robot.executor.run_until(t_s)
        robot.link.pump()
        drive.source.poll()
        drive.link.pump()
        time.sleep(0.002)
    return t_s


def _stamps(drive: DriveSession) -> dict[str, float]:
    """Every stamp the stack can read: latched messages and non-static TF."""
    stamps: dict[str, float] = {}
    for topic in drive.bus.topics():
        header = getattr(drive.bus.latest(topic, object), "header", None)
        if isinstance(header, Header):
            stamps[topic] = header.stamp_s
    for tf in drive.tf.transforms():
        if not drive.tf.is_static(tf.child_frame_id):
            stamps[f"tf {tf.child_frame_id}"] = tf.header.stamp_s
    return stamps


def test_nothing_the_drive_holds_is_stamped_after_its_time_zero(tmp_path: Path) -> None:
    robot, drive, _domain = hand_stepped_rig(tmp_path)
    robot.attach()
    t_s = 0.0
    while not drive._ready():
        assert t_s < 20.0, "the drive never heard the robot"
        t_s = _step(robot, drive, t_s, 0.1)
    t_s = _step(robot, drive, t_s, 0.5)  # the wait goes on past the first messages
    waited = drive.bus.latest("/odom", Odometry)
    assert waited is not None
    assert waited.header.stamp_s > 0.4  # on the waiting base

    drive._attach()
    now_s = drive.source.now_s()
    assert now_s == 0.0
    assert {k: v for k, v in _stamps(drive).items() if v > now_s + 1e-9} == {}

    t_s = _step(robot, drive, t_s, 0.5)
    now_s = drive.source.now_s()
    drive.executor.run_until(now_s)
    stamps = _stamps(drive)
    assert "/odom" in stamps
    assert "/scan" in stamps
    # Everything now comes on the new base: recent, none from the future.
    assert {k: v for k, v in stamps.items() if not now_s - 0.5 <= v <= now_s + 1e-9} == {}


def test_a_wall_clock_restart_says_how_far_time_zero_moved() -> None:
    source = WallTime()
    first_origin_ns = source.time_base.origin_ns
    time.sleep(0.05)
    shift_s = source.restart()
    assert shift_s >= 0.05
    assert abs(shift_s - (source.time_base.origin_ns - first_origin_ns) / 1e9) < 1e-9
    assert source.now_s() < 0.05
