"""Bus, TF buffer, clock and executor: the seams that replace ROS."""

import math

import pytest

from vinenav.core import Bus, BusError, Clock, Executor, Pose2D, TfBuffer, TfError
from vinenav.core.clock import ClockError
from vinenav.core.messages import Bool, String


def test_bus_latest_subscribe_and_type_lock() -> None:
    bus = Bus()
    seen: list[bool] = []
    tapped: list[str] = []
    bus.subscribe("/flag", lambda msg: seen.append(msg.data))
    bus.tap(lambda topic, _msg: tapped.append(topic))
    assert bus.latest("/flag", Bool) is None
    bus.publish("/flag", Bool(True))
    bus.publish("/flag", Bool(False))
    assert seen == [True, False]
    assert tapped == ["/flag", "/flag"]
    latest = bus.latest("/flag", Bool)
    assert latest is not None
    assert latest.data is False
    assert bus.count("/flag") == 2
    with pytest.raises(BusError, match="/flag"):
        bus.publish("/flag", String("x"))


def test_bus_listeners_are_subscribers_or_taps() -> None:
    bus = Bus()
    assert not bus.has_listeners("/a")
    bus.subscribe("/a", lambda _msg: None)
    assert bus.has_listeners("/a")
    assert not bus.has_listeners("/b")
    bus.tap(lambda _topic, _msg: None)
    assert bus.has_listeners("/b")


def test_tf_lookup_between_any_two_frames() -> None:
    tf = TfBuffer()
    tf.set_transform("map", "odom", Pose2D(1.0, 0.0, 0.0), 0.0)
    tf.set_transform("odom", "base_link", Pose2D(2.0, 0.0, math.pi / 2), 0.0)
    tf.set_transform("base_link", "laser", Pose2D(0.1, 0.0, 0.0), 0.0, static=True)
    tf.set_transform("map", "local", Pose2D(3.0, 0.0, math.pi / 2), 0.0)
    laser_in_map = tf.lookup("map", "laser")
    assert (laser_in_map.x_m, laser_in_map.y_m) == pytest.approx((3.0, 0.1))
    laser_in_local = tf.lookup("local", "laser")
    assert (laser_in_local.x_m, laser_in_local.y_m) == pytest.approx((0.1, 0.0), abs=1e-12)
    assert laser_in_local.yaw_rad == pytest.approx(0.0, abs=1e-12)
    map_in_laser = tf.lookup("laser", "map")
    assert map_in_laser.compose(laser_in_map).x_m == pytest.approx(0.0, abs=1e-12)


def test_tf_errors() -> None:
    tf = TfBuffer()
    tf.set_transform("map", "odom", Pose2D(), 0.0)
    tf.set_transform("world", "other", Pose2D(), 0.0)
    with pytest.raises(TfError, match="not connected"):
        tf.lookup("map", "other")
    with pytest.raises(TfError, match="unknown frame"):
        tf.lookup("map", "nowhere")
    with pytest.raises(TfError, match="already has parent"):
        tf.set_transform("world", "odom", Pose2D(), 0.0)
    with pytest.raises(TfError, match="loop"):
        tf.set_transform("odom", "map", Pose2D(), 0.0)
    with pytest.raises(TfError, match="not finite"):
        tf.set_transform("map", "odom", Pose2D(math.nan, 0.0, 0.0), 0.0)


def test_clock_never_goes_back() -> None:
    clock = Clock()
    clock.advance(0.25)
    assert clock.now_ns == 250_000_000
    with pytest.raises(ClockError):
        clock.advance_to(1)


def test_executor_rates_and_priorities_are_exact() -> None:
    # 50 Hz and 40 Hz tasks over 1 s: 51 and 41 calls (t = 0 included), ordered by priority.
    clock = Clock()
    ex = Executor(clock)
    calls: list[tuple[str, float]] = []
    ex.add_task("lidar", 40.0, lambda t: calls.append(("lidar", t)), priority=10)
    ex.add_task("physics", 50.0, lambda t: calls.append(("physics", t)), priority=0)
    ex.run_until(1.0)
    assert sum(1 for name, _ in calls if name == "physics") == 51
    assert sum(1 for name, _ in calls if name == "lidar") == 41
    assert calls[0] == ("physics", 0.0)
    assert calls[1] == ("lidar", 0.0)
    assert clock.now_s == 1.0
    times = [t for _, t in calls]
    assert times == sorted(times)


def test_executor_profile_times_each_task_with_the_injected_timer() -> None:
    # A fake timer that advances 1 s per reading only while "heavy" runs: the profile
    # charges it 1 s per call and the light task nothing, and counts every call.
    clock = Clock()
    ex = Executor(clock)
    fake = {"now": 0.0}
    ex.add_task("light", 50.0, lambda t: None, priority=0)
    ex.add_task("heavy", 10.0, lambda t: fake.__setitem__("now", fake["now"] + 1.0))
    ex.run_until(0.5)
    assert ex.task_times() == {}  # nothing measured before profile()
    ex.profile(lambda: fake["now"])
    ex.run_until(1.5)
    times = ex.task_times()
    assert times["light"].calls == 50
    assert times["light"].total_s == 0.0
    assert times["heavy"].calls == 10
    assert times["heavy"].total_s == 10.0


def test_executor_spin_until() -> None:
    clock = Clock()
    ex = Executor(clock)
    counter = {"n": 0}
    ex.add_task("count", 20.0, lambda _t: counter.__setitem__("n", counter["n"] + 1))
    assert ex.spin_until(lambda: counter["n"] >= 10, timeout_s=5.0)
    assert clock.now_s == pytest.approx(0.5, abs=0.11)
    assert not ex.spin_until(lambda: False, timeout_s=1.0)
