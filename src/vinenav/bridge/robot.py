"""``vinenav robot``: the simulator as a ROS 2 robot on DDS (the hardware-in-the-loop rig).

::

    Simulator ──► Bus ──► /scan /odom /imu/data /gps/fix, /tf_static (base_link→laser), /clock
    Simulator ◄── Bus ◄── /cmd_vel            (older than cmd_timeout_s: brake to rest)
    RunProbe  ◄── Bus ◄── /navigation_mode /end_of_mission   (the record, ground truth)

The simulator runs on wall time × ``time_scale`` (``PacedLoop``); its stamps are
the system time at start plus sim time, and ``/clock`` carries the same time, as
Gazebo does (at a scale other than 1 the stack must follow ``/clock``). The robot
never sees the stack's internals: it records what a test rig can, the ground
truth at 10 Hz and the mode the stack announces, from the first ``/cmd_vel`` (the
robot still at its start pose) until ``/end_of_mission``, into a
:class:`~vinenav.mission.record.RunRecord` (no estimate: NaN) that the thesis'
metrics read.
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from vinenav.behaviors import END_OF_MISSION_TOPIC
from vinenav.bridge.codec import Codec
from vinenav.bridge.config import RobotSpec
from vinenav.bridge.pacing import PacedLoop, WallTime
from vinenav.bridge.transport import BusLink, DdsTransport
from vinenav.core.bus import Bus
from vinenav.core.clock import Clock
from vinenav.core.errors import VinenavError
from vinenav.core.executor import Executor
from vinenav.core.messages import Bool, String, Twist
from vinenav.core.tf import TfBuffer
from vinenav.io.config import load_config
from vinenav.mission.probe import RunProbe
from vinenav.mission.record import CollisionRecord, EndedBy, RunRecord
from vinenav.mission.runner import MODE_TOPIC
from vinenav.sim import SimConfig, Simulator, resolve_sim_config
from vinenav.world import World, WorldConfig

SENSOR_TOPICS = ("/scan", "/odom", "/imu/data", "/gps/fix")
#: At rest: below 1 cm/s and 0.01 rad/s (Nav2's IsStopped velocity threshold).
STOPPED_MPS = 0.01
STOPPED_RADPS = 0.01


class RobotError(VinenavError):
    """A robot that cannot start (rows beyond the world)."""


@dataclass(frozen=True, slots=True)
class StopEvent:
    """The robot came to rest after moving (sim time)."""

    t_s: float
    after_last_motion_command_s: float
    """From the last non-zero ``/cmd_vel`` received to rest (speeds below STOPPED_*)."""
    command_zeroed_after_s: float | None
    """From that command to the first physics step that applied zero (a zero command
    received, or the command timeout); None if it never did."""
    by: str
    """``zero command`` (the stack said stop) or ``command timeout`` (the robot's watchdog)."""


@dataclass
class CommandLog:
    """What arrived on ``/cmd_vel``, and each time the robot came to rest (sim time)."""

    count: int = 0
    last_t_s: float | None = None
    last: Twist = field(default_factory=Twist)
    last_motion_t_s: float | None = None
    zeroed_t_s: float | None = None
    moving: bool = False
    stops: list[StopEvent] = field(default_factory=list)

    def received(self, t_s: float, cmd: Twist) -> None:
        """A command arrived at ``t_s``."""
        self.count += 1
        self.last_t_s, self.last = t_s, cmd
        if cmd != Twist():
            self.last_motion_t_s = t_s
            self.zeroed_t_s = None

    def observe(self, t_s: float, twist: Twist, applied: Twist) -> None:
        """The physics state at ``t_s``: true ``twist`` and the command ``applied``."""
        if applied == Twist() and self.zeroed_t_s is None and self.last_motion_t_s is not None:
            self.zeroed_t_s = t_s
        moving = abs(twist.linear_x_mps) > STOPPED_MPS or abs(twist.angular_z_radps) > STOPPED_RADPS
        if self.moving and not moving and self.last_motion_t_s is not None:
            zeroed = None if self.zeroed_t_s is None else self.zeroed_t_s - self.last_motion_t_s
            by = "zero command" if self.last == Twist() else "command timeout"
            self.stops.append(StopEvent(t_s, t_s - self.last_motion_t_s, zeroed, by))
        self.moving = moving


@dataclass
class RobotResult:
    """The run as the robot saw it."""

    world: World
    record: RunRecord
    commands: CommandLog
    end_of_mission_t_s: float | None
    t_s: float
    extras: dict[str, Any] = field(default_factory=dict)


class RobotSession:
    """The simulated robot, its DDS link and its probe."""

    def __init__(
        self, spec: RobotSpec, transport: DdsTransport, *, log: Callable[[str], None] = print
    ) -> None:
        self.spec = spec
        self.log = log
        cfg = (
            WorldConfig() if spec.world_file is None else load_config(WorldConfig, spec.world_file)
        )
        self.world = World.from_config(cfg)
        self.rows = spec.rows if spec.rows is not None else len(self.world.rows)
        if self.rows > len(self.world.rows):
            raise RobotError(f"--rows {self.rows}: the world has {len(self.world.rows)} rows")
        self.clock = Clock()
        self.bus = Bus()
        self.tf = TfBuffer()
        self.executor = Executor(self.clock)
        sim_config = resolve_sim_config(SimConfig(), cfg)  # the world file's lidar/gnss keys
        self.sim = Simulator(
            self.world, self.bus, self.tf, self.clock, config=sim_config, seed=spec.seed
        )
        self.source = WallTime(spec.time_scale)
        self.codec = Codec(self.source.time_base)
        self.link = BusLink(transport, self.codec, self.bus, self.tf)
        self.link.forward(SENSOR_TOPICS)
        self.link.receive(("/cmd_vel", MODE_TOPIC, END_OF_MISSION_TOPIC))
        self.link.on_receive = self._on_receive
        self.probe = RunProbe()
        self.commands = CommandLog()
        self.start_t_s: float | None = None
        self.end_t_s: float | None = None
        self._stop_requested = False
        self.loop = PacedLoop(
            self.executor, self.clock, self.source, period_s=spec.bridge.loop_period_s
        )

    def request_stop(self) -> None:
        """End at the next pass of the loop (SIGTERM)."""
        self._stop_requested = True

    def _on_receive(self, topic: str, msg: object) -> None:
        if topic == "/cmd_vel" and isinstance(msg, Twist):
            self.commands.received(self.clock.now_s, msg)
            if self.start_t_s is None:  # the mission starts here, from the start pose
                self.start_t_s = self.clock.now_s
                self._observe(self.clock.now_s)
        elif (
            topic == END_OF_MISSION_TOPIC
            and isinstance(msg, Bool)
            and msg.data
            and self.end_t_s is None
        ):
            self.end_t_s = self.clock.now_s
            self.log(f"robot: t {self.clock.now_s:6.1f} s: /end_of_mission")

    def _publish_clock(self, now_s: float) -> None:
        self.link.write_sample("/clock", self.codec.clock(now_s))

    def _track_motion(self, now_s: float) -> None:
        applied = Twist() if self.sim.stopped else self.sim.command_at(now_s)
        self.commands.observe(now_s, self.sim.true_twist, applied)

    def _observe(self, now_s: float) -> None:
        if self.start_t_s is None or self.end_t_s is not None:
            return
        mode = self.bus.latest(MODE_TOPIC, String)
        inrow = mode is None or mode.data != "endrow"  # every mission starts in a row
        self.probe.sample(now_s, self.sim.ground_truth, inrow, self.bus, self.tf)

    def attach(self) -> None:
        """Register the simulator and the robot's own tasks; publish the static TF."""
        self.link.forward_tf(("laser",))
        self.sim.attach(self.executor)
        self.executor.add_task(
            "robot.clock", self.spec.bridge.clock_rate_hz, self._publish_clock, priority=-1
        )
        physics_hz = self.sim.config.physics_rate_hz
        self.executor.add_task("robot.motion", physics_hz, self._track_motion, priority=1)
        self.executor.add_task("robot.probe", 10.0, self._observe, priority=90)

    def _done(self) -> bool:
        if self._stop_requested:
            return True
        return self.spec.duration_s is not None and self.clock.now_s >= self.spec.duration_s

    def run(self) -> RobotResult:
        """Run until stopped (signal, Ctrl-C) or ``duration_s``; the result has the record."""
        self.attach()
        self.source.restart()
        self.log(f"robot: {self.world.name}, seed {self.spec.seed}, x{self.spec.time_scale:g} time")
        with contextlib.suppress(KeyboardInterrupt):
            self.loop.run(self._done, self.link.pump, lambda _now: None)
        return RobotResult(
            self.world, self.record(), self.commands, self.end_t_s, self.clock.now_s, self.extras()
        )

    def record(self) -> RunRecord:
        """The probe's record: ground truth, announced mode, end-row switches, collisions."""
        p = self.probe
        t_s, true_pose, est_pose, mode = p.arrays()
        end = self.end_t_s if self.end_t_s is not None else float("inf")
        collisions = tuple(
            CollisionRecord(c.t_s, c.x_m, c.y_m) for c in self.sim.collisions if c.t_s <= end
        )
        if collisions:
            ended, error = EndedBy.COLLISION, None
        elif self.end_t_s is not None:
            ended, error = EndedBy.MISSION_COMPLETE, None
        else:
            ended, error = EndedBy.ERROR, "the robot stopped before /end_of_mission"
        return RunRecord(
            algorithm="dds",
            scenario="standard",
            world=self.world.name,
            seed=self.spec.seed,
            rows_target=self.rows,
            t_s=t_s,
            true_pose=true_pose,
            est_pose=np.full_like(est_pose, np.nan),
            mode=mode,
            endrow_detections=tuple(p.detections),
            collisions=collisions,
            ended_by=ended,
            error=error,
        )

    def extras(self) -> dict[str, Any]:
        """robot.json: the command log and the timing of the run (sim time; the stamps on
        the wire are ``stamp_origin_ns`` + sim time, the system time at time scale 1)."""
        c = self.commands
        return {
            "time_scale": self.spec.time_scale,
            "stamp_origin_ns": self.source.time_base.origin_ns,
            "t_s": self.clock.now_s,
            "mission_start_t_s": self.start_t_s,
            "end_of_mission_t_s": self.end_t_s,
            "commands": c.count,
            "last_command_t_s": c.last_t_s,
            "last_command": {
                "linear_x_mps": c.last.linear_x_mps,
                "angular_z_radps": c.last.angular_z_radps,
            },
            "cmd_timeout_s": self.sim.config.robot.cmd_timeout_s,
            "brake_decel_mps2": self.sim.config.robot.brake_decel_mps2,
            "brake_decel_radps2": self.sim.config.robot.brake_decel_radps2,
            "stops": [
                {
                    "t_s": e.t_s,
                    "after_last_motion_command_s": e.after_last_motion_command_s,
                    "command_zeroed_after_s": e.command_zeroed_after_s,
                    "by": e.by,
                }
                for e in c.stops
            ],
            "collisions": len(self.sim.collisions),
        }
