"""``vinenav replay BAG --live``: a recorded bag served like a live run, with playback.

:func:`load_bag` reads a rosbag2 directory written by :class:`vinenav.io.recorder.Recorder`
(MCAP, ROS 2 Humble types, with ``rosbags``) into log-time order; :class:`Replay`
plays it through the same :class:`~vinenav.live.server.LiveServer` as a live run
(ROS messages go back to vinenav messages with :mod:`~vinenav.live.from_ros`, so
both take the same conversions), paced by a :class:`~vinenav.live.pacing.Pacer` on
the bag's log time (sim time).

The server advertises the Foxglove protocol's playback control (``playbackControl``
capability with the bag's time range): Foxglove's playback bar then plays, pauses,
changes speed and seeks. The SDK calls :meth:`Replay.control` on its own thread;
the request is recorded under a lock and acted on by the replay loop before the
next message. A seek restarts at the first message at or after the asked time and
tells the clients (``did_seek``) to drop what they hold. At the end the state is
``Ended``; with ``hold`` the server stays up (seek back to play again) until Ctrl-C.
"""

from __future__ import annotations

import json
import threading
import time
from bisect import bisect_left
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from foxglove.messages import LogLevel
from foxglove.websocket import (
    PlaybackCommand,
    PlaybackControlRequest,
    PlaybackState,
    PlaybackStatus,
)
from rosbags.highlevel import AnyReader
from rosbags.rosbag2.errors import ReaderError as Rosbag2ReaderError

from vinenav.core.clock import NS_PER_S
from vinenav.core.errors import VinenavError
from vinenav.core.messages import Odometry
from vinenav.io.recorder import GROUND_TRUTH_TOPIC, RUN_INFO_TOPIC, TF_STATIC_TOPIC, TF_TOPIC
from vinenav.io.ros_types import humble_typestore
from vinenav.live import from_ros
from vinenav.live.config import LiveConfig
from vinenav.live.pacing import Pacer, Sleep, WallClock
from vinenav.live.server import LiveServer
from vinenav.world import World

#: Wall seconds between two looks at the controls while paused or ended.
IDLE_POLL_S = 0.05
#: Sim time between two server-time messages while playing (ns).
TIME_STEP_NS = 20_000_000


class ReplayError(VinenavError):
    """A bag that cannot be replayed."""


@dataclass(frozen=True, slots=True)
class BagMessage:
    """One recorded message: log time (ns, sim time), topic, ROS type, CDR bytes."""

    log_ns: int
    topic: str
    msgtype: str
    raw: bytes


@dataclass(frozen=True, slots=True)
class Bag:
    """A bag's messages in log-time order and its run info (None if absent)."""

    messages: tuple[BagMessage, ...]
    run_info: dict[str, Any] | None

    @property
    def span_ns(self) -> tuple[int, int]:
        """First and last log time (ns)."""
        if not self.messages:
            return (0, 0)
        return (self.messages[0].log_ns, self.messages[-1].log_ns)


_SHOWN = {TF_TOPIC, TF_STATIC_TOPIC, RUN_INFO_TOPIC}


def load_bag(bag_dir: Path | str) -> Bag:
    """Every message of ``bag_dir`` the live view shows, sorted by log time."""
    path = Path(bag_dir)
    if not (path / "metadata.yaml").is_file():
        raise ReplayError(f"{path} is not a rosbag2 directory (no metadata.yaml)")
    out: list[BagMessage] = []
    info: dict[str, Any] | None = None
    typestore = humble_typestore()
    try:
        with AnyReader([path], default_typestore=typestore) as reader:
            conns = [
                c
                for c in reader.connections
                if c.topic in _SHOWN or c.msgtype in from_ros.CONVERTERS
            ]
            for conn, log_ns, raw in reader.messages(connections=conns):
                if conn.topic == RUN_INFO_TOPIC:
                    text: Any = typestore.deserialize_cdr(raw, conn.msgtype)
                    info = json.loads(text.data)
                out.append(BagMessage(int(log_ns), conn.topic, conn.msgtype, bytes(raw)))
    except (Rosbag2ReaderError, OSError, ValueError, KeyError) as err:
        raise ReplayError(f"cannot read bag {path}: {err}") from err
    out.sort(key=lambda m: m.log_ns)  # stable: ties keep the bag's order
    return Bag(tuple(out), info)


class _Controls:
    """Playback state shared between the SDK's thread (requests) and the replay loop."""

    def __init__(self, pace: float | None, start_ns: int) -> None:
        self.lock = threading.Lock()
        self.playing = True
        self.pace = pace
        self.seek_ns: int | None = None
        self.now_ns = start_ns
        self.ended = False

    def state(self, *, did_seek: bool = False, request_id: str | None = None) -> PlaybackState:
        if self.ended and self.seek_ns is None:
            status = PlaybackStatus.Ended
        else:
            status = PlaybackStatus.Playing if self.playing else PlaybackStatus.Paused
        return PlaybackState(
            status=status,
            current_time=self.seek_ns if self.seek_ns is not None else self.now_ns,
            playback_speed=self.pace if self.pace is not None else 1.0,
            did_seek=did_seek,
            request_id=request_id,
        )


class Replay:
    """Plays one :class:`Bag` to a live server (see the module docstring)."""

    def __init__(
        self,
        bag: Bag,
        config: LiveConfig,
        *,
        world: World | None = None,
        node_paths: list[str] | None = None,
        wall_clock: WallClock = time.monotonic,
        sleep: Sleep = time.sleep,
    ) -> None:
        self.bag = bag
        self.config = config
        self._sleep = sleep
        self._typestore = humble_typestore()
        start_ns, end_ns = bag.span_ns
        self._times = [m.log_ns for m in bag.messages]
        self._controls = _Controls(config.pace, start_ns)
        self.server = LiveServer(
            config,
            name=f"vinenav replay {_label(bag.run_info)}",
            playback=self.control,
            playback_range_ns=(start_ns, end_ns),
        )
        if world is not None:
            self.server.show_world(world)
        if node_paths:
            self.server.know_tree(node_paths)
        self.pacer = Pacer(
            config.pace, wall_clock=wall_clock, sleep=sleep, max_lag_s=config.max_lag_s
        )
        self.sent = 0

    # ------------------------------------------------------------------ controls

    def control(self, request: PlaybackControlRequest) -> PlaybackState:
        """A playback request from a client (the SDK's thread): record it, answer the state."""
        c = self._controls
        with c.lock:
            c.playing = request.playback_command == PlaybackCommand.Play
            if request.playback_speed > 0.0:
                c.pace = float(request.playback_speed)
            seek = request.seek_time
            if seek is not None:
                c.seek_ns = int(seek)
            return c.state(did_seek=seek is not None, request_id=request.request_id)

    # ------------------------------------------------------------------ loop

    def play(self, *, hold: bool = False, stop: Callable[[], bool] | None = None) -> None:
        """Play to the end (then linger, or with ``hold`` serve until Ctrl-C or ``stop()``)."""
        c = self._controls
        i, n = 0, len(self.bag.messages)
        next_time_ns = 0
        self.server.broadcast_playback_state(c.state())
        if self.bag.run_info is not None:
            self.server.log(
                f"replay of {_label(self.bag.run_info)}", t_s=self.bag.span_ns[0] / NS_PER_S
            )
        try:
            while stop is None or not stop():
                with c.lock:
                    seek, c.seek_ns = c.seek_ns, None
                    playing, new_pace = c.playing, c.pace
                if seek is not None:
                    i = bisect_left(self._times, seek)
                    with c.lock:
                        c.now_ns, c.ended = seek, False
                    self.server.broadcast_time(seek)
                    self.pacer.restart(seek / NS_PER_S)
                    next_time_ns = 0
                if new_pace != self.pacer.pace:
                    self.pacer.set_pace(new_pace, c.now_ns / NS_PER_S)
                if i >= n and not c.ended:
                    with c.lock:
                        c.ended = True
                    self.server.broadcast_playback_state(c.state())
                    if not hold:
                        self._sleep(self.config.linger_s)
                        return
                if not playing or i >= n:
                    self.pacer.restart(c.now_ns / NS_PER_S)
                    self.server.service()
                    self._sleep(IDLE_POLL_S)
                    continue
                msg = self.bag.messages[i]
                self.pacer.wait_until(msg.log_ns / NS_PER_S)
                self._deliver(msg)
                i += 1
                with c.lock:
                    c.now_ns = msg.log_ns
                if msg.log_ns >= next_time_ns:
                    self.server.broadcast_time(msg.log_ns)
                    self.server.service()
                    next_time_ns = msg.log_ns + TIME_STEP_NS
        except KeyboardInterrupt:
            if not hold:
                raise

    def close(self) -> None:
        """Stop the server."""
        self.server.close()

    def _deliver(self, m: BagMessage) -> None:
        msg: Any = self._typestore.deserialize_cdr(m.raw, m.msgtype)
        self.sent += 1
        if m.topic in (TF_TOPIC, TF_STATIC_TOPIC):
            for transform in from_ros.transforms(msg):
                self.server.publish_tf(transform, m.topic == TF_STATIC_TOPIC)
        elif m.topic == RUN_INFO_TOPIC:
            self.server.log(f"run info: {msg.data}", t_s=m.log_ns / NS_PER_S, level=LogLevel.Info)
        else:
            converted = from_ros.CONVERTERS[m.msgtype](msg)
            if m.topic == GROUND_TRUTH_TOPIC and isinstance(converted, Odometry):
                self.server.publish_ground_truth(converted.header.stamp_s, converted.pose)
            elif converted is not None:
                self.server.publish(m.topic, converted, m.log_ns)


def _label(info: dict[str, Any] | None) -> str:
    if info is None:
        return "bag"
    return (
        f"{info.get('algorithm')}-{info.get('scenario')}-{info.get('seed')} ({info.get('world')})"
    )
