"""TEST-ONLY: play a :class:`RunRecord` through a real :class:`Recorder`.

Publishes, at each sample's sim time, what a mission publishes: TF ``map → odom``
(once), ``odom → base_link`` (the estimate), ``map → local`` at each change of the
navigation frame, ``/navigation_mode`` on change, ``/row_lines`` in the
navigation frame, the ground truth and, at the end, the run info. Used to test
:func:`vinenav.evaluation.bag_reader.read_bag` before and besides the real mission.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from vinenav.core.bus import Bus
from vinenav.core.clock import Clock, seconds_to_ns
from vinenav.core.geometry import Pose2D
from vinenav.core.messages import Header, RowLine, RowLines, String, Twist
from vinenav.core.tf import TfBuffer
from vinenav.evaluation.bag_reader import run_info_of
from vinenav.evaluation.record import RunRecord
from vinenav.io.recorder import Recorder


def _line(mq: np.ndarray) -> RowLine | None:
    if not np.isfinite(mq).all():
        return None
    return RowLine(float(mq[0]), float(mq[1]), 0.5, 6.0)


def record_to_bag(record: RunRecord, out: Path) -> Path:
    """Write ``record`` as a bag at ``out`` through the recorder; returns ``out``."""
    bus, tf, clock = Bus(), TfBuffer(), Clock()
    rec = Recorder(bus, tf, clock, out)
    tf.set_transform("map", "odom", Pose2D(), 0.0)
    lines = record.row_lines
    j = 0
    last_mode: str | None = None
    last_nav: tuple[float, float, float] | None = None
    for i, t in enumerate(record.t_s):
        clock.advance_to(seconds_to_ns(float(t)))
        while j < len(lines) and seconds_to_ns(float(lines.t_s[j])) <= clock.now_ns:
            nav = tuple(float(v) for v in lines.nav_in_map[j])
            frame = "map" if nav == (0.0, 0.0, 0.0) else "local"
            if frame == "local" and nav != last_nav:
                tf.set_transform("map", "local", Pose2D(*nav), clock.now_s)
                last_nav = nav  # type: ignore[assignment]
            bus.publish(
                "/row_lines",
                RowLines(Header(clock.now_s, frame), _line(lines.left[j]), _line(lines.right[j])),
            )
            j += 1
        mode = str(record.mode[i])
        if mode != last_mode:
            bus.publish("/navigation_mode", String(mode))
            last_mode = mode
        est = record.est_pose[i]
        tf.set_transform("odom", "base_link", Pose2D(*map(float, est)), clock.now_s)
        true = record.true_pose[i]
        rec.write_ground_truth(clock.now_s, Pose2D(*map(float, true)), Twist(0.5))
    rec.write_run_info(clock.now_s, run_info_of(record))
    return rec.close()
