"""Test-only drivers that move the simulated robot along the rows (ground truth allowed).

``mission_path`` is the serpentine reference: each row's centre line in travel
direction, extended into the headland, joined by half circles. ``PurePursuit``
follows it with /cmd_vel from the true pose; ``Teleport`` sets the true pose along a
path directly (for perception tests that must not depend on control).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from vinenav.core.bus import Bus
from vinenav.core.executor import Executor
from vinenav.core.geometry import Pose2D, wrap_angle
from vinenav.core.messages import Twist
from vinenav.core.tf import TfBuffer
from vinenav.sim.simulator import Simulator
from vinenav.world.model import Row, World

FloatArray = NDArray[np.float64]


def _densify(points: FloatArray, step_m: float) -> FloatArray:
    seg = np.diff(points, axis=0)
    length = np.r_[0.0, np.cumsum(np.hypot(seg[:, 0], seg[:, 1]))]
    s = np.arange(0.0, length[-1], step_m)
    return np.column_stack([np.interp(s, length, points[:, 0]), np.interp(s, length, points[:, 1])])


def row_in_travel_order(row: Row) -> FloatArray:
    """The centre line from the mission's entry to its exit."""
    return row.centerline if row.direction > 0 else row.centerline[::-1]


def mission_path(
    world: World, *, rows: int = 3, extension_m: float = 2.5, step_m: float = 0.05
) -> FloatArray:
    """Serpentine reference path (M, 2) over the first ``rows`` rows."""
    parts: list[FloatArray] = []
    for k in range(rows):
        line = row_in_travel_order(world.row(k + 1))
        tangent = line[-1] - line[-2]
        tangent = tangent / np.hypot(*tangent)
        back = line[1] - line[0]
        back = back / np.hypot(*back)
        line = np.vstack([line[0] - (extension_m if k > 0 else 0.0) * back, line])
        line = np.vstack([line, line[-1] + extension_m * tangent])
        parts.append(_densify(line, step_m))
        if k + 1 < rows:
            nxt = row_in_travel_order(world.row(k + 2))
            entry = nxt[0] + extension_m * tangent
            centre = 0.5 * (line[-1] + entry)
            radius = 0.5 * float(np.hypot(*(entry - line[-1])))
            a0 = math.atan2(line[-1][1] - centre[1], line[-1][0] - centre[0])
            a1 = math.atan2(entry[1] - centre[1], entry[0] - centre[0])
            # turn the way that goes forward first (the tangent side)
            mid_fwd = centre + radius * np.array(
                [math.cos(a0 + 0.5 * math.pi), math.sin(a0 + 0.5 * math.pi)]
            )
            sweep = math.pi if float(np.dot(mid_fwd - centre, tangent)) > 0 else -math.pi
            del a1
            n = max(8, int(abs(sweep) * radius / step_m))
            ang = a0 + sweep * np.linspace(0.0, 1.0, n)[1:-1]
            parts.append(centre + radius * np.column_stack([np.cos(ang), np.sin(ang)]))
    return np.vstack(parts)


@dataclass
class PurePursuit:
    """Follows a path with /cmd_vel from the simulator's true pose (tests only)."""

    sim: Simulator
    bus: Bus
    path: FloatArray
    speed_mps: float = 0.8
    lookahead_m: float = 0.6
    index: int = 0
    done: bool = False
    _pose_log: list[tuple[float, Pose2D]] = field(default_factory=list)

    def attach(self, executor: Executor) -> None:
        executor.add_task("test.pursuit", 20.0, self.tick, priority=40)

    def tick(self, now_s: float) -> None:
        pose = self.sim.ground_truth
        window = self.path[self.index : self.index + 80]
        d = np.hypot(window[:, 0] - pose.x_m, window[:, 1] - pose.y_m)
        self.index += int(np.argmin(d))
        ahead = self.path[self.index :]
        dist = np.hypot(ahead[:, 0] - pose.x_m, ahead[:, 1] - pose.y_m)
        beyond = np.nonzero(dist >= self.lookahead_m)[0]
        if self.index >= len(self.path) - 2 or len(beyond) == 0:
            self.done = True
            self.bus.publish("/cmd_vel", Twist())
            return
        gx, gy = ahead[int(beyond[0])]
        alpha = wrap_angle(math.atan2(gy - pose.y_m, gx - pose.x_m) - pose.yaw_rad)
        v = self.speed_mps * max(0.3, math.cos(alpha))
        w = 2.0 * v * math.sin(alpha) / self.lookahead_m
        self.bus.publish("/cmd_vel", Twist(v, w))


@dataclass
class Teleport:
    """Sets the true pose along a path at constant speed (priority 5: after physics).

    Also sets ``odom → base_link`` so ``tf_mode="ground_truth"`` stays consistent.
    """

    sim: Simulator
    tf: TfBuffer
    path: FloatArray
    speed_mps: float = 0.5
    start_s: float = 0.0
    done: bool = False

    def attach(self, executor: Executor, rate_hz: float = 50.0) -> None:
        seg = np.diff(self.path, axis=0)
        self._arc = np.r_[0.0, np.cumsum(np.hypot(seg[:, 0], seg[:, 1]))]
        self._yaw = np.r_[np.arctan2(seg[:, 1], seg[:, 0]), math.atan2(seg[-1, 1], seg[-1, 0])]
        executor.add_task("test.teleport", rate_hz, self.tick, priority=5)

    def pose_at(self, s_m: float) -> Pose2D:
        x = float(np.interp(s_m, self._arc, self.path[:, 0]))
        y = float(np.interp(s_m, self._arc, self.path[:, 1]))
        i = min(int(np.searchsorted(self._arc, s_m, side="right")) - 1, len(self._yaw) - 1)
        return Pose2D(x, y, float(self._yaw[max(i, 0)]))

    def tick(self, now_s: float) -> None:
        s = self.speed_mps * (now_s - self.start_s)
        if s >= self._arc[-1]:
            self.done = True
            s = float(self._arc[-1])
        pose = self.pose_at(s)
        self.sim.ground_truth = pose
        self.tf.set_transform("odom", "base_link", pose, now_s)
