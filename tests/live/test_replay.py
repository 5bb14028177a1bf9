"""``vinenav replay BAG --live``: the bag's messages, as recorded, with playback control."""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest
from foxglove.websocket import PlaybackCommand, PlaybackStatus
from rosbags.highlevel import AnyReader

from tests.live.client import FoxgloveClient
from tests.live.conftest import TINY_WORLD, FakeWall, wait_for
from vinenav.io.ros_types import humble_typestore
from vinenav.live.config import LiveConfig
from vinenav.live.replay import Replay, ReplayError, load_bag
from vinenav.world import load_world


def _bag_scans(bag: Path) -> list[tuple[int, np.ndarray]]:
    """Every /scan of the bag, read with rosbags directly (the oracle)."""
    out = []
    with AnyReader([bag], default_typestore=humble_typestore()) as reader:
        conns = [c for c in reader.connections if c.topic == "/scan"]
        for conn, log_ns, raw in reader.messages(connections=conns):
            msg: Any = reader.deserialize(raw, conn.msgtype)
            out.append((int(log_ns), np.asarray(msg.ranges, dtype=np.float64)))
    return out


@pytest.fixture(scope="module")
def replayed(recorded_bag: Path) -> dict[str, Any]:
    bag = load_bag(recorded_bag)
    replay = Replay(bag, LiveConfig(port=0, pace=None, linger_s=0.5), world=load_world(TINY_WORLD))
    try:
        client = FoxgloveClient(replay.server.url)
        client.open()
        client.subscribe("/scan", "/bt/trace", "/world")
        client.read_in_background()
        wait_for(lambda: replay.server.subscriptions >= 3)
        replay.play()
    finally:
        replay.close()
    client.join()
    return {"client": client, "bag": bag}


def test_the_server_offers_playback_control_over_the_bags_time(
    replayed: dict[str, Any],
) -> None:
    info = replayed["client"].server_info
    assert "playbackControl" in info["capabilities"]
    start_ns, end_ns = replayed["bag"].span_ns
    assert (
        int(info["dataStartTime"]["sec"]) * 10**9 + int(info["dataStartTime"]["nsec"]) == start_ns
    )
    assert int(info["dataEndTime"]["sec"]) * 10**9 + int(info["dataEndTime"]["nsec"]) == end_ns


def test_every_scan_arrives_as_recorded(replayed: dict[str, Any], recorded_bag: Path) -> None:
    expected = _bag_scans(recorded_bag)
    got = replayed["client"].of("/scan")
    assert len(got) == len(expected) > 100
    for received, (log_ns, ranges) in zip(got, expected, strict=True):
        assert received.log_time_ns == log_ns
        values = np.array([float(r) for r in received.payload["ranges"]])  # "Infinity" too
        assert np.array_equal(values, ranges)


def test_the_world_and_the_tree_state_are_served(replayed: dict[str, Any]) -> None:
    client = replayed["client"]
    (scene,) = client.of("/world")[:1]
    ids = {e["id"] for e in scene.payload["entities"]}
    assert {"trunks", "canopy", "labels", "waypoints"} <= ids
    traces = [m.payload for m in client.of("/bt/trace")]
    assert traces
    assert all("MainLidar/Root" in t["status"] for t in traces)


def _request(command: Any, *, seek_ns: int | None = None, speed: float = 1.0) -> Any:
    return SimpleNamespace(
        playback_command=command, playback_speed=speed, seek_time=seek_ns, request_id="r1"
    )


def test_a_seek_plays_from_the_asked_time_at_the_asked_speed(recorded_bag: Path) -> None:
    bag = load_bag(recorded_bag)
    start_ns, end_ns = bag.span_ns
    middle = (start_ns + end_ns) // 2
    wall = FakeWall()
    replay = Replay(
        bag, LiveConfig(port=0, pace=1.0, linger_s=0.0), wall_clock=wall, sleep=wall.sleep
    )
    try:
        state = replay.control(_request(PlaybackCommand.Play, seek_ns=middle, speed=2.0))
        assert state.did_seek
        assert state.current_time == middle
        assert state.status == PlaybackStatus.Playing
        replay.play()
    finally:
        replay.close()
    assert replay.sent == sum(1 for m in bag.messages if m.log_ns >= middle)
    last = max(m.log_ns for m in bag.messages)
    assert wall.now_s == pytest.approx((last - middle) / 1e9 / 2.0, abs=0.05)


def test_pause_stops_the_messages(recorded_bag: Path) -> None:
    bag = load_bag(recorded_bag)
    wall = FakeWall()
    replay = Replay(bag, LiveConfig(port=0, linger_s=0.0), wall_clock=wall, sleep=wall.sleep)
    try:
        state = replay.control(_request(PlaybackCommand.Pause))
        assert state.status == PlaybackStatus.Paused
        replay.play(stop=lambda: len(wall.sleeps) >= 20)
    finally:
        replay.close()
    assert replay.sent == 0


def test_a_directory_that_is_not_a_bag_is_refused(tmp_path: Path) -> None:
    with pytest.raises(ReplayError, match="not a rosbag2 directory"):
        load_bag(tmp_path)
