"""The mission runner: runs a :class:`MissionStack` and its main BT to the mission's end.

::

    priority  0  sim physics (50 Hz)          10  sim sensors
             20  localization (EKF, 50 Hz)    40  navigation server (NavBT + controller)
             50  main BT (10 Hz, §4.2.2)      90  probe: truth, estimate, mode, row lines

The mission ends when the main BT's end-of-mission condition fires (``/end_of_mission``
true), when the main BT's safety layer published a stop on ``/safety_stop`` in that
tick (``lost_row``, ``geofence`` with the tree's FAILURE; ``blocked_row`` while
``GiveWayAction`` holds the robot: the run goes on with a zero command until the robot
is at rest, :mod:`vinenav.behaviors.safety`), when the main BT
returns FAILURE otherwise (an error naming the failing node),
at the first collision, when the operator stops the robot
(:mod:`~vinenav.mission.operator`: it left the field or entered a row out of
order; or it stood still for ``stall_timeout_s``: ``stalled``), or when the sim-time
budget runs out; the main tree is then halted (which cancels the navigation goal)
and a zero ``/cmd_vel`` stops the robot. The wiring is :mod:`~vinenav.mission.stack`,
the record's probe :mod:`~vinenav.mission.probe`, the rates and budget
:class:`MissionConfig`.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

from vinenav.behaviors import END_OF_MISSION_TOPIC, SAFETY_STOP_TOPIC, GiveWayAction, SafetyStop
from vinenav.bt.node import Status
from vinenav.bt.tree import BtTree, TickRecord
from vinenav.core.executor import TaskTime
from vinenav.core.messages import Bool, String, Twist
from vinenav.io.recorder import Recorder
from vinenav.mission.operator import OperatorWatch
from vinenav.mission.probe import RunProbe
from vinenav.mission.record import SAFETY_STOPS, CollisionRecord, EndedBy, RunRecord
from vinenav.mission.scenarios import TeleopWindow, teleop_plan
from vinenav.mission.spec import MissionError, MissionSpec
from vinenav.mission.stack import MissionStack, load_mission_world
from vinenav.sim import DisturbanceWindow, FaultRecord
from vinenav.world import World

MODE_TOPIC = "/navigation_mode"
#: The main tree's tick trace (§2.2.3 introspection), one String per tick that changed.
BT_TRACE_TOPIC = "/bt/trace"


def trace_json(record: TickRecord) -> str:
    """One tick of the trace as JSON: tick, sim time and ``[node path, from, to]`` changes.

    Published on ``/bt/trace`` (std_msgs/String) so a bag shows what the tree did;
    only when the topic has a listener (a recording run), since building it costs.
    """
    changes = [[c.node_path, c.previous.name, c.current.name] for c in record.changes]
    return json.dumps({"tick": record.tick, "t_s": record.t_s, "changes": changes})


def failing_node(tree: BtTree) -> str:
    """Where the main tree failed in the last tick: the leaves that turned FAILURE and
    gave a reason (:meth:`BtNode.fail_with`), in tick order, each with it; without
    one, the deepest leaf that failed last; the root's path if none did.

    Read from the tick trace: a failed root halts its children, so their statuses no
    longer tell which one failed. A fallback fails only when every child did, and most
    of its children are conditions that fail as part of the tree's plan (``IsInrow``
    in end-row mode): the leaves that say why are the ones a person needs
    (``…/EndRowNav (navigation aborted: goal is outside the costmap (error 304))``).
    """
    last = tree.trace[-1] if tree.trace else None
    if last is None or last.tick != tree.tick_count:
        return str(tree.root.name)
    failed = [c.node_path for c in last.changes if c.current is Status.FAILURE]
    if not failed:
        return str(tree.root.name)
    details = {n.node_path: n.failure_detail for n in tree.nodes if n.node_path in failed}
    said = [f"{p} ({details[p]})" for p in dict.fromkeys(failed) if details.get(p)]
    if said:
        return ", ".join(said)
    deepest = max(path.count("/") for path in failed)
    return [path for path in failed if path.count("/") == deepest][-1]  # the last to fail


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
    task_times: Mapping[str, TaskTime] = field(default_factory=dict)
    """Per executor task: calls and time, when the run was profiled (else empty)."""
    faults: tuple[FaultRecord, ...] = ()
    """The faults that happened (``spec.faults``; ground truth, for evaluation)."""
    fault_clearance_m: Mapping[int, float] = field(default_factory=dict)
    """Per ``person`` fault (index in ``faults``): the footprint's closest approach (m)."""
    give_way_waits_s: tuple[float, ...] = ()
    """Each wait of the main tree's ``GiveWayAction`` nodes behind an object in the
    row (s), in the order they ended; one still going at the end counts to then."""


class _Mission:
    """One run's loop (one object per :func:`run_mission` call)."""

    def __init__(self, spec: MissionSpec, world: World) -> None:
        self.spec = spec
        self.world = world
        n_rows = len(world.rows)
        self.rows = spec.rows if spec.rows is not None else n_rows
        if self.rows > n_rows:
            raise MissionError(f"--rows {self.rows}: the world {world.name!r} has {n_rows} rows")
        self.stack = MissionStack(spec, world, self.rows)
        self.clock = self.stack.clock
        self.bus = self.stack.bus
        self.sim = self.stack.sim
        self.tree = self.stack.tree
        self.probe = RunProbe()
        self.operator = OperatorWatch(world, self.rows)
        start = self.sim.ground_truth
        #: Where the robot last stood still from, and since when (x_m, y_m, t_s).
        self._stood = (start.x_m, start.y_m, 0.0)
        self.ended_by: EndedBy | None = None
        self.error: str | None = None
        self.recorder: Recorder | None = None
        self.teleop: tuple[TeleopWindow, ...] = ()
        self._stop_heard: tuple[float, SafetyStop] | None = None
        self._phase = 0
        self._phase_start_s = 0.0
        self._windows: list[DisturbanceWindow] = []
        if spec.scenario == "teleop":
            self.teleop = teleop_plan(spec.seed, 2 * self.rows - 1)

    # ------------------------------------------------------------------ wiring
    def attach(self) -> None:
        self.stack.attach()
        self.bus.subscribe(SAFETY_STOP_TOPIC, self._on_safety_stop)
        cfg = self.spec.config
        executor = self.stack.executor
        executor.add_task("mission.main_bt", cfg.main_bt_rate_hz, self._tick, priority=50)
        executor.add_task("mission.probe", cfg.probe_rate_hz, self._observe, priority=90)

    def _on_safety_stop(self, msg: String) -> None:
        stop = SafetyStop.parse(msg)
        if stop is not None:
            self._stop_heard = (self.clock.now_s, stop)

    def _safety_stop(self) -> SafetyStop | None:
        """The stop the safety layer published in this tick, if any."""
        heard = self._stop_heard
        return heard[1] if heard is not None and heard[0] == self.clock.now_s else None

    def _inrow(self) -> bool:
        return bool(self.tree.blackboard.get("inrow", True))

    def _tick(self, now_s: float) -> None:
        if self.ended_by is not None:
            return
        status = self.tree.tick()
        trace = self.tree.trace
        # The JSON is built only for a listener (a recorder): nobody else reads it.
        if (
            trace
            and trace[-1].tick == self.tree.tick_count
            and self.bus.has_listeners(BT_TRACE_TOPIC)
        ):
            self.bus.publish(BT_TRACE_TOPIC, String(trace_json(trace[-1])))
        self.bus.publish(MODE_TOPIC, String("inrow" if self._inrow() else "endrow"))
        stop = self._safety_stop()
        if status is not Status.FAILURE:
            if stop is not None:  # a node that holds the robot (RUNNING) and stops the run
                self.ended_by = EndedBy(stop.reason)
                self.error = f"safety stop at {stop.node_path}: {stop.detail}"
            return
        end = self.bus.latest(END_OF_MISSION_TOPIC, Bool)
        if end is not None and end.data:
            self.ended_by = EndedBy.MISSION_COMPLETE
        elif stop is not None:
            self.ended_by = EndedBy(stop.reason)
            self.error = f"safety stop at {stop.node_path}: {stop.detail}"
        else:
            self.ended_by = EndedBy.ERROR
            self.error = f"main tree returned FAILURE at {failing_node(self.tree)}"

    def _observe(self, now_s: float) -> None:
        truth = self.sim.ground_truth
        if self.recorder is not None:
            self.recorder.write_ground_truth(now_s, truth, self.sim.true_twist)
        if self.probe.sample(now_s, truth, self._inrow(), self.bus, self.stack.tf):
            self._phase += 1
            self._phase_start_s = now_s
        self._schedule_teleop(now_s)
        if self.sim.collisions and self.ended_by is None:
            self.ended_by = EndedBy.COLLISION
        stop = self.operator.check(truth.x_m, truth.y_m)
        if stop is not None and self.ended_by is None:
            self.ended_by = EndedBy(stop)
        self._watch_stall(now_s, truth.x_m, truth.y_m)

    def _watch_stall(self, now_s: float, x_m: float, y_m: float) -> None:
        """End the run (stalled) once the robot stayed within ``stall_distance_m`` of
        where it stood for ``stall_timeout_s``: a person at the field edge walks over."""
        cfg = self.spec.config
        x0, y0, t0 = self._stood
        if math.hypot(x_m - x0, y_m - y0) > cfg.stall_distance_m:
            self._stood = (x_m, y_m, now_s)
        elif now_s - t0 >= cfg.stall_timeout_s - 1e-9 and self.ended_by is None:
            self.ended_by = EndedBy.STALLED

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
        period_s = self.spec.config.check_period_s
        try:
            while self.ended_by is None:
                if self.clock.now_s >= timeout - 1e-9:
                    self.ended_by = EndedBy.TIMEOUT
                    break
                self.stack.executor.run_until(min(self.clock.now_s + period_s, timeout))
                if progress is not None:
                    progress(self._progress())
            if self.ended_by in SAFETY_STOPS:
                self._brake()
        except Exception as err:  # the record keeps the failure; the caller reports it
            self.ended_by = EndedBy.ERROR
            self.error = f"{type(err).__name__}: {err}"
        self._stop()

    def _progress(self) -> Progress:
        ends = int(self.tree.blackboard.get("row_ends", 0))
        inrow = self._inrow()
        row = min(self.rows, ends + 1) if inrow else min(self.rows, ends)
        return Progress(self.clock.now_s, row, "inrow" if inrow else "endrow", ends, self.rows)

    def _brake(self) -> None:
        """A safe end: the tree halted (its navigation goal cancelled, which stops the
        robot), then a zero ``/cmd_vel`` every 0.1 s, the simulator, localization and
        probe running on, until the robot is at rest (``brake_timeout_s`` at most)."""
        self.tree.halt()
        until = self.clock.now_s + self.spec.config.brake_timeout_s
        while self.clock.now_s < until - 1e-9:
            self.bus.publish("/cmd_vel", Twist())
            self.stack.executor.run_until(min(self.clock.now_s + 0.1, until))
            twist = self.sim.true_twist
            if abs(twist.linear_x_mps) < 1e-4 and abs(twist.angular_z_radps) < 1e-4:
                break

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
        t_s, true_pose, est_pose, mode = p.arrays()
        return RunRecord(
            algorithm=self.spec.algorithm,
            scenario=self.spec.scenario,
            world=self.world.name,
            seed=self.spec.seed,
            rows_target=self.rows,
            t_s=t_s,
            true_pose=true_pose,
            est_pose=est_pose,
            mode=mode,
            endrow_detections=tuple(p.detections),
            row_lines=p.row_lines(),
            collisions=tuple(CollisionRecord(c.t_s, c.x_m, c.y_m) for c in self.sim.collisions),
            ended_by=self.ended_by or EndedBy.ERROR,
            error=self.error,
            layout_seed=self.spec.layout_seed,
        )


RunInfo = Callable[[RunRecord], Mapping[str, Any]]
#: Called once with the wired stack before the first tick. A transport above the
#: mission (``vinenav.live``) taps its bus and TF there, and may add executor tasks
#: that only read: the run stays the same.
StackObserver = Callable[[MissionStack], None]


def run_mission(
    spec: MissionSpec,
    *,
    progress: ProgressCallback | None = None,
    run_info: RunInfo | None = None,
    task_timer: Callable[[], float] | None = None,
    observer: StackObserver | None = None,
) -> MissionResult:
    """Run one mission to its end; see the module docstring.

    With ``spec.record_dir`` the bus and TF are recorded to a rosbag2 directory, with
    the ground truth at each probe sample and, at the end, ``run_info(record)`` (the
    facts no topic carries) on ``/vinenav/run_info``.

    Raises :class:`MissionError` (or a ``ConfigError``/``TreeError``) for bad input
    before the run starts; failures during the run are in the record (``ended_by``).
    ``task_timer`` (seconds, injected: e.g. ``time.process_time``) times every executor
    task; the result's ``task_times`` then holds the measurements. ``observer`` (see
    :data:`StackObserver`) sees the stack once it is wired.
    """
    world = load_mission_world(spec)
    mission = _Mission(spec, world)
    recorder = None
    if spec.record_dir is not None:
        recorder = Recorder(mission.bus, mission.stack.tf, mission.clock, spec.record_dir)
        mission.recorder = recorder
    try:
        mission.attach()
        if task_timer is not None:
            mission.stack.executor.profile(task_timer)
        if observer is not None:
            observer(mission.stack)
        mission.run(progress)
        record = mission.record()
        if recorder is not None and run_info is not None:
            recorder.write_run_info(mission.clock.now_s, run_info(record))
    finally:
        if recorder is not None:
            recorder.close()
    times = mission.stack.executor.task_times() if task_timer is not None else {}
    injector = mission.sim.faults
    faults = () if injector is None else tuple(injector.log)
    clearance = {} if injector is None else dict(injector.person_clearance_m)
    waits: list[float] = []
    for node in mission.stack.tree.nodes:
        if isinstance(node, GiveWayAction):
            waits.extend(node.waits_s)
            if node.waiting:
                waits.append(node.wait_so_far_s(mission.clock.now_s))
    return MissionResult(spec, world, record, times, faults, clearance, tuple(waits))
