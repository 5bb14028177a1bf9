"""The sensor watchdog and the command gate: a robot that is unsure stops.

The stack on the wire can lose a sensor (a driver crash, a cable, a congested
link): its estimate and its costmaps then go stale while its controller keeps
commanding. :class:`SensorWatchdog` knows, per sensor topic, when a message last
arrived (stack time at reception, so the robot's and the laptop's clocks need not
agree); :class:`CommandGate` stands between the stack's ``/cmd_vel`` and the wire:
while any sensor is silent beyond its timeout it sends zero instead, and on
:meth:`CommandGate.stop` (exit, Ctrl-C) a final zero. The robot's own command
timeout (the Jackal's, or ``SimConfig.robot.cmd_timeout_s``) covers a stack that
dies without a word.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass

from vinenav.core.messages import Twist


@dataclass(frozen=True, slots=True)
class Silence:
    """A sensor that has not been heard from for ``age_s`` (None: never)."""

    topic: str
    age_s: float | None

    def __str__(self) -> str:
        if self.age_s is None:
            return f"{self.topic} never heard"
        return f"{self.topic} silent for {self.age_s:.2f} s"


class SensorWatchdog:
    """Last reception time of each watched topic, against its timeout (s)."""

    def __init__(self, timeouts_s: Mapping[str, float]) -> None:
        self.timeouts_s = dict(timeouts_s)
        self._last_s: dict[str, float] = {}
        self.late: dict[str, int] = {}
        """Messages not counted because their stamp was older than the timeout."""

    def seen(self, topic: str, now_s: float, stamp_s: float | None = None) -> None:
        """A message of ``topic`` (other topics ignored) arrived at stack time ``now_s``.

        With its ``stamp_s``: a message already older than the topic's timeout is late
        (a congested link, a lagging loop, or clocks that disagree) and does not
        count as heard — a scan of 1 s ago no longer shows where the walls are.
        """
        timeout = self.timeouts_s.get(topic)
        if timeout is None:
            return
        if stamp_s is not None and now_s - stamp_s > timeout + 1e-9:
            self.late[topic] = self.late.get(topic, 0) + 1
            return
        self._last_s[topic] = now_s

    @property
    def ready(self) -> bool:
        """True once every watched topic was heard at least once."""
        return len(self._last_s) == len(self.timeouts_s)

    def silent(self, now_s: float) -> list[Silence]:
        """The topics silent beyond their timeout at ``now_s`` (never heard included)."""
        out = []
        for topic, timeout in self.timeouts_s.items():
            last = self._last_s.get(topic)
            if last is None:
                out.append(Silence(topic, None))
            elif now_s - last > timeout + 1e-9:
                out.append(Silence(topic, now_s - last))
        return out

    def reset(self, now_s: float) -> None:
        """Move every reception time seen so far to ``now_s`` (the clock was restarted)."""
        for topic in self._last_s:
            self._last_s[topic] = now_s


Send = Callable[[Twist], None]


class CommandGate:
    """The stack's ``/cmd_vel`` to the wire, zero while the watchdog holds it closed.

    ``send`` writes a Twist on the wire; with ``dry_run`` nothing is ever sent.
    """

    def __init__(self, send: Send, *, dry_run: bool = False) -> None:
        self._send = send
        self.dry_run = dry_run
        self.closed = False
        self.stopped = False
        self.sent = 0
        self.held = 0
        """Commands replaced by zero while the gate was closed."""

    def command(self, cmd: Twist) -> None:
        """The stack published ``cmd``: pass it on, or zero if the gate is closed."""
        if self.stopped:
            return
        if self.closed and cmd != Twist():
            self.held += 1
            cmd = Twist()
        self._write(cmd)

    def set_closed(self, closed: bool) -> bool:
        """Open or close the gate; closing sends a zero at once. True if it changed."""
        if closed == self.closed:
            return False
        self.closed = closed
        if closed and not self.stopped:
            self._write(Twist())
        return True

    def stop(self) -> None:
        """Send a last zero and pass nothing more (exit)."""
        if not self.stopped:
            self._write(Twist())
        self.stopped = True

    def _write(self, cmd: Twist) -> None:
        if self.dry_run:
            return
        self._send(cmd)
        self.sent += 1
