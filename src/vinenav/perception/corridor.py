"""The corridor the robot senses: the median distance apart of a row's two walls.

A block's rows share their spacing, so the widths are kept across rows and frames
(the last :data:`CORRIDOR_SAMPLES`, 30 s of scans at 10 Hz) and their median stands
for the corridor where a row's own is not measured yet: the detector's box reach
and the row-line filter's restart bound (docs/decisions.md, "Narrow rows").
"""

from __future__ import annotations

from collections import deque

import numpy as np

#: Widths kept for the median: 30 s of scans at 10 Hz.
CORRIDOR_SAMPLES = 300


class SensedCorridor:
    """The last :data:`CORRIDOR_SAMPLES` wall-to-wall widths (m) and their median."""

    def __init__(self) -> None:
        self._widths: deque[float] = deque(maxlen=CORRIDOR_SAMPLES)

    def add(self, width_m: float) -> None:
        """Keep one width (m): two near-parallel walls, one on each side, abeam the robot."""
        self._widths.append(width_m)

    @property
    def median_m(self) -> float | None:
        """The median of the widths kept, or None before the first."""
        return float(np.median(np.array(self._widths))) if self._widths else None
