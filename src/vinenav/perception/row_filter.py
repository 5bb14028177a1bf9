"""Exponential moving average of the row lines over a sliding window (§3.2.2, eq. 3.1–3.2).

Each wall (left, right) keeps the last N accepted samples of (m, q, x_min, x_max).
Eq. 3.1 weighs sample i ∈ {0 … N−1} (oldest first) by w_i = e^(−λ(N−i)); the weights
are normalised to sum to one and eq. 3.2 gives the average x_avg = Σ x_i w_i. With
fewer than N samples in the window the same formula runs over the samples present.

Outlier rejection (before a sample enters the window): a line whose heading differs
from the robot's by more than ``max_heading_to_robot_rad`` is implausible for a wall
beside the robot and always rejected (it comes from a bad split, e.g. a few points
at a row end). Once a wall holds
``min_samples_for_gating`` samples, a new line is rejected when its heading differs
from the average's by more than ``gate_slope_rad`` or when its signed distance from
the robot differs from the average line's by more than ``gate_offset_m``. Headings
are compared as undirected lines (modulo π) and distances in the robot's own axes,
so the gates hold at any heading of the robot in the frame. After ``max_consecutive_rejections``
rejections in a row the window is deemed stale: it is cleared and the new line starts it,
but only on evidence that a wall stands there: the new line passes the robot-heading
test, the rejected streak's lines lie within both gates of each other (the spread of
their headings and of their offsets), and it is no farther from the robot than the
widest corridor both gated, parallel walls have shown in this row (the wall beyond a
gap of missing plants stands a corridor and a canopy farther out), nor farther from
the other wall, while that one gates, than ``restart_corridor_ratio`` × the typical
corridor (the median of the widths sensed in this row and the rows before: the next
wall beyond stands about two corridors from the other wall). A restarted window
gates from its first sample: the streak behind it was consistent, and lines that
creep away from it must not enter ungated. A window
that went stale (a bad scan that reset it, a frame that moved) is followed by the
same wall, line after line; at a row's end the fit runs across gaps and headland into
whatever stands beyond, and its lines scatter (−4° … −42° in ten ticks at a sweep
world's row end, a 54° line at a curved row's end), so they never restart a window
— docs/decisions.md, "A restart needs a wall".

Distances (eq. 3.3–3.4): d0 is the perpendicular distance from the robot to the
*left* (+y) line and d1 to the *right* one, so Δy_drift = (d0 − d1)/(d0 + d1) is
positive — toward +y — when the robot is nearer the right wall, which moves the goal
back to the row centre. The wall cloud is N equidistant points on each averaged line
between its x_min and x_max (z = 0), the costmaps' artificial obstacle. A wall the
robot has driven beside in this row also reaches ``wall_flank_m`` behind the robot:
through a gap of missing plants the lines start at the first plants ahead, and a
cloud from there would leave the gap beside the robot open to the planner, which
takes the low-cost way out through it (docs/decisions.md, "The artificial wall
flanks the robot"); near its end the row's walls end together (``wall_ends``).
"""

from __future__ import annotations

import functools
import math
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from vinenav.core.geometry import Pose2D
from vinenav.core.messages import Header, RowLine, RowLines
from vinenav.perception.config import RowLinesFilterConfig
from vinenav.perception.corridor import SensedCorridor
from vinenav.perception.ema import weighted_average
from vinenav.perception.errors import RowLinesUnavailableError
from vinenav.perception.line_fit import (
    line_angle_difference_rad,
    perpendicular_distance_m,
    signed_lateral_offset_m,
    signed_line_angle_rad,
)
from vinenav.perception.wall_ends import walls_end_together

FloatArray = NDArray[np.float64]


@functools.lru_cache(maxsize=8)
def _unit_steps(n: int) -> FloatArray:
    """n equidistant values from 0 to 1, computed once per n and read-only (it is shared)."""
    t = np.linspace(0.0, 1.0, n)
    t.flags.writeable = False
    return t


def line_heading_rad(line: RowLine) -> float:
    """Direction of the line, atan(m) ∈ (−π/2, π/2)."""
    return math.atan(line.m)


@dataclass(frozen=True, slots=True)
class FilterUpdate:
    """What one :meth:`RowLinesFilter.update` did with each wall's new line."""

    left_accepted: bool
    right_accepted: bool
    left_restarted: bool = False
    right_restarted: bool = False


def _moved(
    sample: tuple[float, float, float, float], inverse: Pose2D
) -> tuple[float, float, float, float] | None:
    """Line sample (m, q, x_min, x_max) through its two ends moved by ``inverse``;
    None when it is vertical in the new frame (no y = m·x + q holds it)."""
    m, q, x0, x1 = sample
    a = inverse.compose(Pose2D(x0, m * x0 + q, 0.0))
    b = inverse.compose(Pose2D(x1, m * x1 + q, 0.0))
    dx = b.x_m - a.x_m
    if abs(dx) < 1e-9:
        return None
    m_new = (b.y_m - a.y_m) / dx
    return (m_new, a.y_m - m_new * a.x_m, min(a.x_m, b.x_m), max(a.x_m, b.x_m))


def _foot_x_m(line: RowLine, pose: Pose2D) -> float:
    """x of the foot of the perpendicular from the robot to the line y = m·x + q."""
    return (pose.x_m + line.m * (pose.y_m - line.q_m)) / (1.0 + line.m * line.m)


class _Wall:
    """The window of one wall."""

    def __init__(self, cfg: RowLinesFilterConfig) -> None:
        self._cfg = cfg
        self.window: deque[tuple[float, float, float, float]] = deque(maxlen=cfg.window_size)
        self.rejections = 0
        self._streak: deque[RowLine] = deque(maxlen=cfg.max_consecutive_rejections)
        self._average: RowLine | None = None
        #: The robot has stood beside this wall in this row (a line reached back to it).
        self.flanked = False
        #: The window restarted on a consistent streak: it gates from its first sample.
        self._restarted = False

    def average(self) -> RowLine | None:
        if self._average is None and self.window:
            samples = np.array(list(self.window))  # from a list: faster than from the deque
            average = weighted_average(samples, self._cfg.decay_lambda)
            self._average = RowLine(*average.tolist())
        return self._average

    def _crosses_robot(self, heading_rad: float, pose: Pose2D) -> bool:
        """True for a line heading more than ``max_heading_to_robot_rad`` off the robot's
        (lines are undirected: every heading comparison is modulo π): no wall beside it."""
        return (
            line_angle_difference_rad(heading_rad, pose.yaw_rad)
            > self._cfg.max_heading_to_robot_rad
        )

    def is_outlier(self, line: RowLine, pose: Pose2D) -> bool:
        heading = line_heading_rad(line)
        if self._crosses_robot(heading, pose):
            return True
        avg = self.average()
        if avg is None or (
            len(self.window) < self._cfg.min_samples_for_gating and not self._restarted
        ):
            return False
        heading_diff = line_angle_difference_rad(heading, line_heading_rad(avg))
        offset_diff = abs(signed_lateral_offset_m(line, pose) - signed_lateral_offset_m(avg, pose))
        return heading_diff > self._cfg.gate_slope_rad or offset_diff > self._cfg.gate_offset_m

    def offer(
        self,
        line: RowLine | None,
        pose: Pose2D,
        corridor_m: float | None = None,
        partner: Callable[[], tuple[float, float] | None] | None = None,
    ) -> tuple[bool, bool]:
        """(accepted, restarted); ``corridor_m``: the widest corridor sensed in this row;
        ``partner``: gives the other, gating wall's offset from the robot and the
        farthest a restart may stand from it (m), asked only when a restart is judged."""
        if line is None:
            return False, False
        restarted = False
        if self.is_outlier(line, pose):
            self.rejections += 1
            self._streak.append(line)
            if self.rejections < self._cfg.max_consecutive_rejections or not self._restarts(
                line, pose, corridor_m, partner
            ):
                return False, False
            self.window.clear()
            restarted = True
            self._restarted = True
        self.rejections = 0
        self._streak.clear()
        self.window.append((line.m, line.q_m, line.x_min_m, line.x_max_m))
        self._average = None
        if not self.flanked:
            foot = _foot_x_m(line, pose)
            self.flanked = (
                line.x_min_m <= foot if math.cos(pose.yaw_rad) >= 0.0 else line.x_max_m >= foot
            )
        return True, restarted

    def _restarts(
        self,
        line: RowLine,
        pose: Pose2D,
        corridor_m: float | None,
        partner: Callable[[], tuple[float, float] | None] | None,
    ) -> bool:
        """A stale window restarts on ``line`` only if a wall stands there: the line is
        plausible beside the robot, no farther from it than the corridor is wide, nor
        from the other wall than ``partner`` allows, and the whole rejected streak
        agrees with it."""
        cfg = self._cfg
        heading = line_heading_rad(line)
        if self._crosses_robot(heading, pose):
            return False
        offset = signed_lateral_offset_m(line, pose)
        if corridor_m is not None and abs(offset) > corridor_m:
            return False
        bound = partner() if partner is not None else None
        if bound is not None and abs(offset - bound[0]) > bound[1]:
            return False
        # Every pair of the streak's lines would pass the gates against each other: the
        # spread of their headings (about the new line's, modulo π) and of their
        # offsets stays within one gate, not one gate either side of the newest line.
        turns = [signed_line_angle_rad(line_heading_rad(old), heading) for old in self._streak]
        offsets = [signed_lateral_offset_m(old, pose) - offset for old in self._streak]
        return (
            max(turns) - min(turns) <= cfg.gate_slope_rad
            and max(offsets) - min(offsets) <= cfg.gate_offset_m
        )

    def reframe(self, new_in_old: Pose2D) -> None:
        """Re-express every sample (and the rejected streak) in a frame whose pose in
        the old one is ``new_in_old``: each line through its two ends, moved, refitted."""
        inverse = new_in_old.inverse()
        moved = [_moved(sample, inverse) for sample in self.window]
        self.window.clear()
        self.window.extend(s for s in moved if s is not None)
        streak = [_moved((r.m, r.q_m, r.x_min_m, r.x_max_m), inverse) for r in self._streak]
        self._streak.clear()
        self._streak.extend(RowLine(*s) for s in streak if s is not None)
        self._average = None

    def clear(self) -> None:
        self.window.clear()
        self.rejections = 0
        self._streak.clear()
        self._average = None
        self.flanked = False
        self._restarted = False

    def extent_m(
        self, line: RowLine, pose: Pose2D | None, flank_m: float, corridor_m: float | None
    ) -> tuple[float, float]:
        """(x_min, x_max) of the wall cloud along ``line``: the line's own, reaching
        ``flank_m`` behind the robot once it has stood beside this wall, if the line
        stands at least a quarter of the sensed corridor from the robot (a robot in its
        corridor is nearer no wall than that; a closer line cuts across the corridor,
        and drawn back it would land on the robot)."""
        x0, x1 = line.x_min_m, line.x_max_m
        if pose is None or not self.flanked or corridor_m is None:
            return x0, x1
        if abs(signed_lateral_offset_m(line, pose)) < 0.25 * corridor_m:
            return x0, x1
        foot = _foot_x_m(line, pose)
        back = flank_m / math.sqrt(1.0 + line.m * line.m)  # along the line, in x
        if math.cos(pose.yaw_rad) >= 0.0:
            return (min(x0, foot - back), x1) if foot <= x1 else (x0, x1)
        return (x0, max(x1, foot + back)) if foot >= x0 else (x0, x1)


class RowLinesFilter:
    """EMA (eq. 3.1–3.2) of the left and right row lines, with outlier rejection."""

    def __init__(self, config: RowLinesFilterConfig | None = None) -> None:
        self.config = config or RowLinesFilterConfig()
        self._left = _Wall(self.config)
        self._right = _Wall(self.config)
        self._header = Header(0.0, "")
        self._corridor_m: float | None = None
        #: Widths (m) the gated, parallel walls showed, this row and the rows before.
        self._typical = SensedCorridor()

    def update(self, lines: RowLines, robot_pose: Pose2D) -> FilterUpdate:
        """Offer one scan's lines (navigation frame) taken with the robot at ``robot_pose``."""
        corridor = self._corridor_m
        left_ok, left_restart = self._left.offer(
            lines.left, robot_pose, corridor, lambda: self._partner(self._right, robot_pose)
        )
        right_ok, right_restart = self._right.offer(
            lines.right, robot_pose, corridor, lambda: self._partner(self._left, robot_pose)
        )
        if left_ok or right_ok:
            self._header = lines.header
        if left_ok and right_ok and not (left_restart or right_restart):
            self._sense_corridor(robot_pose)
        return FilterUpdate(left_ok, right_ok, left_restart, right_restart)

    @property
    def typical_corridor_m(self) -> float | None:
        """The median width (m) of the corridors sensed so far (kept across rows)."""
        return self._typical.median_m

    def _partner(self, wall: _Wall, pose: Pose2D) -> tuple[float, float] | None:
        """``wall``'s offset from the robot and the farthest the other wall's restart may
        stand from it, when ``wall`` gates (enough samples, none rejected since) and a
        corridor was sensed; else None."""
        typical = self.typical_corridor_m
        average = wall.average()
        if (
            typical is None
            or average is None
            or wall.rejections > 0
            or len(wall.window) < self.config.min_samples_for_gating
        ):
            return None
        offset = signed_lateral_offset_m(average, pose)
        return offset, self.config.restart_corridor_ratio * typical

    @property
    def corridor_m(self) -> float | None:
        """The widest corridor (m) both gated walls have shown in this row, or None."""
        return self._corridor_m

    def _sense_corridor(self, pose: Pose2D) -> None:
        """Widen the row's corridor to the gated walls' distance apart at the robot,
        when both windows gate and their averages are parallel (a row's walls)."""
        cfg = self.config
        left, right = self._left.average(), self._right.average()
        gated = min(len(self._left.window), len(self._right.window))
        if left is None or right is None or gated < cfg.min_samples_for_gating:
            return
        skew = line_angle_difference_rad(line_heading_rad(left), line_heading_rad(right))
        if skew > cfg.gate_slope_rad:
            return
        width = abs(signed_lateral_offset_m(left, pose) - signed_lateral_offset_m(right, pose))
        self._typical.add(width)
        self._corridor_m = width if self._corridor_m is None else max(self._corridor_m, width)

    def reframe(self, new_in_old: Pose2D) -> None:
        """Keep every sample, re-expressed in the navigation frame's new pose
        (``new_in_old``: the new frame in the old one), e.g. a frame that turned
        with a bending row (``FixedFramePubNodeAction`` ``follow``)."""
        self._left.reframe(new_in_old)
        self._right.reframe(new_in_old)

    def reset(self) -> None:
        """Forget every sample and the row's corridor (row entry, new navigation frame);
        the typical corridor stays: a block's rows share their spacing."""
        self._left.clear()
        self._right.clear()
        self._corridor_m = None

    @property
    def samples(self) -> tuple[int, int]:
        """Samples in the (left, right) windows."""
        return len(self._left.window), len(self._right.window)

    @property
    def ready(self) -> bool:
        """True when both walls have an average."""
        return bool(self._left.window) and bool(self._right.window)

    def average(self) -> RowLines:
        """The averaged lines (a side is None until its first sample), stamped as the last."""
        return RowLines(self._header, self._left.average(), self._right.average())

    def distances(self, pose_in_nav: Pose2D) -> tuple[float, float]:
        """(d0, d1): perpendicular distances (m) from the robot to the left and right lines."""
        left, right = self._left.average(), self._right.average()
        if left is None or right is None:
            raise RowLinesUnavailableError(
                f"row lines not available yet (left={left is not None}, right={right is not None})"
            )
        return (
            perpendicular_distance_m(left, pose_in_nav.x_m, pose_in_nav.y_m),
            perpendicular_distance_m(right, pose_in_nav.x_m, pose_in_nav.y_m),
        )

    def wall_cloud(
        self,
        n_points: int | None = None,
        robot_pose: Pose2D | None = None,
        *,
        ends_together: bool = False,
    ) -> FloatArray:
        """(k·n, 3) points: n equidistant points along each available averaged line
        (§3.2.2); with ``robot_pose`` (navigation frame) a wall the robot has stood
        beside in this row, once the row's corridor is sensed, reaches
        ``wall_flank_m`` behind it, and with ``ends_together`` (near the row's end)
        both walls end as far ahead as the farther."""
        n = self.config.wall_cloud_points if n_points is None else n_points
        walls = [(w, ln) for w in (self._left, self._right) if (ln := w.average()) is not None]
        if n <= 0 or not walls:
            return np.zeros((0, 3))
        flank, corridor = self.config.wall_flank_m, self._corridor_m
        extents = [wall.extent_m(ln, robot_pose, flank, corridor) for wall, ln in walls]
        if ends_together and robot_pose is not None and corridor:
            forward = math.cos(robot_pose.yaw_rad) >= 0.0
            lines, shortfall = [ln for _, ln in walls], corridor / 2
            extents = walls_end_together(lines, extents, forward=forward, min_shortfall_m=shortfall)
        t = _unit_steps(n)
        out = np.zeros((n * len(walls), 3))
        for k, ((_, ln), (x0, x1)) in enumerate(zip(walls, extents, strict=True)):
            x = x0 + t * (x1 - x0)
            out[k * n : (k + 1) * n, 0] = x
            out[k * n : (k + 1) * n, 1] = ln.m * x + ln.q_m
        return out
