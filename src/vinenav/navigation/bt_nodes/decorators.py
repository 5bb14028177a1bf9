"""Nav2 Humble decorators that gate their child by robot motion or once:
DistanceController, SpeedController, SingleTrigger (``plugins/decorator``).

Like :class:`~vinenav.bt.timed.RateController`, the gating ones tick the child on
entry (from IDLE), while it is RUNNING and when their condition is met, and
return RUNNING in between.
"""

from __future__ import annotations

import math
from typing import Any, ClassVar

from vinenav.bt import BtDecorator, Port, Status, input_port
from vinenav.bt.controls import TickGen
from vinenav.bt.errors import PortError
from vinenav.core.geometry import Pose2D
from vinenav.core.tf import TfError
from vinenav.navigation.bt_nodes.base import UsesCore
from vinenav.navigation.bt_nodes.goals import navigator_goals

_R, _F, _S = Status.RUNNING, Status.FAILURE, Status.SUCCESS


class _CoreDecorator(UsesCore, BtDecorator):
    """A decorator that acts on the navigation core."""


class DistanceController(_CoreDecorator):
    """Tick the child each time the robot has moved ``distance`` (m) since the last
    SUCCESS (Nav2 ``DistanceController``); FAILURE without a robot pose."""

    PORTS: ClassVar[tuple[Port, ...]] = (
        input_port("distance", float, default=1.0, description="m between ticks of the child"),
        input_port("global_frame", str, default="map", description="frame of the distance"),
        input_port("robot_base_frame", str, default="base_link", description="robot frame"),
    )

    def __init__(self, name: str = "") -> None:
        super().__init__(name)
        self._start: Pose2D | None = None
        self._first_time = False

    def _robot(self) -> Pose2D | None:
        try:
            return self.core.tf.lookup(
                str(self.get_input("global_frame")), str(self.get_input("robot_base_frame"))
            )
        except TfError:
            return None

    def tick_children(self) -> TickGen:
        if self._status is Status.INVALID:
            self._start = self._robot()
            if self._start is None:
                return _F
            self._first_time = True
        robot = self._robot()
        if robot is None or self._start is None:
            return _F
        child = self.children[0]
        travelled = robot.distance_to(self._start)
        if self._first_time or child.status is _R or travelled >= float(self.get_input("distance")):
            self._first_time = False
            yield from child.tick()
            status: Status = child.status
            if status is _S:
                self._start = self._robot()
                if self._start is None:
                    return _F
            return status
        return _R


class SpeedController(_CoreDecorator):
    """Tick the child at a rate scaled with the robot's speed (Nav2 ``SpeedController``).

    rate = min_rate + (speed − min_speed)/(max_speed − min_speed)·(max_rate − min_rate),
    clamped to [min_rate, max_rate] (Hz; speed of the last ``/odom``, m/s). The period
    restarts at 1/max_rate on entry and when ``goal``/``goals`` change.
    """

    PORTS: ClassVar[tuple[Port, ...]] = (
        input_port("min_rate", float, default=0.1, description="Hz, > 0"),
        input_port("max_rate", float, default=1.0, description="Hz, > 0"),
        input_port("min_speed", float, default=0.0, description="m/s"),
        input_port("max_speed", float, default=0.5, description="m/s"),
    )

    def __init__(self, name: str = "") -> None:
        super().__init__(name)
        self._period_s = 1.0
        self._start_s = 0.0
        self._first_tick = False
        self._seen: tuple[list[Any], Any] = ([], None)

    def check(self) -> None:
        """Rates must be > 0 (Nav2 throws at construction)."""
        for port in ("min_rate", "max_rate"):
            binding = self._binding(port)
            if binding.key is None and not float(binding.value) > 0.0:
                raise PortError("SpeedController node cannot have rate <= 0.0")

    def scaled_rate_hz(self, speed_mps: float) -> float:
        """Nav2 ``getScaledRate``."""
        min_rate, max_rate = float(self.get_input("min_rate")), float(self.get_input("max_rate"))
        min_speed, max_speed = (
            float(self.get_input("min_speed")),
            float(self.get_input("max_speed")),
        )
        d_speed = max_speed - min_speed
        scaled = ((speed_mps - min_speed) / d_speed) * (max_rate - min_rate) + min_rate
        return max(min(scaled, max_rate), min_rate)

    def _restart(self, now_s: float) -> None:
        self._period_s = 1.0 / float(self.get_input("max_rate"))
        self._start_s = now_s
        self._first_tick = True

    def tick_children(self) -> TickGen:
        now_s = self.core.clock.now_s
        current = navigator_goals(self)
        if self._status is Status.INVALID:
            self._seen = current
            self._restart(now_s)
        if current != self._seen:
            self._seen = current
            self._restart(now_s)
        elapsed_s = now_s - self._start_s
        child = self.children[0]
        if self._first_tick or child.status is _R or elapsed_s >= self._period_s:
            self._first_tick = False
            if elapsed_s >= self._period_s:
                twist = self.core.robot_speed()
                self._period_s = 1.0 / self.scaled_rate_hz(math.hypot(twist.linear_x_mps, 0.0))
                self._start_s = now_s
            yield from child.tick()
            status: Status = child.status
            return status
        return _R


class SingleTrigger(BtDecorator):
    """Tick the child in one activation only: its result once, then FAILURE until the
    node is reset (Nav2 ``SingleTrigger``)."""

    def __init__(self, name: str = "") -> None:
        super().__init__(name)
        self._first_time = True

    def tick_children(self) -> TickGen:
        if self._status is Status.INVALID:
            self._first_time = True
        if not self._first_time:
            return _F
        child = self.children[0]
        yield from child.tick()
        status: Status = child.status
        if status is not _R:
            self._first_time = False
        return status
