"""The mission's stack: sim + localization + navigator + main BT on one executor.

:class:`NavigationStack` is the part that runs on a robot (localization, navigator,
main tree: everything but the simulator); :class:`MissionStack` wires, for one
:class:`MissionSpec`, the simulator (priorities 0/10) and the navigation stack: the
localization (20), the navigation server (40) and the main tree, with the
parameters of :class:`~vinenav.mission.config.MissionConfig` applied to the
components' defaults (docs/decisions.md, "The thesis mission"). ``map → odom`` is the
map EKF's for the baseline (GNSS fused) and a static identity for position agnostic
and hybrid (which uses GNSS only to end rows).
"""

from __future__ import annotations

import math

import numpy as np

from vinenav.behaviors import main_tree_path
from vinenav.behaviors.geofence import OutlinePoints
from vinenav.behaviors.turns import TurnPlan
from vinenav.behaviors.waypoints import (
    GnssWaypoint,
    WaypointList,
    load_waypoints,
    waypoints_enu,
)
from vinenav.bt.context import BtContext
from vinenav.bt.errors import TreeError
from vinenav.bt.loader import load_tree
from vinenav.bt.tree import BtTree
from vinenav.core.bus import Bus
from vinenav.core.clock import Clock
from vinenav.core.executor import Executor
from vinenav.core.geodesy import GeodeticPoint
from vinenav.core.geometry import Pose2D
from vinenav.core.tf import TfBuffer
from vinenav.io.config import load_config
from vinenav.localization import Localization
from vinenav.mission.config import MissionConfig
from vinenav.mission.navigator_setup import (
    mission_perception_config,
    row_navigator_config,
    turn_plan,
)
from vinenav.mission.nodes import mission_registry
from vinenav.mission.safety import field_headland_m, safety_keys
from vinenav.mission.scenarios import degraded_gnss, start_config
from vinenav.mission.spec import MissionError, MissionSpec
from vinenav.navigation import Navigator, NavigatorConfig
from vinenav.sim import FaultInjector, SimConfig, Simulator, draw_fault_plan, resolve_sim_config
from vinenav.world import World, WorldConfig

#: Algorithm → the frame its main tree navigates in.
NAV_FRAME = {"gnss": "map", "lidar": "local", "hybrid": "local"}


def load_mission_world(spec: MissionSpec) -> World:
    """The world of ``spec``: its layout seed and the scenario's start applied; bad files raise."""
    cfg = WorldConfig() if spec.world_file is None else load_config(WorldConfig, spec.world_file)
    if spec.layout_seed is not None:
        cfg = cfg.model_copy(update={"seed": spec.layout_seed})
    cfg = start_config(
        cfg,
        spec.scenario,
        offset_m=spec.misaligned_offset_m,
        footprint_width_m=SimConfig().robot.footprint_width_m,
    )
    return World.from_config(cfg)


def global_window(world: World, algorithm: str, config: MissionConfig) -> dict[str, float]:
    """The planner's fixed grid: a square around the start that holds the whole field.

    Sized from the mission's own inputs, never from the true plants: the waypoint
    plan of every row of the field (:func:`mission_waypoints`, the row ends the user
    gives) and the headland.
    Its half-side is the distance from the start row's entry (the plan's first
    waypoint) to the farthest waypoint, plus the headland the turns use and
    ``global_margin_m`` (the walls half a row beyond the outer rows' centre lines,
    the robot's start inside its row), in any orientation: for position agnostic
    ``map`` is the odometry frame (the start at its origin, turned by the row
    heading the stack does not know). Grids wider than ``fine_grid_max_side_m`` use
    ``coarse_resolution_m`` cells to keep the planner's costmap updates cheap.

    That odometry frame drifts (no GNSS in it: 192 m after 700 m of a ``hard``
    trial), so there the grid recentres on the robot when its estimate comes within
    ``global_margin_m`` of an edge: a robot whose estimate is right stays within the
    field and its headland, that far from every edge, and never moves the grid
    (docs/decisions.md, "A planner grid that follows a drifting frame").
    """
    plan = waypoints_enu(mission_waypoints(world, len(world.rows)), world.origin)
    start = plan[0]
    centre = (float(start[0]), float(start[1])) if NAV_FRAME[algorithm] == "map" else (0.0, 0.0)
    reach = float(np.max(np.hypot(plan[:, 0] - start[0], plan[:, 1] - start[1])))
    half = math.ceil(reach + world.config.vineyard.headland_m + config.global_margin_m)
    fine = 2 * half <= config.fine_grid_max_side_m
    drifts = NAV_FRAME[algorithm] != "map"
    return {
        "width_m": 2.0 * half,
        "height_m": 2.0 * half,
        "origin_x_m": centre[0] - half,
        "origin_y_m": centre[1] - half,
        "resolution_m": config.fine_resolution_m if fine else config.coarse_resolution_m,
        "recentre_within_m": config.global_margin_m if drifts else 0.0,
    }


def navigator_config(spec: MissionSpec, world: World) -> NavigatorConfig:
    """The navigator's parameters for the mission: :func:`row_navigator_config` with
    the planner's grid over the field around the start (:func:`global_window`)."""
    window = global_window(world, spec.algorithm, spec.config)
    return row_navigator_config(spec.config, window, spec.speed_mps)


def mission_waypoints(world: World, rows: int) -> WaypointList:
    """The mission's plan: the entries and exits of its ``rows`` rows, in mission order.

    The GPSChecker's waypoint service. The order is :meth:`World.mission_order` (the
    world file's ``start.row`` first, then the rows of its serpentine), so a start in
    the left-most row plans rows N, N−1, … and the trees' ``first_turn="auto"`` turns
    right first. Only the first ``rows`` rows of that order, as the user's waypoints
    file would hold: the baseline's mission ends at the last target row's exit, not
    after turning into the next row.
    """
    by_row: dict[int, list[GnssWaypoint]] = {}
    for w in world.mission_waypoints():
        by_row.setdefault(w.row, []).append(
            GnssWaypoint(w.row, w.kind, w.point.latitude_deg, w.point.longitude_deg)
        )
    order = world.mission_order()[:rows]
    return WaypointList(tuple(w for row in order for w in by_row[row]))


def plan_waypoints(spec: MissionSpec, world: World, rows: int) -> WaypointList:
    """The plan the stack gets: ``spec.waypoints_file`` (its first ``rows`` rows, in the
    file's order) or the world's own (:func:`mission_waypoints`); a bad file raises."""
    if spec.waypoints_file is None:
        return mission_waypoints(world, rows)
    plan = load_waypoints(spec.waypoints_file)
    targets: list[int] = []
    for w in plan.waypoints:
        if w.row not in targets:
            targets.append(w.row)
    if rows > len(targets):
        raise MissionError(f"--rows {rows}: {spec.waypoints_file} has {len(targets)} rows")
    keep = set(targets[:rows])
    return WaypointList(tuple(w for w in plan.waypoints if w.row in keep))


def load_main_tree(algorithm: str, tree_file: str | None = None) -> BtTree:
    """The main tree: ``tree_file``, or the packaged tree of ``algorithm``; bad XML raises."""
    source = tree_file or main_tree_path(algorithm)
    try:
        return load_tree(source, mission_registry())
    except TreeError as err:
        raise MissionError(str(err)) from err


def initial_blackboard(
    tree: BtTree, rows: int, safety: dict[str, float | bool] | None = None
) -> None:
    """The keys every main tree reads before any node writes them (see the XML headers).

    ``safety``: :func:`safety_keys` (None: those of the default config without a plan
    or a world — the fallbacks).
    """
    bb = tree.blackboard
    keys = safety or safety_keys(MissionConfig(), WaypointList(()), None)
    for key, limit in keys.items():
        bb.set(key, limit)
    for key, value in (
        ("rows", rows),
        ("row_ends", 0),
        ("inrow", True),
        ("clustering", True),
        ("settling", True),
        ("first_tf", True),
        ("gps_check", True),
        ("goal_reached", False),
        ("rows_done", False),
        ("lidar_end", True),
    ):
        bb.set(key, value)


def sim_config(spec: MissionSpec, world: World) -> SimConfig:
    """The simulator's final config: defaults, the world file's keys, then the scenario's.

    ``gnss_degraded`` replaces the receiver's canopy model after the world file's
    ``gnss:`` keys are applied, so a world file (even one that spells out the
    defaults, like the packaged ``thesis.yaml``) cannot cancel the scenario.
    """
    cfg = resolve_sim_config(SimConfig(), world.config)
    if spec.scenario != "gnss_degraded":
        return cfg
    gnss = degraded_gnss(cfg.gnss, spec.seed, spec.config.gnss_degraded)
    return cfg.model_copy(update={"gnss": gnss})


def fault_injector(
    spec: MissionSpec, world: World, rows: int, sim_cfg: SimConfig
) -> FaultInjector | None:
    """The run's faults (``spec.faults``) planned over its ``rows`` mission rows, or None."""
    if not spec.faults:
        return None
    order = world.mission_order()[:rows]
    lengths = [world.row(i).length_m for i in order]
    plan = draw_fault_plan(spec.faults, spec.config.faults, lengths, spec.seed)
    robot = sim_cfg.robot
    return FaultInjector(
        world,
        plan,
        spec.config.faults,
        mission_rows=order,
        seed=spec.seed,
        footprint_length_m=robot.footprint_length_m,
        footprint_width_m=robot.footprint_width_m,
    )


class NavigationStack:
    """The stack without a simulator: localization, navigator and main tree.

    What runs on the robot's side of the bus, fed by the simulator in a mission or
    by a transport (``vinenav.bridge``) on a real robot. ``map → odom`` is the map
    EKF's when GNSS is fused (the baseline), else a static identity. ``origin`` is
    the geodetic point of ``map`` (0, 0); ``waypoints`` the GPSChecker's service and
    the plan the safety layer's limits come from, with ``headland_m`` (the field's,
    None when unknown; :func:`safety_keys`).
    """

    def __init__(
        self,
        bus: Bus,
        tf: TfBuffer,
        clock: Clock,
        *,
        algorithm: str,
        navigator: NavigatorConfig,
        origin: GeodeticPoint,
        waypoints: WaypointList,
        rows: int,
        config: MissionConfig,
        tree_file: str | None = None,
        turns: TurnPlan | None = None,
        headland_m: float | None = None,
        outline: OutlinePoints | None = None,
    ) -> None:
        self.bus = bus
        self.outline = outline
        self.turns = turns
        self.tf = tf
        self.clock = clock
        self.waypoints = waypoints
        self.config = config
        self.nav_frame = NAV_FRAME[algorithm]
        use_gnss = self.nav_frame == "map"
        self.localization = Localization(bus, tf, clock, use_gnss=use_gnss, origin=origin)
        if not use_gnss:
            tf.set_transform("map", "odom", Pose2D(), 0.0, static=True)
        self.navigator = Navigator(bus, tf, clock, navigator, global_frame="map")
        self.tree = load_main_tree(algorithm, tree_file)
        self.safety = safety_keys(config, waypoints, headland_m, outline)
        initial_blackboard(self.tree, rows, self.safety)

    def attach(self, executor: Executor) -> None:
        """Register the localization and navigator tasks; set the main tree up."""
        self.localization.attach(executor)
        self.navigator.attach(executor)
        context = BtContext.of(
            self.clock,
            self.bus,
            self.tf,
            self.navigator,
            self.waypoints,
            mission_perception_config(self.config),
            *((self.turns,) if self.turns is not None else ()),
            *((self.outline,) if self.outline is not None else ()),
        )
        self.tree.setup(context)


class MissionStack:
    """One run's components, wired on one executor (see the module docstring)."""

    def __init__(self, spec: MissionSpec, world: World, rows: int) -> None:
        self.spec = spec
        self.world = world
        self.rows = rows
        self.clock = Clock()
        self.bus = Bus()
        self.tf = TfBuffer()
        self.executor = Executor(self.clock)
        sim_cfg = sim_config(spec, world)
        self.sim = Simulator(
            world,
            self.bus,
            self.tf,
            self.clock,
            config=sim_cfg,
            seed=spec.seed,
            faults=fault_injector(spec, world, rows, sim_cfg),
        )
        navigator = navigator_config(spec, world)
        self.stack = NavigationStack(
            self.bus,
            self.tf,
            self.clock,
            algorithm=spec.algorithm,
            navigator=navigator,
            origin=world.origin,
            waypoints=plan_waypoints(spec, world, rows),
            rows=rows,
            config=spec.config,
            tree_file=spec.tree_file,
            turns=turn_plan(spec.config, world.config.vineyard.headland_m, navigator),
            headland_m=field_headland_m(world),
            outline=OutlinePoints.of_rows(world.outline_rows()),
        )
        self.nav_frame = self.stack.nav_frame
        self.localization = self.stack.localization
        self.navigator = self.stack.navigator
        self.tree = self.stack.tree

    def attach(self) -> None:
        """Register the sim, localization and navigator tasks; set the main tree up."""
        self.sim.attach(self.executor)
        self.stack.attach(self.executor)
