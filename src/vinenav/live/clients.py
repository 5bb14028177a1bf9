"""The live server's client handling: the Foxglove SDK's callbacks for its clients.

The SDK calls :class:`ClientListener` on the server's own threads when a client
subscribes to a channel or asks for playback control (docs/decisions.md "Live
view"). The listener only records what was asked, under a lock: which topics were
subscribed and how many messages each had then, so that the mission's thread can
re-send the latched state in :meth:`~vinenav.live.server.LiveServer.service`.
Playback requests go to the replay's :data:`PlaybackHandler`.
"""

from __future__ import annotations

import threading
from collections.abc import Callable

from foxglove.websocket import (
    ChannelView,
    Client,
    PlaybackControlRequest,
    PlaybackState,
    ServerListener,
)

PlaybackHandler = Callable[[PlaybackControlRequest], PlaybackState | None]


class ClientListener(ServerListener):
    """SDK callbacks (on the server's threads): record requests for the mission thread."""

    def __init__(self, playback: PlaybackHandler | None, sent: dict[str, int]) -> None:
        self.lock = threading.Lock()
        self.resend: dict[str, int] = {}
        self.subscriptions = 0
        self._playback = playback
        self._sent = sent

    def on_subscribe(self, client: Client, channel: ChannelView) -> None:
        # How many messages the channel had then (a racy read of an int is harmless:
        # at worst one message is sent twice).
        sent = self._sent.get(channel.topic, 0)
        with self.lock:
            self.resend[channel.topic] = min(sent, self.resend.get(channel.topic, sent))
            self.subscriptions += 1

    def on_unsubscribe(self, client: Client, channel: ChannelView) -> None:
        return None

    def on_playback_control_request(
        self, playback_control_request: PlaybackControlRequest
    ) -> PlaybackState | None:
        if self._playback is None:
            return None
        return self._playback(playback_control_request)

    def take_resend(self) -> dict[str, int]:
        """Topics subscribed since the last call, with their message count at that time."""
        with self.lock:
            topics, self.resend = self.resend, {}
        return topics
