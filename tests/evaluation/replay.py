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
    for i, t in enumerate(record.t_s):
        clock.advance_to(seconds_to_ns(float(t)))
        truth = Pose2D(*map(float, record.true_pose[i]))
        est = Pose2D(*map(float, record.est_pose[i]))
        while j < len(lines) and seconds_to_ns(float(lines.t_s[j])) <= clock.now_ns:
            # The frame the stack published, from the perceived one the record holds:
            # perceived = truth ∘ (published⁻¹ ∘ est)⁻¹  ⇒  published = est ∘ truth⁻¹ ∘ perceived
            published = est @ truth.inverse() @ Pose2D(*map(float, lines.nav_in_map[j]))
            identity = max(abs(published.x_m), abs(published.y_m), abs(published.yaw_rad)) < 1e-9
            frame = "map" if identity else "local"
            if not identity:
                tf.set_transform("map", "local", published, clock.now_s)
            bus.publish(
                "/row_lines",
                RowLines(Header(clock.now_s, frame), _line(lines.left[j]), _line(lines.right[j])),
            )
            j += 1
        mode = str(record.mode[i])
        if mode != last_mode:
            bus.publish("/navigation_mode", String(mode))
            last_mode = mode
        tf.set_transform("odom", "base_link", est, clock.now_s)
        rec.write_ground_truth(clock.now_s, truth, Twist(0.5))
    rec.write_run_info(clock.now_s, run_info_of(record))
    return rec.close()
