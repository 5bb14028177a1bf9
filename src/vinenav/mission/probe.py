"""The RunRecord probe: truth, estimate, mode, detections and row lines (§4.3).

Sampled at ``MissionConfig.probe_rate_hz`` (priority 90, after the main BT). Ground
truth is read only here, for the :class:`RunRecord`; the stack sees only the bus and
TF.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from vinenav.core.bus import Bus
from vinenav.core.geometry import Pose2D
from vinenav.core.messages import RowLines
from vinenav.core.tf import TfBuffer, TfError
from vinenav.mission.record import EndRowDetection, RowLineSamples

#: The averaged row lines the probe samples (published by RowLinesNodeAction).
ROW_LINES_TOPIC = "/row_lines"


def pose_tuple(p: Pose2D) -> tuple[float, float, float]:
    """(x_m, y_m, yaw_rad) of ``p``."""
    return (p.x_m, p.y_m, p.yaw_rad)


@dataclass
class RunProbe:
    """Collects the RunRecord arrays, one :meth:`sample` per probe period."""

    t: list[float] = field(default_factory=list)
    truth: list[tuple[float, float, float]] = field(default_factory=list)
    est: list[tuple[float, float, float]] = field(default_factory=list)
    mode: list[str] = field(default_factory=list)
    detections: list[EndRowDetection] = field(default_factory=list)
    line_t: list[float] = field(default_factory=list)
    line_left: list[tuple[float, float]] = field(default_factory=list)
    line_right: list[tuple[float, float]] = field(default_factory=list)
    line_nav: list[tuple[float, float, float]] = field(default_factory=list)
    last_line_stamp_s: float | None = None
    was_inrow: bool = True

    def sample(self, now_s: float, truth: Pose2D, inrow: bool, bus: Bus, tf: TfBuffer) -> bool:
        """Record one sample; True when the navigation mode switched since the last one."""
        try:
            est = pose_tuple(tf.lookup("map", "base_link"))
        except TfError:
            est = (np.nan, np.nan, np.nan)
        self.t.append(now_s)
        self.truth.append(pose_tuple(truth))
        self.est.append(est)
        self.mode.append("inrow" if inrow else "endrow")
        if self.was_inrow and not inrow:
            self.detections.append(EndRowDetection(now_s, truth.x_m, truth.y_m))
        switched = self.was_inrow != inrow
        self.was_inrow = inrow
        lines = bus.latest(ROW_LINES_TOPIC, RowLines)
        if inrow and lines is not None and lines.header.stamp_s != self.last_line_stamp_s:
            self.last_line_stamp_s = lines.header.stamp_s
            self._lines(lines, truth, tf)
        return switched

    def _lines(self, lines: RowLines, truth: Pose2D, tf: TfBuffer) -> None:
        try:
            robot_in_nav = tf.lookup(lines.header.frame_id, "base_link")
        except TfError:
            return
        if lines.left is None and lines.right is None:
            return
        # The TRUE pose of the navigation frame as the robot perceives it: the lines
        # were built from a scan placed by the estimated pose, so truth ∘ estimate⁻¹
        # maps navigation coordinates onto the true map.
        nav = truth.compose(robot_in_nav.inverse())
        self.line_t.append(lines.header.stamp_s)
        nan2 = (np.nan, np.nan)
        self.line_left.append((lines.left.m, lines.left.q_m) if lines.left is not None else nan2)
        self.line_right.append(
            (lines.right.m, lines.right.q_m) if lines.right is not None else nan2
        )
        self.line_nav.append(pose_tuple(nav))

    def arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(t_s (n,), true_pose (n, 3), est_pose (n, 3), mode (n,))."""
        n = len(self.t)
        return (
            np.asarray(self.t, dtype=np.float64),
            np.asarray(self.truth, dtype=np.float64).reshape(n, 3),
            np.asarray(self.est, dtype=np.float64).reshape(n, 3),
            np.asarray(self.mode, dtype=np.str_).reshape(n),
        )

    def row_lines(self) -> RowLineSamples:
        """The sampled averaged lines with the true pose of their navigation frame."""
        k = len(self.line_t)
        return RowLineSamples(
            np.asarray(self.line_t, dtype=np.float64),
            np.asarray(self.line_left, dtype=np.float64).reshape(k, 2),
            np.asarray(self.line_right, dtype=np.float64).reshape(k, 2),
            np.asarray(self.line_nav, dtype=np.float64).reshape(k, 3),
        )
