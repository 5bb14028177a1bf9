"""The sensor watchdog and the command gate: silence stops the robot, exit stops it."""

from __future__ import annotations

from vinenav.bridge.watchdog import CommandGate, SensorWatchdog, Silence
from vinenav.core.messages import Twist

GO = Twist(0.5, 0.1)
STOP = Twist()


def test_watchdog_is_ready_once_every_sensor_spoke() -> None:
    dog = SensorWatchdog({"/scan": 0.5, "/odom": 0.3})
    assert not dog.ready
    assert dog.silent(0.0) == [Silence("/scan", None), Silence("/odom", None)]
    dog.seen("/scan", 0.0)
    dog.seen("/other", 0.0)  # not watched
    assert not dog.ready
    dog.seen("/odom", 0.1)
    assert dog.ready
    assert dog.silent(0.3) == []


def test_watchdog_reports_each_sensor_past_its_own_timeout() -> None:
    dog = SensorWatchdog({"/scan": 0.5, "/odom": 0.3})
    dog.seen("/scan", 1.0)
    dog.seen("/odom", 1.0)
    # t    scan age  odom age  silent
    # 1.3  0.3       0.3       -            (a timeout is "more than", not "as much as")
    # 1.4  0.4       0.4       odom
    # 1.6  0.6       0.6       scan, odom
    assert dog.silent(1.3) == []
    assert [s.topic for s in dog.silent(1.4)] == ["/odom"]
    assert [s.topic for s in dog.silent(1.6)] == ["/scan", "/odom"]
    dog.seen("/scan", 1.6)
    assert [s.topic for s in dog.silent(1.6)] == ["/odom"]
    dog.reset(0.0)
    assert dog.silent(0.2) == []


def test_a_message_older_than_its_timeout_is_late_not_heard() -> None:
    dog = SensorWatchdog({"/scan": 0.5})
    dog.seen("/scan", 10.0, stamp_s=9.4)  # 0.6 s old on arrival
    assert not dog.ready
    assert dog.late == {"/scan": 1}
    dog.seen("/scan", 10.0, stamp_s=9.6)  # 0.4 s old: fresh enough
    assert dog.ready
    dog.seen("/scan", 10.7, stamp_s=10.1)  # late again: silence keeps counting from 10.0
    assert [s.topic for s in dog.silent(10.7)] == ["/scan"]


def test_gate_passes_commands_while_open_and_zeroes_them_while_closed() -> None:
    sent: list[Twist] = []
    gate = CommandGate(sent.append)
    # step            sent
    # 1. go           go
    # 2. close        zero (at once, not at the next command)
    # 3. go (closed)  zero, counted as held
    # 4. open, go     go
    # 5. stop         zero; afterwards nothing passes
    gate.command(GO)
    assert gate.set_closed(True)
    assert not gate.set_closed(True)
    gate.command(GO)
    gate.set_closed(False)
    gate.command(GO)
    gate.stop()
    gate.command(GO)
    gate.set_closed(True)
    assert sent == [GO, STOP, STOP, GO, STOP]
    assert (gate.held, gate.sent) == (1, 5)


def test_dry_run_gate_sends_nothing_even_on_stop() -> None:
    sent: list[Twist] = []
    gate = CommandGate(sent.append, dry_run=True)
    gate.command(GO)
    gate.set_closed(True)
    gate.stop()
    assert sent == []
