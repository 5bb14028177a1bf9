"""A battery that drains with the distance driven, published as ``/battery_status``.

The source Nav2's ``IsBatteryLow`` / ``IsBatteryCharging`` conditions read
(``sensor_msgs/BatteryState``). The charge falls linearly with the distance the
robot truly drove, from ``initial_percentage`` by ``1 / range_m`` per metre; the
voltage falls linearly from ``full_voltage_v`` to ``empty_voltage_v`` with it::

    percentage = max(0, initial − distance / range_m)
    voltage    = empty + (full − empty) · percentage

The world holds no charger, so the battery only discharges. It is attached beside
the simulator (``Battery(sim, bus).attach(executor)``) by ``vinenav goto`` and the
tests; the thesis missions run without it.
"""

from __future__ import annotations

import math

from pydantic import Field, model_validator

from vinenav.core.bus import Bus
from vinenav.core.executor import Executor
from vinenav.core.messages import BatteryState, Header, PowerSupplyStatus
from vinenav.io.config import ConfigModel
from vinenav.sim.simulator import Simulator

#: The topic Nav2's battery conditions read by default.
BATTERY_TOPIC = "/battery_status"


class BatteryConfig(ConfigModel):
    """The drained-by-distance battery."""

    rate_hz: float = Field(1.0, gt=0.0, le=100.0, description="Hz, BatteryState rate")
    range_m: float = Field(
        5000.0, gt=0.0, le=1e6, description="m driven from full to empty (assumed)"
    )
    initial_percentage: float = Field(1.0, ge=0.0, le=1.0, description="charge at start, 0-1")
    full_voltage_v: float = Field(29.0, gt=0.0, le=100.0, description="V at full charge")
    empty_voltage_v: float = Field(22.0, ge=0.0, le=100.0, description="V when empty")

    @model_validator(mode="after")
    def _check_voltages(self) -> BatteryConfig:
        if not self.empty_voltage_v < self.full_voltage_v:
            raise ValueError("empty_voltage_v must be < full_voltage_v")
        return self


class Battery:
    """Integrates the true distance driven and publishes the charge."""

    def __init__(self, sim: Simulator, bus: Bus, config: BatteryConfig | None = None) -> None:
        self.sim = sim
        self.bus = bus
        self.config = config or BatteryConfig()
        self.distance_m = 0.0
        self._last = sim.ground_truth

    def attach(self, executor: Executor) -> None:
        """Publish at ``rate_hz`` (priority 10, with the other sensors)."""
        executor.add_task("sim.battery", self.config.rate_hz, self.publish, priority=10)

    @property
    def percentage(self) -> float:
        """Charge left, 0-1."""
        cfg = self.config
        return max(0.0, cfg.initial_percentage - self.distance_m / cfg.range_m)

    def publish(self, now_s: float) -> None:
        """Add the distance since the last call and publish the state."""
        pose = self.sim.ground_truth
        self.distance_m += math.hypot(pose.x_m - self._last.x_m, pose.y_m - self._last.y_m)
        self._last = pose
        cfg = self.config
        level = self.percentage
        voltage = cfg.empty_voltage_v + (cfg.full_voltage_v - cfg.empty_voltage_v) * level
        self.bus.publish(
            BATTERY_TOPIC,
            BatteryState(Header(now_s, "base_link"), voltage, level, PowerSupplyStatus.DISCHARGING),
        )
