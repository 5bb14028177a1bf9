"""The faults at run time: triggers on the true position, and what each sensor gets.

:class:`FaultInjector` holds a run's planned :class:`~vinenav.sim.faults.FaultEvent`
list. At the physics steps (:meth:`update`, every 0.1 s) it starts the events whose
trigger the
TRUE position reached (row band and metres along the row, ``world.truth``), and
the simulator asks it, for the instant it publishes or integrates, what the fault
does there::

    scan_silent(t)            lidar_dropout: no /scan
    extra_circles(t, pose)    person and lidar_clutter: circles the LiDAR also sees
    person_circles(t)         the person: the footprint may touch it (a collision)
    gnss_state(t)             gnss_outage: NO_FIX; gnss_multipath: the offset (m, map)
    slip(t)                   wheel_slip: the fraction of the wheels' motion lost
    gyro_bias_radps(t)        imu_bias: added to the measured yaw rate
    command(t, pose)          teleop: the operator's command, or None

The operator of ``teleop`` is careful: holding the robot, then backing it up
straight, and stopping short of any plant the footprint would touch within 0.15 m.
Everything that happened is in :attr:`log` (one :class:`FaultRecord` per event
started), for the run's ``metrics.json`` and the tests; the stack never sees it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from vinenav.core.geometry import FloatArray, Pose2D
from vinenav.core.messages import Twist
from vinenav.sim.collision import FootprintChecker, rectangle_clearance_m
from vinenav.sim.faults import FAULT_STREAM_TAG, FaultEvent, FaultsConfig
from vinenav.sim.kinematics import integrate_arc
from vinenav.world.model import Row, World
from vinenav.world.truth import FieldTruth

#: m, the careful operator stops backing up when the footprint would touch within this.
TELEOP_GUARD_M = 0.15
#: s, triggers are checked this often (5 cm at 0.5 m/s): locating the robot in the
#: rows costs ~50 µs, a fifth of a physics step's budget at 50 Hz.
TRIGGER_PERIOD_S = 0.1


@dataclass(frozen=True, slots=True)
class FaultRecord:
    """One fault that happened: its plan, when it started and ended, and where (truth)."""

    event: FaultEvent
    start_s: float
    end_s: float
    x_m: float
    y_m: float

    def active(self, t_s: float) -> bool:
        """True while the fault acts (start_s ≤ t < end_s)."""
        return self.start_s <= t_s < self.end_s

    def to_json(self, min_clearance_m: float | None = None) -> dict[str, object]:
        """The ``metrics.json`` entry of this fault (with the footprint's closest
        approach to the person, for ``person``)."""
        e = self.event
        out: dict[str, object] = {
            "kind": e.kind,
            "row": e.row,
            "place": e.place,
            "along_m": round(e.along_m, 3),
            "start_s": round(self.start_s, 3),
            "end_s": round(self.end_s, 3),
            "duration_s": round(self.end_s - self.start_s, 3),
            "x_m": round(self.x_m, 3),
            "y_m": round(self.y_m, 3),
            "magnitude": round(e.magnitude, 5),
            "angle_rad": round(e.angle_rad, 5),
        }
        if min_clearance_m is not None:
            out["min_clearance_m"] = round(min_clearance_m, 3)
        return out


@dataclass(slots=True)
class _Person:
    """A person's walk across the row at a fixed ``s``: in from a wall, stand, and out.

    They leave towards the wall on the side away from the robot (``v_exit_m``, set
    when they start to leave): people walk around a robot, not through it.
    """

    s_m: float
    v_row_m: float
    v_wall_m: float
    v_stand_m: float
    walk_s: float
    stand_s: float
    v_exit_m: float | None = None

    def v_at(self, dt_s: float) -> float:
        walk, stand = self.walk_s, self.stand_s
        if dt_s < walk:
            return self.v_wall_m + dt_s / walk * (self.v_stand_m - self.v_wall_m)
        if dt_s < walk + stand or self.v_exit_m is None:
            return self.v_stand_m
        f = min(1.0, (dt_s - walk - stand) / walk)
        return self.v_stand_m + f * (self.v_exit_m - self.v_stand_m)


class FaultInjector:
    """A run's faults (see the module docstring)."""

    def __init__(
        self,
        world: World,
        events: tuple[FaultEvent, ...],
        config: FaultsConfig,
        *,
        mission_rows: list[int],
        seed: int,
        footprint_length_m: float,
        footprint_width_m: float,
    ) -> None:
        self.world = world
        self.config = config
        self.truth = FieldTruth(world)
        self._rows = [world.row(i) for i in mission_rows]
        self._pending = [e for e in events if 1 <= e.row <= len(self._rows)]
        self.log: list[FaultRecord] = []
        self._persons: list[tuple[FaultRecord, _Person]] = []
        #: Per person event (index in :attr:`log`): the footprint's closest approach (m).
        self.person_clearance_m: dict[int, float] = {}
        self._footprint_half = (footprint_length_m / 2.0, footprint_width_m / 2.0)
        self._rng = np.random.default_rng(np.random.SeedSequence([seed, FAULT_STREAM_TAG, 0]))
        self._next_check_s = -math.inf
        self._footprint = FootprintChecker(world.circles, footprint_length_m, footprint_width_m)
        v = world.config.vineyard
        #: Half the free corridor (m): canopy face to row centre.
        self.free_half_m = max(0.0, 0.5 * (v.row_spacing_m - v.canopy_thickness_m))

    # ---------------------------------------------------------------- triggers
    def update(self, now_s: float, pose: Pose2D) -> None:
        """Start every pending event whose trigger the true ``pose`` reached (checked
        every ``TRIGGER_PERIOD_S``)."""
        if self._persons:
            self._leaving(now_s, pose)
            self._clearance(now_s, pose)
        if not self._pending or now_s < self._next_check_s - 1e-9:
            return
        self._next_check_s = now_s + TRIGGER_PERIOD_S
        loc = self.truth.locate(np.array([[pose.x_m, pose.y_m]]))
        s, v = float(loc.s_m[0]), float(loc.v_m[0])
        half = 0.5 * self.truth.spacing_m
        still = []
        for event in self._pending:
            row = self._rows[event.row - 1]
            along = float(self.truth.along_row_m(row, np.array([s]))[0])
            if abs(v - row.v_m) < half and along >= event.along_m:
                self._start(event, now_s, pose, row, s)
            else:
                still.append(event)
        self._pending = still

    def _start(self, event: FaultEvent, now_s: float, pose: Pose2D, row: Row, s: float) -> None:
        duration = event.duration_s
        person: _Person | None = None
        if event.kind == "teleop":
            duration += event.magnitude / self.config.teleop.backup_speed_mps
        elif event.kind == "person":
            person = self._person(event, row, s)
            duration += 2.0 * person.walk_s
        record = FaultRecord(event, now_s, now_s + duration, pose.x_m, pose.y_m)
        self.log.append(record)
        if person is not None:
            self._persons.append((record, person))

    def _clearance(self, now_s: float, pose: Pose2D) -> None:
        for record, person in self._persons:
            if not record.active(now_s):
                continue
            xy = self.truth.points(np.array([person.s_m]), person.v_at(now_s - record.start_s))
            circle = np.array([[xy[0, 0], xy[0, 1], self.config.person.radius_m]])
            gap = float(rectangle_clearance_m(circle, pose, *self._footprint_half)[0])
            key = self.log.index(record)
            self.person_clearance_m[key] = min(gap, self.person_clearance_m.get(key, math.inf))

    def _leaving(self, now_s: float, pose: Pose2D) -> None:
        """A person who has stood long enough picks the wall away from the robot."""
        robot_v: float | None = None
        for record, person in self._persons:
            if (
                person.v_exit_m is not None
                or now_s - record.start_s < person.walk_s + person.stand_s
            ):
                continue
            if robot_v is None:
                robot_v = float(self.truth.locate(np.array([[pose.x_m, pose.y_m]])).v_m[0])
            away = -1.0 if robot_v > person.v_stand_m else 1.0
            person.v_exit_m = person.v_row_m + away * self.free_half_m

    def _person(self, event: FaultEvent, row: Row, s_robot: float) -> _Person:
        cfg = self.config.person
        v_row = row.v_m
        direction = row.direction
        scale = 1.0 - self.truth.curvature_1pm * v_row
        s = s_robot + direction * event.magnitude / scale
        side = 1.0 if event.angle_rad >= 0.0 else -1.0
        v_wall = v_row + side * self.free_half_m
        v_stand = v_row + float(self._rng.uniform(-cfg.stand_offset_max_m, cfg.stand_offset_max_m))
        walk = abs(v_wall - v_stand) / cfg.speed_mps
        return _Person(s, v_row, v_wall, v_stand, max(walk, 1e-3), event.duration_s)

    def _active(self, kind: str, t_s: float) -> list[FaultRecord]:
        return [r for r in self.log if r.event.kind == kind and r.active(t_s)]

    # ---------------------------------------------------------------- sensors
    def scan_silent(self, t_s: float) -> bool:
        """lidar_dropout: True while no scan may be published."""
        return bool(self._active("lidar_dropout", t_s))

    def person_circles(self, t_s: float) -> FloatArray:
        """Circles (K, 3) of the people in the field at ``t_s`` (map)."""
        out = []
        for record, person in self._persons:
            if record.active(t_s):
                xy = self.truth.points(np.array([person.s_m]), person.v_at(t_s - record.start_s))
                out.append((float(xy[0, 0]), float(xy[0, 1]), self.config.person.radius_m))
        return np.array(out, dtype=np.float64).reshape(-1, 3)

    def extra_circles(self, t_s: float, pose: Pose2D) -> FloatArray:
        """What the LiDAR sees besides the plants: the people and this scan's clutter."""
        parts = [self.person_circles(t_s)]
        cfg = self.config.lidar_clutter
        for record in self._active("lidar_clutter", t_s):
            n = int(record.event.magnitude)
            ahead = self._rng.uniform(cfg.ahead_min_m, cfg.ahead_max_m, n)
            side = self._rng.uniform(-1.0, 1.0, n) * max(0.0, self.free_half_m - cfg.radius_m)
            c, s = math.cos(pose.yaw_rad), math.sin(pose.yaw_rad)
            x = pose.x_m + c * ahead - s * side
            y = pose.y_m + s * ahead + c * side
            parts.append(np.column_stack([x, y, np.full(n, cfg.radius_m)]))
        return np.concatenate(parts, axis=0)

    def gnss_state(self, t_s: float) -> tuple[bool, float, float]:
        """(NO_FIX now, east offset m, north offset m) of the fix at ``t_s``."""
        no_fix = bool(self._active("gnss_outage", t_s))
        dx = dy = 0.0
        for record in self._active("gnss_multipath", t_s):
            dx += record.event.magnitude * math.cos(record.event.angle_rad)
            dy += record.event.magnitude * math.sin(record.event.angle_rad)
        return no_fix, dx, dy

    def slip(self, t_s: float) -> float:
        """wheel_slip: the fraction of the wheels' motion the ground does not follow."""
        return max((r.event.magnitude for r in self._active("wheel_slip", t_s)), default=0.0)

    def gyro_bias_radps(self, t_s: float) -> float:
        """imu_bias: rad/s added to the measured yaw rate."""
        return float(sum(r.event.magnitude for r in self._active("imu_bias", t_s)))

    def command(self, t_s: float, pose: Pose2D) -> Twist | None:
        """teleop: the operator's command (hold, then back up with care), or None."""
        for record in self._active("teleop", t_s):
            if t_s - record.start_s < record.event.duration_s:
                return Twist()
            speed = self.config.teleop.backup_speed_mps
            behind = integrate_arc(pose, -speed, 0.0, TELEOP_GUARD_M / speed)
            touching, _ = self._footprint.contacts(behind)
            return Twist() if len(touching) else Twist(-speed, 0.0)
        return None
