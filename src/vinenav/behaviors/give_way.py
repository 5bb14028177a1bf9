"""``GiveWayAction``: in a row the robot waits behind what stands in its way (issue 13).

A row is a corridor as wide as the robot and a little more. Before this node, a
person who stepped into the row ahead was one more obstacle to the NavBT: Regulated
Pure Pursuit stopped before them, the recoveries cleared the costmaps and replanned,
and the planner squeezed past where the corridor left room — to within centimetres
of the canopy, where the next clearing left the controller blind for one map update
and it drove into the plants (docs/results/field-trial.md, "5 km per algorithm with
every fault"). A field robot waits for a worker to step aside.

In in-row mode the node looks at each new ``/scan`` in the *lane*: the band ahead of
the robot along the row's centre (between the averaged ``/row_lines``, §3.2.2), from
the robot's origin to ``ahead_m`` ahead and ``half width + clearance_m`` to each side.
What stands there blocks the row when it is an object — a run of consecutive beams at
most ``GAP_M`` apart spanning at least ``min_width_m`` (a leaf or a tuft of grass,
``lidar_clutter``, spans less) — seen at the same place, within ``MATCH_M`` in
``odom``, in ``PERSIST_SCANS`` consecutive scans (clutter is somewhere else in every
scan). While the row is blocked the node returns RUNNING, for at most ``max_wait_s``
per obstacle, until the lane has been clear for ``RESUME_S``. In the main trees it is
the first child of a ReactiveFallback before ``Nav2ClientAction``, so RUNNING halts
the navigation (its goal is cancelled, the robot stops) and FAILURE lets it drive. A
person leaves and the robot drives on from where it waited, along the row's centre.
An obstacle still there after ``max_wait_s`` (a bin, a fallen branch) is the NavBT's
again when the corridor leaves room beside it: a band free of returns between the
walls' lines, from ``ROOM_BEHIND_M`` before its near face to ``ROOM_BEYOND_M`` past
it, as wide as the lane (the footprint and ``clearance_m`` either side; the widest
of the last ``PERSIST_SCANS`` scans, so a leaf in one scan does not close it). The
planner then passes it; the next obstacle is waited for once the lane has been
clear for ``CLEAR_S``. Without that room the node
stops the run: it publishes a ``blocked_row`` stop on ``/safety_stop``
(:mod:`vinenav.behaviors.safety`) and keeps holding the robot (RUNNING) — squeezing
past with centimetres to spare is how a robot ends in the canopy.

Outside in-row mode, without row lines, scan or TF the node returns FAILURE: it never
holds the robot on what it cannot see (the other safety nodes stop a robot that has
lost its row).

::

    wall  ======================================================
                       +---------------------------+  ^
       robot  [==>]    |   lane    (person)        |  | half width + clearance_m
                       +---------------------------+  v
    wall  ======================================================
                 0 m                            ahead_m
"""

from __future__ import annotations

import math
from collections import deque
from typing import ClassVar

import numpy as np
from numpy.typing import NDArray

from vinenav.behaviors.goals import GoalComputationError, row_axes
from vinenav.behaviors.safety import BLOCKED_ROW, publish_stop, stop_topic_port
from vinenav.behaviors.turns import TurnPlan
from vinenav.bt.context import BtContext
from vinenav.bt.node import BtNode, NodeKind, Status
from vinenav.bt.ports import Port, input_port
from vinenav.core.bus import Bus
from vinenav.core.geometry import wrap_angle
from vinenav.core.messages import LaserScan, RowLines
from vinenav.core.tf import TfBuffer, TfError
from vinenav.navigation.config import JACKAL_FOOTPRINT
from vinenav.perception.box_filter import valid_beams

FloatArray = NDArray[np.float64]

#: m, the largest step between consecutive beams' points of one object.
GAP_M = 0.1
#: m, how far an object's point may be from one of the previous scan's and be the same.
MATCH_M = 0.2
#: Consecutive scans an object must be seen in to block the row.
PERSIST_SCANS = 3
#: s, the lane clear this long ends a wait: the robot drives on.
RESUME_S = 0.5
#: s, after a wait that ran out, the lane clear this long ends the pass: the next
#: obstacle is waited for again.
CLEAR_S = 2.0
#: m, the room beside an object is measured from this far before its near face to
#: ``ROOM_BEYOND_M`` past it (its depth is hidden behind the face).
ROOM_BEHIND_M, ROOM_BEYOND_M = 0.25, 0.5


def lane_objects(
    along_m: FloatArray,
    across_m: FloatArray,
    *,
    ahead_m: float,
    half_lane_m: float,
    min_width_m: float,
) -> NDArray[np.bool_]:
    """Which points (in beam order, in the lane's axes: along the row from the robot,
    across it from the row's centre) belong to an object in the lane.

    A point is in the lane when ``0 < along ≤ ahead_m`` and ``|across| ≤ half_lane_m``;
    the in-lane points split into runs wherever two consecutive ones are more than
    ``GAP_M`` apart, and a run is an object when its first and last points are at least
    ``min_width_m`` apart.
    """
    inside = (along_m > 0.0) & (along_m <= ahead_m) & (np.abs(across_m) <= half_lane_m)
    idx = np.flatnonzero(inside)
    out = np.zeros(along_m.shape, dtype=np.bool_)
    if idx.size == 0:
        return out
    a, c = along_m[idx], across_m[idx]
    step = np.hypot(np.diff(a), np.diff(c))
    starts = np.concatenate(([0], np.flatnonzero(step > GAP_M) + 1))
    ends = np.concatenate((starts[1:], [idx.size])) - 1
    width = np.hypot(a[ends] - a[starts], c[ends] - c[starts])
    run = np.repeat(np.arange(starts.size), np.diff(np.concatenate((starts, [idx.size]))))
    out[idx] = (width >= min_width_m)[run]
    return out


def free_room_m(
    along_m: FloatArray,
    across_m: FloatArray,
    *,
    from_m: float,
    to_m: float,
    half_corridor_m: float,
) -> float:
    """The widest band across the corridor free of points (m): the points (lane axes)
    with ``from_m < along ≤ to_m`` between the walls' lines ``across = ±half_corridor_m``
    cut the corridor's width into free intervals; the widest one's width."""
    inside = (along_m > from_m) & (along_m <= to_m) & (np.abs(across_m) < half_corridor_m)
    edges = np.sort(np.concatenate(([-half_corridor_m, half_corridor_m], across_m[inside])))
    return float(np.diff(edges).max())


def seen_before(points: FloatArray, history: list[FloatArray]) -> bool:
    """True when one of ``points`` (K, 2) has a point within ``MATCH_M`` in every
    earlier set of ``history`` (the same object, scan after scan)."""
    alive = np.ones(len(points), dtype=np.bool_)
    for earlier in history:
        if not alive.any() or len(earlier) == 0:
            return False
        d2 = ((points[:, None, :] - earlier[None, :, :]) ** 2).sum(axis=2)
        alive &= (d2 <= MATCH_M**2).any(axis=1)
    return bool(alive.any())


class GiveWayAction(BtNode):
    """RUNNING while something stands in the row ahead, up to ``max_wait_s`` (see the
    module docstring); FAILURE when the way is clear or the wait is over with room to
    pass; after the wait without room, a ``blocked_row`` stop and RUNNING.

    Ports:
        inrow (in, bool, default ``{inrow}``): the navigation mode key; FAILURE off it.
        frame_id (in, str, default ``local``): the frame of the row lines.
        ahead_m (in, float, default 2.5): m, > 0; the lane's length from the robot.
            At 0.5 m/s the robot stops 0.25 m after it sees the object.
        clearance_m (in, float, default 0.15): m, ≥ 0; the lane's margin beyond the
            footprint's half width (the TurnPlan's, else the Jackal's) on each side.
        min_width_m (in, float, default 0.1): m, > 0; the narrowest object.
        max_wait_s (in, float, default 20.0): s, > 0; the longest wait per obstacle: a
            person of the ``person`` fault stands 10 s, and walks in and out in ≤ 2 s.
        lines_topic (in, str, default ``/row_lines``), scan_topic (in, str, default
            ``/scan``), robot_frame (in, str, default ``base_link``), odom_frame (in,
            str, default ``odom``), stop_topic (in, str, default ``/safety_stop``).

    Services: Bus, TfBuffer, Clock; TurnPlan (optional). ``waits_s`` lists each
    finished wait's length (s), ``waiting`` says whether one is going on and
    ``room_m`` is the free band beside the obstacle the last wait ran out behind.
    """

    KIND: ClassVar[NodeKind] = NodeKind.ACTION
    PORTS: ClassVar[tuple[Port, ...]] = (
        input_port("inrow", bool, default="{inrow}", description="navigation mode key"),
        input_port("frame_id", str, default="local", description="frame of the row lines"),
        input_port("ahead_m", float, default=2.5, description="m, lane length"),
        input_port("clearance_m", float, default=0.15, description="m, lane margin"),
        input_port("min_width_m", float, default=0.1, description="m, narrowest object"),
        input_port("max_wait_s", float, default=20.0, description="s, longest wait"),
        input_port("lines_topic", str, default="/row_lines", description="averaged RowLines"),
        input_port("scan_topic", str, default="/scan", description="LaserScan"),
        input_port("robot_frame", str, default="base_link", description="robot frame"),
        input_port("odom_frame", str, default="odom", description="odometry frame"),
        stop_topic_port(),
    )

    def on_setup(self, context: BtContext) -> None:
        self._bus = context.require(Bus)
        self._tf = context.require(TfBuffer)
        self._clock = context.clock
        plan = context.get(TurnPlan)
        self._half_width_m = (
            plan.half_width_m if plan is not None else max(abs(y) for _x, y in JACKAL_FOOTPRINT)
        )
        self._history: deque[FloatArray] = deque(maxlen=PERSIST_SCANS)
        self._last_stamp_s = -math.inf
        self._blocked = False
        self._last_blocked_s = -math.inf
        self._wait_from_s: float | None = None
        self._passing = False
        self._rooms: deque[float] = deque(maxlen=PERSIST_SCANS)
        self._object_ahead_m = math.nan
        self._stopped = False
        #: s, each finished wait's length.
        self.waits_s: list[float] = []
        #: m, the free band beside the obstacle when the last wait ran out (None: no wait
        #: has run out, or no scan measured it).
        self.room_m: float | None = None

    @property
    def waiting(self) -> bool:
        """True while a wait is going on."""
        return self._wait_from_s is not None

    def wait_so_far_s(self, now_s: float) -> float:
        """How long the wait going on has lasted at ``now_s`` (0 without one)."""
        return 0.0 if self._wait_from_s is None else now_s - self._wait_from_s

    def _numbers(self) -> tuple[float, float, float, float]:
        ahead = float(self.get_input("ahead_m"))
        clearance = float(self.get_input("clearance_m"))
        width = float(self.get_input("min_width_m"))
        wait = float(self.get_input("max_wait_s"))
        if not ahead > 0.0:
            raise self.error(f"ahead_m must be > 0, got {ahead}")
        if not clearance >= 0.0:
            raise self.error(f"clearance_m must be >= 0, got {clearance}")
        if not width > 0.0:
            raise self.error(f"min_width_m must be > 0, got {width}")
        if not wait > 0.0:
            raise self.error(f"max_wait_s must be > 0, got {wait}")
        return ahead, clearance, width, wait

    def _observe(self, ahead_m: float, half_lane_m: float, min_width_m: float) -> None:
        """Fold a new scan into the object history and ``_blocked``."""
        scan = self._bus.latest(str(self.get_input("scan_topic")), LaserScan)
        if scan is None or scan.header.stamp_s <= self._last_stamp_s:
            return
        self._last_stamp_s = scan.header.stamp_s
        frame = str(self.get_input("frame_id"))
        lines = self._bus.latest(str(self.get_input("lines_topic")), RowLines)
        robot_frame = str(self.get_input("robot_frame"))
        try:
            if lines is None or not lines.valid or lines.header.frame_id != frame:
                raise GoalComputationError("no row lines")
            robot = self._tf.lookup(frame, robot_frame)
            axes = row_axes(lines, robot)
            laser = self._tf.lookup(robot_frame, scan.header.frame_id)
            in_odom = self._tf.lookup(str(self.get_input("odom_frame")), robot_frame)
        except (GoalComputationError, TfError):
            self._history.clear()
            self._blocked = False
            return
        offset = 0.5 * (axes.d0_m - axes.d1_m)  # the row's centre, left of the robot
        half_corridor = 0.5 * (axes.d0_m + axes.d1_m)  # the walls' lines from the centre
        # Only the beams that can reach the lane are projected, straight into the lane's
        # axes: a beam at angle θ in the laser's frame runs at θ + d from the lane's
        # axis, d = yaw_laser − h (h: the row's heading from the robot's), and
        # cos(θ + d), sin(θ + d) come by the sum formulas from the beams' cos θ, sin θ:
        # the scan's geometry, computed once.
        # During a wait the whole corridor's width is measured for the room beside.
        half_band = max(half_lane_m, half_corridor) if self.waiting else half_lane_m
        reach = math.hypot(ahead_m, half_band + abs(offset)) + math.hypot(laser.x_m, laser.y_m)
        near = valid_beams(scan) & (scan.ranges <= reach)
        h = wrap_angle(axes.heading_rad - robot.yaw_rad)
        ch, sh = math.cos(h), math.sin(h)
        d = laser.yaw_rad - h
        cos_a, sin_a = scan.beam_trig()
        r, ca, sa = scan.ranges[near], cos_a[near], sin_a[near]
        cb, sb = ca * math.cos(d) - sa * math.sin(d), sa * math.cos(d) + ca * math.sin(d)
        along = (laser.x_m * ch + laser.y_m * sh) + r * cb
        across = (-laser.x_m * sh + laser.y_m * ch - offset) + r * sb
        keep = lane_objects(
            along, across, ahead_m=ahead_m, half_lane_m=half_lane_m, min_width_m=min_width_m
        )
        if self.waiting:
            if keep.any():
                self._object_ahead_m = float(along[keep].min())
            if math.isfinite(self._object_ahead_m):
                # Beside the object only: over a short stretch a curved row or a
                # heading a little off does not bring the walls' points inwards.
                room = free_room_m(
                    along,
                    across,
                    from_m=max(0.0, self._object_ahead_m - ROOM_BEHIND_M),
                    to_m=self._object_ahead_m + ROOM_BEYOND_M,
                    half_corridor_m=half_corridor,
                )
                self._rooms.append(room)
        # The objects' points into odom: lane axes → robot (rotate by h) → odom.
        a_k, c_k = along[keep], across[keep] + offset
        bx, by = a_k * ch - c_k * sh, a_k * sh + c_k * ch
        c, s = math.cos(in_odom.yaw_rad), math.sin(in_odom.yaw_rad)
        points = np.column_stack([in_odom.x_m + c * bx - s * by, in_odom.y_m + s * bx + c * by])
        earlier = list(self._history)
        self._history.append(points)
        self._blocked = (
            len(points) > 0
            and len(earlier) >= PERSIST_SCANS - 1
            and seen_before(points, earlier[-(PERSIST_SCANS - 1) :])
        )

    def update(self) -> Status:
        ahead, clearance, width, max_wait = self._numbers()
        now = self._clock.now_s
        if not bool(self.get_input("inrow")):
            self._end_wait(now)
            self._history.clear()
            self._blocked = False
            return Status.FAILURE
        self._observe(ahead, self._half_width_m + clearance, width)
        if self._blocked:
            self._last_blocked_s = now
            if self._wait_from_s is None and not self._passing:
                self._wait_from_s = now
        clear_s = now - self._last_blocked_s
        if self._passing:
            self._passing = clear_s < CLEAR_S - 1e-9
            return Status.FAILURE
        if self._wait_from_s is None:
            return Status.FAILURE
        if now - self._wait_from_s > max_wait + 1e-9:
            needed = 2.0 * (self._half_width_m + clearance)
            if self._stopped or self._no_room(needed):
                return Status.RUNNING  # the run is stopped; the robot stays where it is
            self._end_wait(now)
            self._passing = True  # still there, with room beside it: the NavBT's to pass
            return Status.FAILURE
        if clear_s >= RESUME_S - 1e-9:
            self._end_wait(now)  # they left: drive on
            return Status.FAILURE
        return Status.RUNNING

    def _no_room(self, needed_m: float) -> bool:
        """After a wait ran out: publish a ``blocked_row`` stop and say True when the
        widest free band of the last scans is narrower than ``needed_m``."""
        self.room_m = max(self._rooms) if self._rooms else None
        if self.room_m is None or self.room_m >= needed_m - 1e-9:
            return False
        publish_stop(
            self,
            self._bus,
            BLOCKED_ROW,
            f"an obstacle {self._object_ahead_m:.2f} m ahead stayed in the row for the"
            f" whole wait, {self.room_m:.2f} m free beside it, {needed_m:.2f} m needed",
        )
        self._stopped = True
        return True

    def _end_wait(self, now_s: float) -> None:
        if self._wait_from_s is not None:
            self.waits_s.append(now_s - self._wait_from_s)
        self._wait_from_s = None
        self._rooms.clear()
        self._object_ahead_m = math.nan
