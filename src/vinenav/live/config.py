"""``LiveConfig``: the only home of the live view's defaults (STYLE.md §5).

What ``vinenav run --live`` and ``vinenav replay --live`` serve, where, and how fast:
the Foxglove WebSocket server's address, the pace (sim seconds per wall second),
how often the pacer waits and the ground truth is sent, and how much a client may
fall behind before its oldest messages are dropped (docs/decisions.md, "Live view").
"""

from __future__ import annotations

from pydantic import Field

from vinenav.io.config import ConfigModel


class LiveConfig(ConfigModel):
    """The live view: server address, pace and per-client back-pressure."""

    host: str = Field(
        "127.0.0.1", min_length=1, description="address the server listens on (--host)"
    )
    port: int = Field(
        8765, ge=0, le=65535, description="TCP port (--port; 8765 = Foxglove's default, 0 = any)"
    )
    pace: float | None = Field(
        1.0,
        gt=0.0,
        le=10_000.0,
        description="sim s per wall s (--pace; 1 = real time); None = as fast as possible (max)",
    )
    pace_rate_hz: float = Field(
        50.0,
        gt=0.0,
        le=1000.0,
        description="Hz of sim time, how often the pacer waits for the wall clock and sends "
        "the server time (the physics rate: the view moves every step)",
    )
    max_lag_s: float = Field(
        1.0,
        gt=0.0,
        le=3600.0,
        description="s of wall time; a run this far behind its pace (a slow machine) restarts "
        "the schedule from now instead of racing to catch up",
    )
    ground_truth_rate_hz: float = Field(
        10.0, gt=0.0, le=1000.0, description="Hz of sim time, /ground_truth/odom (probe rate)"
    )
    client_backlog_messages: int = Field(
        1024,
        ge=16,
        le=1_000_000,
        description="messages queued per client; when full the oldest data message is "
        "dropped, so a slow client loses messages and never blocks the run",
    )
    linger_s: float = Field(
        1.0,
        ge=0.0,
        le=60.0,
        description="s of wall time the server stays up after the end without --hold, so "
        "clients receive the last messages",
    )
