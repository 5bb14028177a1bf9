"""The last row lines with both walls, standing in for missing ones for a while.

A LiDAR silent for a second or two, the row-lines filter refilling after it
(``RowLinesNodeAction`` restarts after a pause in the raw lines), a wall out of
sight for a few scans: the averaged lines on ``/row_lines`` lack a wall, although
the walls have not moved in the navigation frame. :class:`HeldLines` keeps the last
lines with both walls, when they came and where their frame stood in ``map``, so
that the goal updater (§3.2.3, Table 3.1) can go on from them for ``hold_s`` — if
that frame has not moved since (the position-agnostic ``local`` frame is laid anew
at each row entry and may turn with a bending row).
"""

from __future__ import annotations

from vinenav.core.bus import Bus
from vinenav.core.clock import Clock
from vinenav.core.geometry import Pose2D
from vinenav.core.messages import RowLines
from vinenav.core.tf import TfBuffer, TfError


class HeldLines:
    """Subscribes to a RowLines topic; :meth:`get` gives the lines to plan on."""

    def __init__(self, bus: Bus, tf: TfBuffer, clock: Clock, topic: str) -> None:
        self._bus, self._tf, self._clock, self._topic = bus, tf, clock, topic
        self._held: tuple[float, RowLines, Pose2D | None] | None = None
        bus.subscribe(topic, self._on_lines)

    @property
    def seen_s(self) -> float | None:
        """Sim time (s) the last lines with both walls came, or None before any."""
        return None if self._held is None else self._held[0]

    def _on_lines(self, msg: RowLines) -> None:
        if msg.valid:
            self._held = (self._clock.now_s, msg, self._frame_pose(msg.header.frame_id))

    def _frame_pose(self, frame: str) -> Pose2D | None:
        try:
            return self._tf.lookup("map", frame) if frame != "map" else Pose2D()
        except TfError:
            return None

    def get(self, frame: str, hold_s: float) -> RowLines | None:
        """The newest lines if both walls are in them (in ``frame``), else the last such
        for ``hold_s`` after they came while ``frame`` stands where it stood; None."""
        lines = self._bus.latest(self._topic, RowLines)
        if lines is not None and lines.valid and lines.header.frame_id == frame:
            return lines
        if self._held is None:
            return None
        seen_s, last, frame_pose = self._held
        fresh = self._clock.now_s - seen_s <= hold_s + 1e-9
        if not fresh or last.header.frame_id != frame or frame_pose is None:
            return None
        return last if self._frame_pose(frame) == frame_pose else None
