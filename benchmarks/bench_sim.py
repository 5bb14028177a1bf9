"""Simulator speed (issue 2): one LiDAR scan, and 60 s of sim time with every sensor."""

from __future__ import annotations

import time

from benchmarks.timing import median_s, report
from vinenav.core.bus import Bus
from vinenav.core.clock import Clock
from vinenav.core.executor import Executor
from vinenav.core.geometry import Pose2D
from vinenav.core.messages import Twist
from vinenav.core.tf import TfBuffer
from vinenav.sim import LidarCaster, SimConfig, Simulator, beam_angles
from vinenav.sim.spatial import NearList
from vinenav.world import World, load_world
from vinenav.world.generator import generate_world


def _sixty_seconds() -> tuple[float, float]:
    world = load_world(None)
    bus, tf, clock = Bus(), TfBuffer(), Clock()
    executor = Executor(clock)
    sim = Simulator(world, bus, tf, clock, config=SimConfig(), seed=0)
    sim.attach(executor)
    cmd = Twist(0.3, 0.0)
    executor.add_task("bench.cmd", 20.0, lambda _t: bus.publish("/cmd_vel", cmd), priority=40)
    t0, c0 = time.perf_counter(), time.process_time()
    executor.run_until(60.0)
    return time.perf_counter() - t0, time.process_time() - c0


def main() -> None:
    """Print the median scan time and the wall time of 60 s of simulation."""
    world = load_world(None)
    cfg = SimConfig().lidar
    angles = beam_angles(cfg.fov_rad, cfg.n_beams)
    pose = Pose2D(10.12, 0.0, 0.0)
    caster = LidarCaster(angles)
    scan_s = median_s(lambda: caster.cast(world.circles, pose, cfg.range_max_m), repeat=500)
    report(
        f"lidar: one {cfg.n_beams}-beam scan, {len(world.circles)} circles (median)",
        scan_s * 1e3,
        "ms",
        "<= 0.5 ms",
    )
    # A big generated block (hard profile, seed 1: ~9,400 plants over 345 × 158 m): every
    # circle against the list of those in reach that the simulator casts against.
    big = World.from_config(generate_world("hard", 1))
    inside = big.start_pose()
    near = NearList(big.circles, cfg.range_max_m)
    all_s = median_s(lambda: caster.cast(big.circles, inside, cfg.range_max_m), repeat=200)
    near_s = median_s(
        lambda: caster.cast(near.around(inside.x_m, inside.y_m), inside, cfg.range_max_m),
        repeat=200,
    )
    report(
        f"lidar: hard-1, all {len(big.circles)} circles (median)",
        all_s * 1e3,
        "ms",
        "none; the list below",
    )
    report(
        f"lidar: hard-1, the {len(near.around(inside.x_m, inside.y_m))} in reach (median)",
        near_s * 1e3,
        "ms",
        "<= 0.5 ms",
    )
    runs = [_sixty_seconds() for _ in range(5)]
    wall = sorted(r[0] for r in runs)[len(runs) // 2]
    cpu = sorted(r[1] for r in runs)[len(runs) // 2]
    report("sim: 60 s sim time, all sensors, wall (median of 5)", wall, "s", "<= 0.3 s")
    report("sim: 60 s sim time, all sensors, process CPU (median of 5)", cpu, "s", "<= 0.3 s")
    print(f"{'sim: real-time factor (wall)':<55} {60.0 / wall:>10.0f} x")
