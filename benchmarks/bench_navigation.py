"""Navigation speed (issue 4): controller cycle, planning, costmap updates, NavBT tick."""

from __future__ import annotations

import os
import statistics
import time
from collections.abc import Callable

import numpy as np

from benchmarks.timing import median_s, report
from vinenav.core.bus import Bus
from vinenav.core.clock import Clock
from vinenav.core.executor import Executor
from vinenav.core.geometry import Pose2D
from vinenav.core.messages import Header, PoseStamped, Twist
from vinenav.core.tf import TfBuffer
from vinenav.navigation import Navigator, NavigatorConfig
from vinenav.navigation.config import CostmapConfig, PlannerConfig, RegulatedPurePursuitConfig
from vinenav.navigation.costmap import Costmap2D, footprint_outline
from vinenav.navigation.inflation import inflate
from vinenav.navigation.planner import plan_through_poses
from vinenav.navigation.rpp import RegulatedPurePursuit
from vinenav.sim import Simulator
from vinenav.world import load_world


def _median_cpu_s(func: Callable[[], object], *, repeat: int, warmup: int = 5) -> float:
    """Median CPU time (s) of ``func()``: less sensitive than wall time to other load."""
    for _ in range(warmup):
        func()
    samples = []
    for _ in range(repeat):
        c0 = time.process_time()
        func()
        samples.append(time.process_time() - c0)
    return statistics.median(samples)


def _both(func: Callable[[], object], repeat: int) -> tuple[float, float]:
    return median_s(func, repeat=repeat), _median_cpu_s(func, repeat=repeat)


def _corridor(length_m: float) -> Costmap2D:
    cm = Costmap2D.empty("map", -2.0, -3.0, length_m + 6.0, 6.0, 0.05)
    lethal = np.zeros(cm.costs.shape, dtype=bool)
    lethal[[35, 85], 40 : 40 + round(length_m / 0.05)] = True
    cm.costs = inflate(
        lethal,
        resolution_m=0.05,
        inscribed_radius_m=0.2159,
        inflation_radius_m=0.8,
        cost_scaling_factor=4.0,
    )
    return cm


def _controller_cycle_s() -> tuple[float, float]:
    ctrl = RegulatedPurePursuit(RegulatedPurePursuitConfig(), xy_goal_tolerance_m=0.25)
    local = _corridor(4.0)
    outline = footprint_outline(CostmapConfig().footprint, 0.05)
    xs = np.linspace(0.0, 30.0, 301)
    path = np.column_stack([xs, 0.1 * np.sin(xs / 3.0), np.zeros_like(xs)])
    robot = Pose2D(0.5, 0.02, 0.05)

    def cycle() -> None:
        ctrl.set_plan(path)
        ctrl.compute_velocity_commands(
            robot,
            robot,
            Twist(0.5, 0.0),
            local,
            outline_m=outline,
            inscribed_radius_m=0.2159,
            control_duration_s=0.05,
        )

    return _both(cycle, 500)


def _planning_s() -> tuple[float, float]:
    cm = _corridor(32.0)
    goals = np.column_stack([np.linspace(3.0, 30.0, 10), np.zeros(10), np.zeros(10)])
    start = np.array([0.0, 0.1])
    return _both(lambda: plan_through_poses(cm, start, goals, PlannerConfig()), 30)


def _sim_rig() -> tuple[Executor, Simulator, Navigator]:
    world = load_world(None)
    bus, tf, clock = Bus(), TfBuffer(), Clock()
    executor = Executor(clock)
    sim = Simulator(world, bus, tf, clock, seed=0, tf_mode="ground_truth")
    nav = Navigator(bus, tf, clock, NavigatorConfig())
    sim.attach(executor)
    nav.attach(executor)
    executor.run_for(0.5)
    return executor, sim, nav


def _costmap_update_s() -> tuple[tuple[float, float], tuple[float, float]]:
    executor, sim, nav = _sim_rig()
    core = nav.core
    sim.publish_scan(executor.clock.now_s)
    scan = nav._latest_scan
    assert scan is not None
    T_local = nav.tf.lookup(core.local_costmap.frame, scan.header.frame_id)
    T_global = nav.tf.lookup(core.global_costmap.frame, scan.header.frame_id)
    robot = core.robot_pose(core.local_costmap.frame)
    assert robot is not None

    def local_update() -> None:
        core.local_costmap.update_origin(robot.x_m, robot.y_m)
        core.local_costmap.update_scan(scan, T_local)
        core.local_costmap.update_costs()

    scans = []
    for _ in range(8):  # fresh noise each time, so the global map really changes
        sim.publish_scan(executor.clock.now_s)
        scans.append(nav._latest_scan)
    k = iter(range(10**9))

    def global_update() -> None:
        s = scans[next(k) % len(scans)]
        assert s is not None
        core.global_costmap.update_scan(s, T_global)
        core.global_costmap.update_costs()

    return _both(local_update, 300), _both(global_update, 100)


def _navbt_tick_s() -> tuple[float, float]:
    executor, sim, nav = _sim_rig()
    row = sim.world.row(1)
    goal = row.start_xy + (row.end_xy - row.start_xy) * 0.9
    goal_pose = Pose2D(float(goal[0]), float(goal[1]), 0.0)
    nav.navigate_through_poses([PoseStamped(Header(0.0, "map"), goal_pose)])
    samples = []
    original = nav.spin_once

    def timed(now_s: float) -> None:
        t0 = time.perf_counter()
        original(now_s)
        samples.append(time.perf_counter() - t0)

    executor.remove_task("navigation.server")
    executor.add_task("bench.navigation.server", 20.0, timed, priority=40)
    t0 = time.perf_counter()
    executor.run_for(20.0)
    wall = time.perf_counter() - t0
    return statistics.median(samples), wall


def main() -> None:
    """Print the navigation timings (wall and CPU medians) with their targets."""
    print(f"(load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} CPUs)")
    rows = [
        ("controller: one RPP cycle", _controller_cycle_s(), "<= 1 ms"),
        ("planner: 30 m through 10 poses at 0.05 m", _planning_s(), "<= 20 ms"),
    ]
    local, global_ = _costmap_update_s()
    rows.append(("costmap: local 6x6 m update from one scan", local, "<= 1 ms"))
    rows.append(("costmap: global update from one scan (1 Hz)", global_, "info"))
    for name, (wall_s, cpu_s), target in rows:
        report(f"{name} (median wall)", wall_s * 1e3, "ms", target)
        report(f"{name} (median CPU)", cpu_s * 1e3, "ms", target)
    tick_s, wall_s = _navbt_tick_s()
    report("NavBT: one server tick with FollowPath (median wall)", tick_s * 1e3, "ms", "info")
    report("sim + navigator: 20 s of sim time in a row (wall)", wall_s, "s", "< 20 s")


if __name__ == "__main__":
    main()
