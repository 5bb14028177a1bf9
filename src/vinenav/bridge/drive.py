"""``vinenav drive``: the mission stack (localization, navigator, main tree) on a DDS robot.

::

    robot (Jackal / vinenav robot)                    this process
    /scan /odom /imu/data /gps/fix /tf_static  ──►  BusLink.pump ──► Bus ──► NavigationStack
    /cmd_vel  ◄── CommandGate (watchdog) ◄────────────────────────── Bus ◄── navigator
    /plan /goals /row_lines /row_walls /navigation_mode /bt/trace /end_of_mission
    /odometry/filtered, TF map→local (+ odom→base_link, map→odom with publish_tf)

The same :class:`~vinenav.mission.stack.NavigationStack` as in a mission, on the
same executor priorities, ticked on wall time (or ``/clock``) by a
:class:`~vinenav.bridge.pacing.PacedLoop`. It waits until every sensor it needs
(and the laser's TF) was heard once, then starts its clock at 0. It ends when the
main tree's end-of-mission condition fires (as ``vinenav run``), at the budget, on
:meth:`DriveSession.request_stop` (SIGTERM) or Ctrl-C: the tree is halted and a zero
``/cmd_vel`` is sent and waited for.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from vinenav.behaviors import END_OF_MISSION_TOPIC, SAFETY_STOP_TOPIC, SafetyStop
from vinenav.behaviors.waypoints import WaypointList, load_waypoints
from vinenav.bridge.codec import Codec
from vinenav.bridge.config import DriveSpec
from vinenav.bridge.pacing import PacedLoop, RateMonitor, SimTime, WallTime, wall_s
from vinenav.bridge.transport import BusLink, DdsTransport
from vinenav.bridge.watchdog import CommandGate, SensorWatchdog, Silence
from vinenav.bt.node import Status
from vinenav.core.bus import Bus
from vinenav.core.clock import Clock
from vinenav.core.errors import VinenavError
from vinenav.core.executor import Executor
from vinenav.core.geodesy import GeodeticPoint, geodetic_to_enu
from vinenav.core.messages import Bool, Header, LaserScan, String
from vinenav.core.tf import TfBuffer
from vinenav.io.config import ConfigError, load_yaml
from vinenav.mission.navigator_setup import row_navigator_config, turn_plan
from vinenav.mission.record import EndedBy
from vinenav.mission.runner import BT_TRACE_TOPIC, MODE_TOPIC, trace_json
from vinenav.mission.stack import NavigationStack

#: What the stack publishes for the robot side and viewers (besides /cmd_vel and TF).
STACK_TOPICS = (
    "/plan",
    "/goals",
    "/row_lines",
    "/row_lines_raw",
    "/row_walls",
    MODE_TOPIC,
    BT_TRACE_TOPIC,
    END_OF_MISSION_TOPIC,
    "/odometry/filtered",
    "/odometry/global",
)
#: Frames the stack computes; the robot's transforms into them are not taken.
OWN_FRAMES = ("base_link", "odom", "local")


class DriveError(VinenavError):
    """A drive that cannot start: missing waypoints, rows, a bad origin."""


@dataclass(frozen=True, slots=True)
class FieldPlan:
    """What the stack knows of the field: waypoints, the origin of ``map``, rows."""

    waypoints: WaypointList
    origin: GeodeticPoint
    rows: int
    window: dict[str, float]


def _origin(doc: Any, source: str) -> GeodeticPoint:
    try:
        o = doc["origin"]
        return GeodeticPoint(float(o["latitude"]), float(o["longitude"]), float(o["altitude"]))
    except (KeyError, TypeError, ValueError) as err:
        raise DriveError(f"{source}: origin: expected latitude, longitude, altitude") from err


def field_plan(spec: DriveSpec) -> FieldPlan:
    """Waypoints, origin, rows and the planner's grid of ``spec`` (see DriveSpec)."""
    cfg, mc = spec.bridge, spec.config
    if spec.waypoints_file is None:
        if spec.algorithm != "lidar":
            raise DriveError(f"--algorithm {spec.algorithm} needs --waypoints FILE")
        if spec.rows is None:
            raise DriveError("--rows N is needed without --waypoints")
        half = math.ceil(cfg.field_radius_m)
        origin, waypoints, rows = GeodeticPoint(0.0, 0.0, 0.0), WaypointList(()), spec.rows
        centre = (0.0, 0.0)
    else:
        waypoints = load_waypoints(spec.waypoints_file)
        try:
            doc = load_yaml(spec.waypoints_file)
        except ConfigError as err:
            raise DriveError(str(err)) from err
        origin = _origin(doc, spec.waypoints_file)
        rows_in_file = len({w.row for w in waypoints.waypoints})
        rows = spec.rows if spec.rows is not None else rows_in_file
        if rows > rows_in_file:
            raise DriveError(f"--rows {rows}: {spec.waypoints_file} has {rows_in_file} rows")
        # The rows to cover only: the baseline's mission ends at the last one's exit
        # (as mission.stack.mission_waypoints).
        targets = sorted({w.row for w in waypoints.waypoints})[:rows]
        waypoints = WaypointList(tuple(w for w in waypoints.waypoints if w.row in targets))
        enu = [
            geodetic_to_enu(
                origin, GeodeticPoint(w.latitude_deg, w.longitude_deg, origin.altitude_m)
            )
            for w in waypoints.waypoints
        ]
        first = enu[0]
        reach = max(math.hypot(e - first[0], n - first[1]) for e, n in enu)
        half = math.ceil(reach + cfg.field_margin_m)
        # The baseline's map is ENU at the origin; position agnostic's is odometry, with
        # the start at (0, 0) and the field in any direction (mission.stack.global_window).
        centre = first if spec.algorithm == "gnss" else (0.0, 0.0)
    fine = 2 * half <= mc.fine_grid_max_side_m
    window = {
        "width_m": 2.0 * half,
        "height_m": 2.0 * half,
        "origin_x_m": centre[0] - half,
        "origin_y_m": centre[1] - half,
        "resolution_m": mc.fine_resolution_m if fine else mc.coarse_resolution_m,
    }
    return FieldPlan(waypoints, origin, rows, window)


def watched_sensors(spec: DriveSpec) -> dict[str, float]:
    """The sensors the algorithm cannot drive without, with their silence timeouts."""
    cfg = spec.bridge
    out = {"/scan": cfg.scan_timeout_s, "/odom": cfg.odom_timeout_s, "/imu/data": cfg.imu_timeout_s}
    if spec.algorithm == "gnss":
        out["/gps/fix"] = cfg.gps_timeout_s
    return out


@dataclass
class DriveResult:
    """How a drive ended, and what it measured."""

    ended_by: EndedBy | None
    """None: stopped from outside (signal, Ctrl-C) before the mission ended."""
    error: str | None = None
    t_s: float = 0.0
    rows: int = 0
    row_ends: int = 0
    watchdog_stops: int = 0
    commands_held: int = 0
    commands_sent: int = 0
    zero_acknowledged: bool = False
    timing: list[dict[str, float | int | str]] = field(default_factory=list)


Log = Callable[[str], None]


class DriveSession:
    """One drive: wiring in ``__init__``, the loop in :meth:`run`."""

    def __init__(
        self,
        spec: DriveSpec,
        transport: DdsTransport,
        *,
        plan: FieldPlan | None = None,
        log: Log = print,
    ) -> None:
        self.spec = spec
        self.log = log
        self.plan = plan if plan is not None else field_plan(spec)
        self.clock = Clock()
        self.bus = Bus()
        self.tf = TfBuffer()
        self.executor = Executor(self.clock)
        self.source: WallTime | SimTime = (
            SimTime(transport.reader("/clock")) if spec.use_sim_time else WallTime()
        )
        self.link = BusLink(transport, Codec(self.source.time_base), self.bus, self.tf)
        navigator = row_navigator_config(spec.config, self.plan.window, spec.speed_mps)
        self.stack = NavigationStack(
            self.bus,
            self.tf,
            self.clock,
            algorithm=spec.algorithm,
            navigator=navigator,
            origin=self.plan.origin,
            waypoints=self.plan.waypoints,
            rows=self.plan.rows,
            config=spec.config,
            tree_file=spec.tree_file,
            # the turns as wide as the waypoints' row spacing; the headland is unknown
            turns=turn_plan(spec.config, None, navigator),
        )
        self.watchdog = SensorWatchdog(watched_sensors(spec))
        self.gate = CommandGate(lambda cmd: self.link.send("/cmd_vel", cmd), dry_run=spec.dry_run)
        sensors = ["/scan", "/odom", "/imu/data"]
        if spec.algorithm != "lidar":
            sensors.append("/gps/fix")
        self.link.receive(sensors)
        self._sensors = tuple(sensors)
        self._crowd_checked_s = -math.inf
        self.link.receive_tf(skip_children=OWN_FRAMES)
        self.link.on_receive = self._on_receive
        self.link.forward(STACK_TOPICS)
        own = ["local", *(("base_link", "odom") if spec.publish_tf else ())]
        self.link.forward_tf(own)
        self.bus.subscribe("/cmd_vel", self.gate.command)
        self._safety_stop: SafetyStop | None = None
        self.bus.subscribe(SAFETY_STOP_TOPIC, self._on_safety_stop)
        self.loop = PacedLoop(
            self.executor, self.clock, self.source, period_s=spec.bridge.loop_period_s
        )
        self.monitors = [
            RateMonitor(
                "controller", self.stack.navigator.config.controller_frequency, self.source
            ),
            RateMonitor("main_bt", spec.config.main_bt_rate_hz, self.source),
        ]
        self.ended_by: EndedBy | None = None
        self.error: str | None = None
        self._stop_requested = False
        self._was_inrow = True
        self._stops = 0

    # ------------------------------------------------------------------ control

    def _on_safety_stop(self, msg: String) -> None:
        self._safety_stop = SafetyStop.parse(msg)

    def _on_receive(self, topic: str, msg: object) -> None:
        header = getattr(msg, "header", None)
        stamp = header.stamp_s if isinstance(header, Header) else None
        self.watchdog.seen(topic, self.source.now_s(), stamp)

    def request_stop(self) -> None:
        """End the drive at the next pass of the loop (SIGTERM)."""
        self._stop_requested = True

    def _done(self) -> bool:
        return self._stop_requested or self.ended_by is not None

    # ------------------------------------------------------------------ start

    def _ready(self) -> bool:
        scan = self.bus.latest("/scan", LaserScan)
        return (
            self.source.ready
            and self.watchdog.ready
            and scan is not None
            and self.tf.can_transform("base_link", scan.header.frame_id)
        )

    def _missing(self) -> str:
        late = self.watchdog.late
        missing = [
            f"{s}"
            + (f" ({late[s.topic]} late: are the clocks synchronised?)" if s.topic in late else "")
            for s in self.watchdog.silent(0.0)
            if s.age_s is None
        ]
        if self.spec.use_sim_time and not self.source.ready:
            missing.append("/clock never heard")
        scan = self.bus.latest("/scan", LaserScan)
        if scan is not None and not self.tf.can_transform("base_link", scan.header.frame_id):
            missing.append(f"no TF base_link -> {scan.header.frame_id} (/tf_static)")
        return ", ".join(missing) or "nothing"

    def _wait_for_robot(self) -> bool:
        deadline = wall_s() + self.spec.bridge.start_timeout_s
        while not self._ready():
            if self._stop_requested or wall_s() > deadline:
                return False
            self.source.poll()
            self.link.pump()
            self.loop.sleep()
        return True

    def _attach(self) -> None:
        # Stack time 0 is now. The messages latched while waiting are stamped on the old
        # time base, later by the whole wait: a fix from before and one from after
        # would read as a few ms apart (the geofence saw a robot at rest run at the
        # fence). The stack starts with none; TF keeps its transforms, restamped.
        shift_s = self.source.restart()
        self.bus.forget_latest()
        self.tf.shift_stamps(-shift_s)
        self.watchdog.reset(0.0)
        self.stack.attach(self.executor)
        for monitor, priority in zip(self.monitors, (39, 49), strict=True):
            monitor.attach(self.executor, priority)
        self.executor.add_task(
            "drive.main_bt", self.spec.config.main_bt_rate_hz, self._tick, priority=50
        )

    # ------------------------------------------------------------------ loop

    def _tick(self, now_s: float) -> None:
        tree = self.stack.tree
        status = tree.tick()
        trace = tree.trace
        if trace and trace[-1].tick == tree.tick_count:
            self.bus.publish(BT_TRACE_TOPIC, String(trace_json(trace[-1])))
        inrow = bool(tree.blackboard.get("inrow", True))
        self.bus.publish(MODE_TOPIC, String("inrow" if inrow else "endrow"))
        if inrow != self._was_inrow:
            ends = int(tree.blackboard.get("row_ends", 0))
            self.log(f"drive: t {now_s:6.1f} s: {'inrow' if inrow else 'endrow'} (row ends {ends})")
            self._was_inrow = inrow
        end = self.bus.latest(END_OF_MISSION_TOPIC, Bool)
        if status is Status.FAILURE and end is not None and end.data:
            self.ended_by = EndedBy.MISSION_COMPLETE
        elif status is Status.FAILURE and self._safety_stop is not None:
            # The safety layer stopped the robot (behaviors.safety): the drive ends,
            # holding /cmd_vel at zero (_finish).
            stop = self._safety_stop
            self.ended_by = EndedBy(stop.reason)
            self.error = f"safety stop at {stop.node_path}: {stop.detail}"
        self._safety_stop = None

    def _check(self, now_s: float) -> None:
        silent = self.watchdog.silent(now_s)
        if isinstance(self.source, SimTime):
            age = self.source.wall_age_s()
            if age is not None and age > self.spec.bridge.clock_timeout_s:
                silent.append(Silence("/clock", age))
        if self.gate.set_closed(bool(silent)):
            if silent:
                self._stops += 1
                self.log(f"drive: t {now_s:6.1f} s: watchdog: {', '.join(map(str, silent))}: stop")
            else:
                self.log(f"drive: t {now_s:6.1f} s: watchdog: sensors back, resuming")
        budget = self.spec.timeout_s or self.spec.config.default_timeout_s
        if now_s >= budget and self.ended_by is None:
            self.ended_by = EndedBy.TIMEOUT
        period = self.spec.bridge.publisher_check_period_s
        if now_s - self._crowd_checked_s >= period and self.ended_by is None:
            self._crowd_checked_s = now_s
            self._check_crowd()

    def _check_crowd(self) -> None:
        """Stop when a sensor topic has more than one publisher: another robot (or a bag
        played) on this domain; whose scans and fixes are whose cannot be told apart,
        and two fixes metres apart read as a run (the geofence) or a jump."""
        crowded = [(t, n) for t in self._sensors if (n := self.link.publishers(t)) > 1]
        if crowded:
            topics = ", ".join(f"{t} ({n})" for t, n in crowded)
            self.ended_by = EndedBy.ERROR
            self.error = (
                f"more than one publisher on {topics}: another robot or a bag on DDS domain "
                f"{self.link.transport.domain_id}? Give each robot a domain (--domain-id)"
            )

    def run(self) -> DriveResult:
        """Wait for the robot, drive the mission, stop the robot; never raises on a
        failure during the run (it is in the result)."""
        try:
            if not self._wait_for_robot():
                if not self._stop_requested:
                    self.ended_by = EndedBy.ERROR
                    self.error = f"robot not heard: {self._missing()}"
                return self._finish(started=False)
            self._attach()
            self.log(f"drive: started ({'/clock' if self.spec.use_sim_time else 'wall time'})")
            self.loop.run(self._done, self.link.pump, self._check)
        except KeyboardInterrupt:
            self._stop_requested = True
        except Exception as err:  # the result carries it; the robot is stopped below
            self.ended_by = EndedBy.ERROR
            self.error = f"{type(err).__name__}: {err}"
        return self._finish(started=True)

    def _finish(self, *, started: bool) -> DriveResult:
        if started:
            try:
                self.stack.tree.halt()
            except Exception as err:
                self.error = self.error or f"halt: {type(err).__name__}: {err}"
        self.gate.stop()
        acked = self.spec.dry_run or self.link.flush(
            "/cmd_vel", self.spec.bridge.exit_ack_timeout_s
        )
        return DriveResult(
            ended_by=self.ended_by,
            error=self.error,
            t_s=self.clock.now_s,
            rows=self.plan.rows,
            row_ends=int(self.stack.tree.blackboard.get("row_ends", 0)),
            watchdog_stops=self._stops,
            commands_held=self.gate.held,
            commands_sent=self.gate.sent,
            zero_acknowledged=acked,
            timing=[m.summary() for m in self.monitors],
        )
