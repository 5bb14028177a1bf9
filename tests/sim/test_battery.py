"""The battery source of Nav2's battery conditions: drains with the distance driven."""

from __future__ import annotations

import pytest

from vinenav.core.bus import Bus
from vinenav.core.clock import Clock
from vinenav.core.executor import Executor
from vinenav.core.messages import BatteryState, PowerSupplyStatus, Twist
from vinenav.core.tf import TfBuffer
from vinenav.io.config import ConfigError, parse_config
from vinenav.sim.battery import BATTERY_TOPIC, Battery, BatteryConfig
from vinenav.sim.simulator import Simulator
from vinenav.world.config import StartConfig, VineyardConfig, WorldConfig
from vinenav.world.model import World


def test_charge_falls_by_the_distance_driven_over_the_range() -> None:
    world = World.from_config(
        WorldConfig(
            vineyard=VineyardConfig(rows=1, extra_walls=0, row_length_m=1.0, headland_m=40.0),
            start=StartConfig(distance_into_row_m=-30.0),
        )
    )
    clock, bus, tf = Clock(), Bus(), TfBuffer()
    executor = Executor(clock)
    sim = Simulator(world, bus, tf, clock, seed=0, tf_mode="ground_truth")
    battery = Battery(sim, bus, BatteryConfig(range_m=100.0, initial_percentage=0.5))
    sim.attach(executor)
    battery.attach(executor)

    def drive(now_s: float) -> None:
        bus.publish("/cmd_vel", Twist(linear_x_mps=0.5))

    executor.add_task("test.drive", 20.0, drive, priority=40)
    start = sim.ground_truth
    executor.run_for(10.0)
    msg = bus.latest(BATTERY_TOPIC, BatteryState)
    assert msg is not None
    driven_m = sim.ground_truth.distance_to(start)  # straight line: the path length
    assert driven_m > 3.0
    assert battery.distance_m == pytest.approx(driven_m, abs=0.3)  # sampled at 1 Hz
    assert msg.percentage == pytest.approx(0.5 - battery.distance_m / 100.0)
    assert msg.voltage_v == pytest.approx(22.0 + 7.0 * msg.percentage)
    assert msg.power_supply_status is PowerSupplyStatus.DISCHARGING


def test_bad_battery_config_is_refused() -> None:
    with pytest.raises(ConfigError):
        parse_config(BatteryConfig, {"full_voltage_v": 20.0}, source="test")
