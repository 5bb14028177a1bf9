"""``vinenav goto``: drive the robot to one pose with a Nav2 NavigateToPose tree.

The world's simulator and Nav2's second navigator, nothing else: no localization
stack and no main BT. As in Nav2's own simulations with a perfect localizer, TF
``map → odom → base_link`` is the true pose (``tf_mode="ground_truth"``); the
costmaps see the world only through the LiDAR. The robot starts at the world's row
1 start; the simulator's battery publishes ``/battery_status``.

The run ends when the goal succeeds, aborts or is canceled, at the first collision
(the goal is canceled), or when the sim-time budget runs out. Its record has the
same arrays as a mission's (:class:`~vinenav.mission.record.RunRecord`, mode
``goto``) so the run files are written by the same writers; :func:`goto_metrics`
gives the small ``metrics.json`` of a goto.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import StrEnum
from pathlib import Path as FsPath
from typing import Any

import numpy as np

from vinenav.core.bus import Bus
from vinenav.core.clock import Clock
from vinenav.core.errors import VinenavError
from vinenav.core.executor import Executor
from vinenav.core.geometry import Pose2D
from vinenav.core.messages import Header, PoseStamped
from vinenav.core.tf import TfBuffer
from vinenav.mission.record import CollisionRecord, RunRecord
from vinenav.navigation import DEFAULT_NAV_TO_POSE_TREE, GoalStatus, Navigator, NavigatorConfig
from vinenav.navigation.action import GoalHandle
from vinenav.sim.battery import Battery
from vinenav.sim.config import SimConfig, resolve_sim_config
from vinenav.sim.simulator import Simulator
from vinenav.world import World

#: Probe rate of the trajectory (Hz), as the missions' (§4.2.2).
PROBE_RATE_HZ = 10.0
#: Sim-time budget: this many seconds per metre of straight distance, at least the minimum.
TIMEOUT_S_PER_M = 10.0
MIN_TIMEOUT_S = 60.0


class GotoOutcome(StrEnum):
    """How a goto ended."""

    SUCCEEDED = "succeeded"
    """The navigator reached the pose."""
    ABORTED = "aborted"
    """The tree failed; ``error_code`` says which server and why."""
    COLLISION = "collision"
    """The robot touched a plant, post, trunk or obstacle (the goal was canceled)."""
    TIMEOUT = "timeout"
    """The sim-time budget ran out (the goal was canceled)."""


@dataclass(frozen=True, slots=True)
class GotoResult:
    """One goto: the record of the run and what the navigator said."""

    record: RunRecord
    world: World
    goal: Pose2D
    tree: str
    outcome: GotoOutcome
    error_code: int
    error_msg: str
    number_of_recoveries: int
    battery_percentage: float


def goto_goal(world: World, x_m: float, y_m: float, yaw_deg: float | None) -> Pose2D:
    """The goal pose in ``map``; without a yaw, facing away from the start.

    Raises VinenavError for a goal outside the world's bounds.
    """
    xmin, ymin, xmax, ymax = world.bounds()
    if not (xmin <= x_m <= xmax and ymin <= y_m <= ymax):
        raise VinenavError(
            f"goal ({x_m:g}, {y_m:g}) is outside the world "
            f"(x {xmin:.1f}..{xmax:.1f}, y {ymin:.1f}..{ymax:.1f} m)"
        )
    if yaw_deg is None:
        start = world.start_pose()
        yaw_rad = math.atan2(y_m - start.y_m, x_m - start.x_m)
    else:
        yaw_rad = math.radians(yaw_deg)
    return Pose2D(x_m, y_m, yaw_rad)


def run_goto(
    world: World,
    goal: Pose2D,
    *,
    tree: str | None = None,
    timeout_s: float | None = None,
    seed: int = 0,
    nav_config: NavigatorConfig | None = None,
) -> GotoResult:
    """Drive from the world's start to ``goal`` with ``tree`` (None: Nav2's default).

    Raises NavigatorRequestError (a VinenavError) when the tree does not load.
    """
    clock, bus, tf = Clock(), Bus(), TfBuffer()
    executor = Executor(clock)
    sim = Simulator(
        world,
        bus,
        tf,
        clock,
        config=resolve_sim_config(SimConfig(), world.config),
        seed=seed,
        tf_mode="ground_truth",
    )
    config = nav_config or NavigatorConfig().with_global_bounds(world.bounds())
    navigator = Navigator(bus, tf, clock, config, global_frame="map")
    battery = Battery(sim, bus)
    sim.attach(executor)
    battery.attach(executor)
    navigator.attach(executor)
    samples: list[tuple[float, float, float, float]] = []

    def probe(now_s: float) -> None:
        gt = sim.ground_truth
        samples.append((now_s, gt.x_m, gt.y_m, gt.yaw_rad))

    executor.add_task("goto.probe", PROBE_RATE_HZ, probe, priority=90)
    executor.run_for(0.2)  # first scans in the costmaps, as a robot that just woke up
    start = sim.ground_truth
    if timeout_s is None:
        timeout_s = max(MIN_TIMEOUT_S, TIMEOUT_S_PER_M * start.distance_to(goal))
    handle = navigator.navigate_to_pose(PoseStamped(Header(clock.now_s, "map"), goal), tree)
    deadline_s = clock.now_s + timeout_s
    executor.spin_until(
        lambda: handle.done or bool(sim.collisions), timeout_s=deadline_s - clock.now_s
    )
    label = _tree_label(tree, config)
    outcome = _outcome(handle, bool(sim.collisions))
    if not handle.done:
        handle.cancel()
    sim.stopped = True
    result = handle.result
    record = _record(samples, sim, label)
    return GotoResult(
        record=record,
        world=world,
        goal=goal,
        tree=label,
        outcome=outcome,
        error_code=result.error_code if result is not None else 0,
        error_msg=result.error_msg if result is not None else "",
        number_of_recoveries=navigator.core.number_of_recoveries,
        battery_percentage=battery.percentage,
    )


def _tree_label(tree: str | None, config: NavigatorConfig) -> str:
    """The tree's file name without ``.xml`` (``xml`` for XML text)."""
    if tree is None:
        return FsPath(config.default_nav_to_pose_bt_xml or DEFAULT_NAV_TO_POSE_TREE).stem
    return "xml" if "<" in tree else FsPath(tree).stem


def _outcome(handle: GoalHandle, collided: bool) -> GotoOutcome:
    if collided:
        return GotoOutcome.COLLISION
    if handle.status is GoalStatus.SUCCEEDED:
        return GotoOutcome.SUCCEEDED
    if handle.done:
        return GotoOutcome.ABORTED
    return GotoOutcome.TIMEOUT


def _record(
    samples: list[tuple[float, float, float, float]], sim: Simulator, tree: str
) -> RunRecord:
    data = np.array(samples, dtype=np.float64).reshape(-1, 4)
    n = len(data)
    return RunRecord(
        algorithm="goto",
        scenario=tree,
        world=sim.world.name,
        seed=0,
        rows_target=1,
        t_s=data[:, 0].copy(),
        true_pose=data[:, 1:4].copy(),
        est_pose=data[:, 1:4].copy(),  # TF is the true pose
        mode=np.full(n, "goto"),
        collisions=tuple(CollisionRecord(c.t_s, c.x_m, c.y_m) for c in sim.collisions),
    )


def path_length_m(xy: np.ndarray) -> float:
    """Length of the polyline ``xy`` (N, 2), m."""
    if len(xy) < 2:
        return 0.0
    d = np.diff(xy, axis=0)
    return float(np.hypot(d[:, 0], d[:, 1]).sum())


def goto_metrics(result: GotoResult) -> dict[str, Any]:
    """The ``metrics.json`` of a goto: result, time, path, collisions, goal error."""
    record = result.record
    end = record.true_pose[-1] if len(record) else np.full(3, np.nan)
    goal = result.goal
    yaw_error = math.remainder(float(end[2]) - goal.yaw_rad, math.tau)
    return {
        "command": "goto",
        "result": result.outcome.value,
        "success": result.outcome is GotoOutcome.SUCCEEDED,
        "error_code": result.error_code,
        "error_msg": result.error_msg,
        "tree": result.tree,
        "world": record.world,
        "goal": {"x_m": goal.x_m, "y_m": goal.y_m, "yaw_rad": goal.yaw_rad},
        "time_s": record.mission_time_s,
        "path_length_m": path_length_m(record.true_pose[:, :2]),
        "collisions": len(record.collisions),
        "final_distance_to_goal_m": math.hypot(float(end[0]) - goal.x_m, float(end[1]) - goal.y_m),
        "final_yaw_error_rad": abs(yaw_error),
        "number_of_recoveries": result.number_of_recoveries,
        "battery_percentage": result.battery_percentage,
    }
