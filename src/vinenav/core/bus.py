"""The topic bus: the seam that replaces ROS 2 topics (DESIGN.md §1).

``publish`` stores the message as the topic's latest and calls the topic's
subscribers synchronously, in subscription order, then the taps (the recorder).
A topic keeps the message type it was first published with; publishing another
type on it is a :class:`BusError`, like a ROS type mismatch.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, TypeVar

from vinenav.core.errors import VinenavError

T = TypeVar("T")
Callback = Callable[[Any], None]
Tap = Callable[[str, Any], None]


class BusError(VinenavError):
    """A topic was used with two different message types."""


class Bus:
    """In-process publish/subscribe with latched latest values."""

    def __init__(self) -> None:
        self._latest: dict[str, Any] = {}
        self._types: dict[str, type] = {}
        self._subscribers: dict[str, list[Callback]] = {}
        self._taps: list[Tap] = []
        self._counts: dict[str, int] = {}

    def publish(self, topic: str, msg: object) -> None:
        """Publish ``msg`` on ``topic``."""
        expected = self._types.get(topic)
        if expected is None:
            self._types[topic] = type(msg)
        elif type(msg) is not expected:
            raise BusError(f"topic {topic!r} carries {expected.__name__}, got {type(msg).__name__}")
        self._latest[topic] = msg
        self._counts[topic] = self._counts.get(topic, 0) + 1
        for callback in self._subscribers.get(topic, ()):
            callback(msg)
        for tap in self._taps:
            tap(topic, msg)

    def latest(self, topic: str, msg_type: type[T]) -> T | None:
        """The last message on ``topic``, or None if nothing was published yet."""
        msg = self._latest.get(topic)
        if msg is None:
            return None
        if not isinstance(msg, msg_type):
            raise BusError(
                f"topic {topic!r} carries {type(msg).__name__}, asked for {msg_type.__name__}"
            )
        return msg

    def forget_latest(self) -> None:
        """Drop the latched messages (types, counts and subscribers stay): what was
        received before a restart of the time base is stamped on the old one."""
        self._latest.clear()

    def subscribe(self, topic: str, callback: Callback) -> None:
        """Call ``callback(msg)`` on every future message of ``topic``."""
        self._subscribers.setdefault(topic, []).append(callback)

    def has_listeners(self, topic: str) -> bool:
        """True if a message on ``topic`` would reach anyone (a subscriber or a tap).

        Like ``get_subscription_count()`` in ROS: lets a publisher skip building a
        costly message that nobody would read.
        """
        return bool(self._taps) or bool(self._subscribers.get(topic))

    def tap(self, callback: Tap) -> None:
        """Call ``callback(topic, msg)`` on every message of every topic (recorders)."""
        self._taps.append(callback)

    def count(self, topic: str) -> int:
        """How many messages were published on ``topic``."""
        return self._counts.get(topic, 0)

    def topics(self) -> dict[str, type]:
        """Every topic published so far, with its message type."""
        return dict(self._types)
