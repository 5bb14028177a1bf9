"""The mission runner: world + simulator + stack + main BT on one deterministic executor.

::

    priority  0  sim physics (50 Hz)          10  sim sensors
             20  localization (EKF, 50 Hz)    40  navigation server (NavBT + controller)
             50  main BT (10 Hz, §4.2.2)      90  probe: truth, estimate, mode, row lines

The mission ends when the main BT's end-of-mission condition fires (``/end_of_mission``
true), at the first collision, or when the sim-time budget runs out; the main tree
is then halted (which cancels the navigation goal) and a zero ``/cmd_vel`` stops the
robot. ``map → odom`` is the map EKF's for the baseline (GNSS fused) and a static
identity for position agnostic. Ground truth is read only by the probe, for the
:class:`RunRecord`; the stack sees only the bus and TF.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from vinenav.behaviors import END_OF_MISSION_TOPIC, main_tree_path
from vinenav.behaviors.waypoints import GnssWaypoint, WaypointList
from vinenav.bt.context import BtContext
from vinenav.bt.errors import TreeError
from vinenav.bt.loader import load_tree
from vinenav.bt.node import Status
from vinenav.bt.tree import BtTree
from vinenav.core.bus import Bus
from vinenav.core.clock import Clock
from vinenav.core.executor import Executor
from vinenav.core.geometry import Pose2D
from vinenav.core.messages import Bool, RowLines, String, Twist
from vinenav.core.tf import TfBuffer, TfError
from vinenav.io.config import load_config
from vinenav.io.recorder import Recorder
from vinenav.localization import Localization
from vinenav.mission.nodes import mission_registry
from vinenav.mission.record import (
    CollisionRecord,
    EndedBy,
    EndRowDetection,
    RowLineSamples,
    RunRecord,
)
from vinenav.mission.scenarios import TeleopWindow, start_config, teleop_plan
from vinenav.mission.spec import MissionError, MissionSpec
from vinenav.navigation import Navigator, NavigatorConfig
from vinenav.perception import PerceptionConfig
from vinenav.sim import DisturbanceWindow, SimConfig, Simulator
from vinenav.world import World, WorldConfig

NAV_FRAME = {"gnss": "map", "lidar": "local"}
MODE_TOPIC = "/navigation_mode"
_CHECK_PERIOD_S = 0.5
#: Consecutive deviating scans that end a row (§3.4.4); see mission_perception_config.
END_OF_ROW_DEVIATION_SCANS = 10


@dataclass(frozen=True, slots=True)
class Progress:
    """What the live display shows: sim time, row (of the mission), mode, rows done."""

    t_s: float
    row: int
    mode: str
    row_ends: int
    rows_target: int


ProgressCallback = Callable[[Progress], None]


@dataclass(frozen=True, slots=True)
class MissionResult:
    """A finished run: its record, the (true) world it ran in and its spec."""

    spec: MissionSpec
    world: World
    record: RunRecord


@dataclass
class _Probe:
    """Collects the RunRecord arrays at the probe rate."""

    t: list[float] = field(default_factory=list)
    truth: list[tuple[float, float, float]] = field(default_factory=list)
    est: list[tuple[float, float, float]] = field(default_factory=list)
    mode: list[str] = field(default_factory=list)
    detections: list[EndRowDetection] = field(default_factory=list)
    line_t: list[float] = field(default_factory=list)
    line_left: list[tuple[float, float]] = field(default_factory=list)
    line_right: list[tuple[float, float]] = field(default_factory=list)
    line_nav: list[tuple[float, float, float]] = field(default_factory=list)
    last_line_stamp_s: float | None = None
    was_inrow: bool = True


def load_mission_world(spec: MissionSpec) -> World:
    """The world of ``spec`` with the scenario's start applied; bad files raise."""
    cfg = WorldConfig() if spec.world_file is None else load_config(WorldConfig, spec.world_file)
    cfg = start_config(
        cfg,
        spec.scenario,
        offset_m=spec.misaligned_offset_m,
        footprint_width_m=SimConfig().robot.footprint_width_m,
    )
    return World.from_config(cfg)


#: m, 1/m: inflation of the planner's (global) costmap in the rows (docs/decisions.md).
ROW_INFLATION_RADIUS_M = 1.5
ROW_COST_SCALING_FACTOR = 3.0
#: rad: the end-row trajectory's last goal is reached within this heading error.
ROW_ENTRY_YAW_TOLERANCE_RAD = 0.1
#: m, added around the field in the planner's grid.
GLOBAL_MARGIN_M = 3.0


def _global_window(world: World, algorithm: str) -> dict[str, float]:
    """The planner's fixed grid: a square around the start that holds the whole field.

    Its half-side is the distance from the start to the farthest plant plus the
    headland, in any orientation: for position agnostic ``map`` is the odometry frame
    (the start at its origin, turned by the unknown row heading). Grids wider than
    64 m use 0.1 m cells to keep the planner's costmap updates cheap.
    """
    start = world.start_pose()
    centre = (0.0, 0.0) if algorithm == "lidar" else (start.x_m, start.y_m)
    c = world.circles
    reach = float(np.max(np.hypot(c[:, 0] - start.x_m, c[:, 1] - start.y_m) + c[:, 2]))
    half = math.ceil(reach + world.config.vineyard.headland_m + GLOBAL_MARGIN_M)
    return {
        "width_m": 2.0 * half,
        "height_m": 2.0 * half,
        "origin_x_m": centre[0] - half,
        "origin_y_m": centre[1] - half,
        "resolution_m": 0.05 if 2 * half <= 64 else 0.1,
    }


def _navigator_config(spec: MissionSpec, world: World) -> NavigatorConfig:
    """The navigator's parameters for the mission.

    The global costmap's inflation reaches the middle of the row, so the corridor's
    cost valley is its centre line and the planner's path (hence the robot) follows
    it; with the default radius the middle ±0.35 m costs nothing, and a path to an
    in-row goal runs straight and jogs sideways only at its end, which the robot —
    whose goal moves ahead with it — never reaches. The goal checker's heading
    tolerance is 0.1 rad (Nav2: 0.25): the robot enters the next row aligned, so the
    walls lie one on each side of it (a wall crossing the robot's heading inside the
    box filter cannot be clustered, §3.2.2). The planner's grid covers the field
    around the start (:func:`_global_window`).
    """
    cfg = NavigatorConfig()
    inflation = cfg.global_costmap.inflation_layer.model_copy(
        update={
            "inflation_radius_m": ROW_INFLATION_RADIUS_M,
            "cost_scaling_factor": ROW_COST_SCALING_FACTOR,
        }
    )
    checker = cfg.goal_checker.model_copy(
        update={"yaw_goal_tolerance": ROW_ENTRY_YAW_TOLERANCE_RAD}
    )
    window = _global_window(world, spec.algorithm)
    cfg = cfg.model_copy(
        update={
            "global_costmap": cfg.global_costmap.model_copy(
                update={"inflation_layer": inflation, **window}
            ),
            "goal_checker": checker,
        }
    )
    if spec.speed_mps is None:
        return cfg
    controller = cfg.controller.model_copy(update={"desired_linear_vel": spec.speed_mps})
    return cfg.model_copy(update={"controller": controller})


def _waypoints(world: World) -> WaypointList:
    return WaypointList(
        tuple(
            GnssWaypoint(w.row, w.kind, w.point.latitude_deg, w.point.longitude_deg)
            for w in world.mission_waypoints()
        )
    )


def _load_tree(spec: MissionSpec) -> BtTree:
    source = spec.tree_file or main_tree_path(spec.algorithm)
    return load_tree(source, mission_registry())


def _initial_blackboard(tree: BtTree, rows: int) -> None:
    bb = tree.blackboard
    for key, value in (
        ("rows", rows),
        ("row_ends", 0),
        ("inrow", True),
        ("clustering", True),
        ("settling", True),
        ("first_tf", True),
        ("gps_check", True),
        ("goal_reached", False),
    ):
        bb.set(key, value)


def mission_perception_config() -> PerceptionConfig:
    """The row-line pipeline as the main trees run it (docs/decisions.md).

    The §3.4.4 slope-deviation test must hold for ``END_OF_ROW_DEVIATION_SCANS``
    consecutive scans (1 s at 10 Hz): a robot pushed off its heading in the row
    (teleop, a misaligned start beside a wall) loses a wall for a few scans without
    being at the end of the row; the x_max test still ends a row on time.
    """
    default = PerceptionConfig()
    end = default.end_of_row.model_copy(
        update={"deviation_scans": END_OF_ROW_DEVIATION_SCANS, "missing_line_is_deviation": False}
    )
    return default.model_copy(update={"end_of_row": end})


def _pose_tuple(p: Pose2D) -> tuple[float, float, float]:
    return (p.x_m, p.y_m, p.yaw_rad)


class _Mission:
    """One run's wiring and loop (one object per :func:`run_mission` call)."""

    def __init__(self, spec: MissionSpec, world: World) -> None:
        self.spec = spec
        self.world = world
        n_rows = len(world.rows)
        self.rows = spec.rows if spec.rows is not None else n_rows
        if self.rows > n_rows:
            raise MissionError(f"--rows {self.rows}: the world {world.name!r} has {n_rows} rows")
        self.clock = Clock()
        self.bus = Bus()
        self.tf = TfBuffer()
        self.executor = Executor(self.clock)
        self.sim = Simulator(world, self.bus, self.tf, self.clock, seed=spec.seed)
        use_gnss = spec.algorithm == "gnss"
        self.localization = Localization(
            self.bus, self.tf, self.clock, use_gnss=use_gnss, origin=world.origin
        )
        if not use_gnss:
            self.tf.set_transform("map", "odom", Pose2D(), 0.0, static=True)
        self.navigator = Navigator(
            self.bus, self.tf, self.clock, _navigator_config(spec, world), global_frame="map"
        )
        try:
            self.tree = _load_tree(spec)
        except TreeError as err:
            raise MissionError(str(err)) from err
        _initial_blackboard(self.tree, self.rows)
        self.nav_frame = NAV_FRAME[spec.algorithm]
        self.probe = _Probe()
        self.ended_by: EndedBy | None = None
        self.error: str | None = None
        self.recorder: Recorder | None = None
        self.teleop: tuple[TeleopWindow, ...] = ()
        self._phase = 0
        self._phase_start_s = 0.0
        self._windows: list[DisturbanceWindow] = []
        if spec.scenario == "teleop":
            self.teleop = teleop_plan(spec.seed, 2 * self.rows - 1)

    # ------------------------------------------------------------------ wiring
    def attach(self) -> None:
        self.sim.attach(self.executor)
        self.localization.attach(self.executor)
        self.navigator.attach(self.executor)
        context = BtContext.of(
            self.clock,
            self.bus,
            self.tf,
            self.navigator,
            _waypoints(self.world),
            mission_perception_config(),
        )
        self.tree.setup(context)
        rate = self.spec.main_bt_rate_hz
        self.executor.add_task("mission.main_bt", rate, self._tick, priority=50)
        self.executor.add_task("mission.probe", rate, self._observe, priority=90)

    def _inrow(self) -> bool:
        return bool(self.tree.blackboard.get("inrow", True))

    def _tick(self, now_s: float) -> None:
        if self.ended_by is not None:
            return
        status = self.tree.tick()
        self.bus.publish(MODE_TOPIC, String("inrow" if self._inrow() else "endrow"))
        end = self.bus.latest(END_OF_MISSION_TOPIC, Bool)
        if status is Status.FAILURE and end is not None and end.data:
            self.ended_by = EndedBy.MISSION_COMPLETE

    def _observe(self, now_s: float) -> None:
        p = self.probe
        truth = self.sim.ground_truth
        inrow = self._inrow()
        try:
            est = _pose_tuple(self.tf.lookup("map", "base_link"))
        except TfError:
            est = (np.nan, np.nan, np.nan)
        p.t.append(now_s)
        p.truth.append(_pose_tuple(truth))
        if self.recorder is not None:
            self.recorder.write_ground_truth(now_s, truth, self.sim.true_twist)
        p.est.append(est)
        p.mode.append("inrow" if inrow else "endrow")
        if p.was_inrow and not inrow:
            p.detections.append(EndRowDetection(now_s, truth.x_m, truth.y_m))
        if p.was_inrow != inrow:
            self._phase += 1
            self._phase_start_s = now_s
        p.was_inrow = inrow
        self._schedule_teleop(now_s)
        lines = self.bus.latest("/row_lines", RowLines)
        if inrow and lines is not None and lines.header.stamp_s != p.last_line_stamp_s:
            p.last_line_stamp_s = lines.header.stamp_s
            try:
                robot_in_nav = self.tf.lookup(lines.header.frame_id, "base_link")
            except TfError:
                robot_in_nav = None
            # The TRUE pose of the navigation frame as the robot perceives it: the
            # lines were built from a scan placed by the estimated pose, so truth ∘
            # estimate⁻¹ maps navigation coordinates onto the true map.
            nav = None if robot_in_nav is None else truth.compose(robot_in_nav.inverse())
            if nav is not None and (lines.left is not None or lines.right is not None):
                p.line_t.append(lines.header.stamp_s)
                p.line_left.append(
                    (lines.left.m, lines.left.q_m) if lines.left is not None else (np.nan, np.nan)
                )
                p.line_right.append(
                    (lines.right.m, lines.right.q_m)
                    if lines.right is not None
                    else (np.nan, np.nan)
                )
                p.line_nav.append(_pose_tuple(nav))
        if self.sim.collisions and self.ended_by is None:
            self.ended_by = EndedBy.COLLISION

    def _schedule_teleop(self, now_s: float) -> None:
        for w in self.teleop:
            if w.phase != self._phase:
                continue
            start = self._phase_start_s + w.delay_s
            if any(abs(d.start_s - start) < 1e-9 for d in self._windows):
                continue
            self._windows.append(DisturbanceWindow(start, start + w.duration_s, w.twist))
            self.sim.set_disturbances(self._windows)

    # ------------------------------------------------------------------ loop
    def run(self, progress: ProgressCallback | None) -> None:
        timeout = self.spec.budget_s(self.rows, self.world.config.vineyard.row_length_m)
        try:
            while self.ended_by is None:
                if self.clock.now_s >= timeout - 1e-9:
                    self.ended_by = EndedBy.TIMEOUT
                    break
                self.executor.run_until(min(self.clock.now_s + _CHECK_PERIOD_S, timeout))
                if progress is not None:
                    progress(self._progress())
        except Exception as err:  # the record keeps the failure; the caller reports it
            self.ended_by = EndedBy.ERROR
            self.error = f"{type(err).__name__}: {err}"
        self._stop()

    def _progress(self) -> Progress:
        ends = int(self.tree.blackboard.get("row_ends", 0))
        inrow = self._inrow()
        row = min(self.rows, ends + 1) if inrow else min(self.rows, ends)
        return Progress(self.clock.now_s, row, "inrow" if inrow else "endrow", ends, self.rows)

    def _stop(self) -> None:
        try:
            self.tree.halt()
        except Exception as err:
            if self.error is None:
                self.error = f"halt: {type(err).__name__}: {err}"
        self.bus.publish("/cmd_vel", Twist())
        self.sim.stopped = True

    def record(self) -> RunRecord:
        p = self.probe
        n = len(p.t)
        k = len(p.line_t)
        return RunRecord(
            algorithm=self.spec.algorithm,
            scenario=self.spec.scenario,
            world=self.world.name,
            seed=self.spec.seed,
            rows_target=self.rows,
            t_s=np.asarray(p.t, dtype=np.float64),
            true_pose=np.asarray(p.truth, dtype=np.float64).reshape(n, 3),
            est_pose=np.asarray(p.est, dtype=np.float64).reshape(n, 3),
            mode=np.asarray(p.mode, dtype=np.str_).reshape(n),
            endrow_detections=tuple(p.detections),
            row_lines=RowLineSamples(
                np.asarray(p.line_t, dtype=np.float64),
                np.asarray(p.line_left, dtype=np.float64).reshape(k, 2),
                np.asarray(p.line_right, dtype=np.float64).reshape(k, 2),
                np.asarray(p.line_nav, dtype=np.float64).reshape(k, 3),
            ),
            collisions=tuple(CollisionRecord(c.t_s, c.x_m, c.y_m) for c in self.sim.collisions),
            ended_by=self.ended_by or EndedBy.ERROR,
            error=self.error,
        )


RunInfo = Callable[[RunRecord], Mapping[str, Any]]


def run_mission(
    spec: MissionSpec,
    *,
    progress: ProgressCallback | None = None,
    run_info: RunInfo | None = None,
) -> MissionResult:
    """Run one mission to its end; see the module docstring.

    With ``spec.record_dir`` the bus and TF are recorded to a rosbag2 directory, with
    the ground truth at each probe sample and, at the end, ``run_info(record)`` (the
    facts no topic carries) on ``/vinenav/run_info``.

    Raises :class:`MissionError` (or a ``ConfigError``/``TreeError``) for bad input
    before the run starts; failures during the run are in the record (``ended_by``).
    """
    world = load_mission_world(spec)
    mission = _Mission(spec, world)
    recorder = None
    if spec.record_dir is not None:
        recorder = Recorder(mission.bus, mission.tf, mission.clock, spec.record_dir)
        mission.recorder = recorder
    try:
        mission.attach()
        mission.run(progress)
        record = mission.record()
        if recorder is not None and run_info is not None:
            recorder.write_run_info(mission.clock.now_s, run_info(record))
    finally:
        if recorder is not None:
            recorder.close()
    return MissionResult(spec, world, record)
