"""The corridor the robot senses: the median distance apart of a row's two walls.

A block's rows share their spacing, so the widths are kept across rows and frames
(the last :data:`CORRIDOR_SAMPLES`, 30 s of scans at 10 Hz) and their median stands
for the corridor where a row's own is not measured yet: the detector's box reach
and the row-line filter's restart bound (docs/decisions.md, "Narrow rows").
"""

from __future__ import annotations

from bisect import bisect_left, insort
from collections import deque

#: Widths kept for the median: 30 s of scans at 10 Hz.
CORRIDOR_SAMPLES = 300


class SensedCorridor:
    """The last :data:`CORRIDOR_SAMPLES` wall-to-wall widths (m) and their median."""

    def __init__(self) -> None:
        self._widths: deque[float] = deque()
        # The same widths in order of size: the median is read at the middle, with no
        # sort per read (it is read on every scan).
        self._sorted: list[float] = []

    def add(self, width_m: float) -> None:
        """Keep one width (m): two near-parallel walls, one on each side, abeam the robot."""
        width_m = float(width_m)
        if len(self._widths) == CORRIDOR_SAMPLES:
            oldest = self._widths.popleft()
            del self._sorted[bisect_left(self._sorted, oldest)]
        self._widths.append(width_m)
        insort(self._sorted, width_m)

    @property
    def median_m(self) -> float | None:
        """The median of the widths kept (the mean of the middle two of an even count),
        or None before the first."""
        n = len(self._sorted)
        if n == 0:
            return None
        mid = n // 2
        return self._sorted[mid] if n % 2 else 0.5 * (self._sorted[mid - 1] + self._sorted[mid])
