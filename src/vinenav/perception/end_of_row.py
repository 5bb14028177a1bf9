"""End-of-row detection from the row lines (§3.4.4).

Two metrics, either of which ends the row:

1. **Slope deviation** — the slope of a newly detected line deviates from the averaged
   slope beyond ``slope_deviation_rad`` (compared as undirected headings atan m, modulo
   π), a sign that the
   clustering could not segment the walls, which happens when too few points are left
   near the end of a row. ``min_deviating_walls`` walls (default both) must deviate —
   with ``missing_line_is_deviation`` a wall absent from the scan counts as deviating —
   for ``deviation_scans`` consecutive scans.
2. **Distance to x_max** — the robot's x in the navigation frame (whose x axis runs
   along the row: ``local`` or ``row``, see :mod:`vinenav.perception.line_fit`) is
   within ``x_end_threshold_m`` of the averaged x_max (the far end of the walls). For
   a row driven toward −x (``direction = −1``) x_min is used.
   The farther-reaching wall counts, so one wall's missing last plants do not end the
   row early.

3. **Headland ahead** (``headland``, issue 12) — both sides of the robot show free
   ground of at least ``headland_min_m`` beginning within ``x_end_threshold_m`` ahead,
   across the robot's wall and the next one (:mod:`vinenav.perception.headland`), for
   ``headland_test.scans`` consecutive scans. Unlike x_max it holds on curved rows and
   before an aligned neighbouring block; the mission uses it instead of x_max.

Tests 1 and 2 run while both walls hold ``min_samples`` samples; the headland test
once they have (a window restarted by a stray line at the row's end does not disarm
it);
``reset`` at each row entry forgets the state (the caller also resets the
:class:`RowLinesFilter`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum

from vinenav.core.messages import RowLine, RowLines
from vinenav.perception.config import EndOfRowConfig
from vinenav.perception.errors import PerceptionError
from vinenav.perception.headland import HeadlandView
from vinenav.perception.line_fit import line_angle_difference_rad
from vinenav.perception.row_filter import line_heading_rad


class EndOfRowCause(Enum):
    """Which metric of §3.4.4 declared the end of the row."""

    SLOPE_DEVIATION = "slope_deviation"
    """New lines deviated from the averaged slope for several scans."""
    NEAR_X_END = "near_x_end"
    """The robot came within the threshold of the averaged x_max (x_min going −x)."""
    HEADLAND = "headland"
    """Both sides showed the headland's free ground within the threshold ahead."""


@dataclass(frozen=True, slots=True)
class EndOfRowEvent:
    """The detection: sim time, the robot's x in the navigation frame, the cause."""

    stamp_s: float
    robot_x_m: float
    cause: EndOfRowCause


def slope_deviates(new: RowLine | None, average: RowLine | None, threshold_rad: float) -> bool:
    """True when ``new`` and ``average`` differ in heading by more than the threshold.

    Lines are undirected: headings are compared modulo π.
    """
    if new is None or average is None:
        return False
    return (
        line_angle_difference_rad(line_heading_rad(new), line_heading_rad(average)) > threshold_rad
    )


def row_end_x_m(average: RowLines, direction: int) -> float | None:
    """The averaged far end of the walls along the travel direction (None without lines)."""
    lines = [ln for ln in (average.left, average.right) if ln is not None]
    if not lines:
        return None
    if direction > 0:
        return max(ln.x_max_m for ln in lines)
    return min(ln.x_min_m for ln in lines)


class EndOfRowDetector:
    """Stateful §3.4.4 detector; feed it every scan's raw lines and the current average."""

    def __init__(self, config: EndOfRowConfig | None = None) -> None:
        self.config = config or EndOfRowConfig()
        self._direction = 1
        self._deviating = 0
        self._headland = 0
        self._armed = False
        self.event: EndOfRowEvent | None = None

    def reset(self, direction: int = 1) -> None:
        """Row entry: forget the state; ``direction`` +1 drives toward +x, −1 toward −x."""
        if direction not in (1, -1):
            raise PerceptionError(f"direction must be +1 or -1, got {direction}")
        self._direction = direction
        self._deviating = 0
        self._headland = 0
        self._armed = False
        self.event = None

    @property
    def detected(self) -> bool:
        """True once the end of the current row was detected (until ``reset``)."""
        return self.event is not None

    def update(
        self,
        raw: RowLines,
        average: RowLines,
        samples: tuple[int, int],
        robot_x_m: float,
        headland: HeadlandView | None = None,
    ) -> bool:
        """One scan: ``raw`` lines, the filter's ``average`` and sample counts, robot x (m).

        ``headland``: this scan's :class:`HeadlandView` (used with ``config.headland``).
        """
        if self.event is not None:
            return True
        cfg = self.config
        ready = min(samples) >= cfg.min_samples and average.valid
        self._armed = self._armed or ready
        if not self._armed:
            return False
        stamp = raw.header.stamp_s
        if ready:
            bad_walls = 0
            for new, avg in ((raw.left, average.left), (raw.right, average.right)):
                if new is None:
                    bad_walls += int(cfg.missing_line_is_deviation)
                elif slope_deviates(new, avg, cfg.slope_deviation_rad):
                    bad_walls += 1
            deviating = bad_walls >= cfg.min_deviating_walls
            self._deviating = self._deviating + 1 if deviating else 0
            if self._deviating >= cfg.deviation_scans:
                self.event = EndOfRowEvent(stamp, robot_x_m, EndOfRowCause.SLOPE_DEVIATION)
                return True
        if cfg.headland and headland is not None:
            seen = headland.end_m <= cfg.x_end_threshold_m
            self._headland = self._headland + 1 if seen else 0
            if self._headland >= cfg.headland_test.scans:
                self.event = EndOfRowEvent(stamp, robot_x_m, EndOfRowCause.HEADLAND)
                return True
        end_x = row_end_x_m(average, self._direction) if cfg.near_x_end and ready else None
        if end_x is not None and math.isfinite(end_x):
            remaining = (end_x - robot_x_m) * self._direction
            if remaining <= cfg.x_end_threshold_m:
                self.event = EndOfRowEvent(stamp, robot_x_m, EndOfRowCause.NEAR_X_END)
                return True
        return False
