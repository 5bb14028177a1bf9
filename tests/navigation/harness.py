"""A simulator + navigator rig for the in-sim navigation tests (ground-truth TF)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from vinenav.core.bus import Bus
from vinenav.core.clock import Clock
from vinenav.core.executor import Executor
from vinenav.core.geometry import Pose2D
from vinenav.core.messages import Header, PointCloud2, PoseStamped
from vinenav.core.tf import TfBuffer
from vinenav.navigation import GoalHandle, Navigator, NavigatorConfig
from vinenav.sim.simulator import Simulator
from vinenav.world.config import WorldConfig
from vinenav.world.model import World


@dataclass
class Rig:
    """World, simulator and navigator on one executor; the true path is logged at 10 Hz."""

    world: World
    sim: Simulator
    nav: Navigator
    executor: Executor
    bus: Bus
    tf: TfBuffer
    clock: Clock
    trajectory: list[tuple[float, float, float, float]] = field(default_factory=list)

    def log(self, now_s: float) -> None:
        gt = self.sim.ground_truth
        self.trajectory.append((now_s, gt.x_m, gt.y_m, gt.yaw_rad))

    def path(self) -> np.ndarray:
        return np.array(self.trajectory)

    def run(self, handle: GoalHandle, timeout_s: float) -> bool:
        return self.executor.spin_until(lambda: handle.done, timeout_s=timeout_s)

    def replace_world(self, config: WorldConfig) -> None:
        """Swap the world under the running sim (obstacles removed or added)."""
        self.sim.replace_world(World.from_config(config))


def make_rig(world_config: WorldConfig, *, nav_config: NavigatorConfig | None = None) -> Rig:
    world = World.from_config(world_config)
    clock, bus, tf = Clock(), Bus(), TfBuffer()
    executor = Executor(clock)
    sim = Simulator(world, bus, tf, clock, seed=1, tf_mode="ground_truth")
    if nav_config is None:
        nav_config = NavigatorConfig().with_global_bounds(world.bounds())
    nav = Navigator(bus, tf, clock, nav_config)
    sim.attach(executor)
    nav.attach(executor)
    rig = Rig(world, sim, nav, executor, bus, tf, clock)
    executor.add_task("test.log", 10.0, rig.log, priority=90)
    executor.run_for(0.2)  # first scans and costmaps
    return rig


def pose(x: float, y: float, yaw: float = 0.0, frame: str = "map") -> PoseStamped:
    return PoseStamped(Header(0.0, frame), Pose2D(x, y, yaw))


def wall_cloud_publisher(rig: Rig, *, spacing_m: float = 0.05) -> None:
    """Publish the true wall lines as ``/row_walls`` at 10 Hz (artificial walls, §3.2.2)."""
    lines = [wall.line for wall in rig.world.walls]
    pts = []
    for line in lines:
        seg = np.diff(line, axis=0)
        length = np.hypot(*seg.T).sum()
        n = max(2, round(length / spacing_m))
        s = np.concatenate([[0.0], np.cumsum(np.hypot(*seg.T))])
        t = np.linspace(0.0, s[-1], n)
        pts.append(np.column_stack([np.interp(t, s, line[:, 0]), np.interp(t, s, line[:, 1])]))
    cloud_xy = np.vstack(pts)
    cloud = np.column_stack([cloud_xy, np.zeros(len(cloud_xy))])

    def publish(now_s: float) -> None:
        rig.bus.publish("/row_walls", PointCloud2(Header(now_s, "map"), cloud))

    rig.executor.add_task("test.row_walls", 10.0, publish, priority=50)
