"""Shared set-up for simulator tests: a world, a bus, a TF buffer, a clock, an executor."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from vinenav.core.bus import Bus
from vinenav.core.clock import Clock
from vinenav.core.executor import Executor
from vinenav.core.geometry import FloatArray, Pose2D
from vinenav.core.tf import TfBuffer
from vinenav.sim import SimConfig, Simulator, TfMode, resolve_sim_config
from vinenav.world import World, WorldConfig


@dataclass
class Rig:
    world: World
    bus: Bus
    tf: TfBuffer
    clock: Clock
    executor: Executor
    sim: Simulator


def make_world(**sections: Any) -> World:
    return World.from_config(WorldConfig.model_validate(sections))


def make_rig(
    world: World | None = None,
    *,
    seed: int = 0,
    config: SimConfig | None = None,
    tf_mode: TfMode = "none",
) -> Rig:
    world = world or World.from_config(WorldConfig())
    bus, tf, clock = Bus(), TfBuffer(), Clock()
    executor = Executor(clock)
    if config is not None:
        config = resolve_sim_config(config, world.config)
    sim = Simulator(world, bus, tf, clock, config=config, seed=seed, tf_mode=tf_mode)
    sim.attach(executor)
    return Rig(world, bus, tf, clock, executor, sim)


def reference_ranges(
    circles: FloatArray, pose: Pose2D, angles: FloatArray, max_range_m: float
) -> FloatArray:
    """Brute force: every beam against every circle, one beam at a time."""
    out = np.full(len(angles), np.inf)
    dx = circles[:, 0] - pose.x_m
    dy = circles[:, 1] - pose.y_m
    c = dx * dx + dy * dy - circles[:, 2] ** 2
    for k, angle in enumerate(angles):
        a = float(angle) + pose.yaw_rad
        b = dx * math.cos(a) + dy * math.sin(a)
        disc = b * b - c
        ok = (c > 0.0) & (disc >= 0.0) & (b > 0.0)
        if np.any(ok):
            t = float(np.min(b[ok] - np.sqrt(disc[ok])))
            if t <= max_range_m:
                out[k] = t
    return out
