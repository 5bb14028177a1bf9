"""GiveWayAction: the robot waits behind what stands in the row, not behind leaves.

The scans are ray-traced here by hand (circles and two walls seen from the origin),
independently of the simulator's LiDAR; the lane and the persistence are checked
against geometry computed in the tests.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from vinenav.behaviors import GiveWayAction
from vinenav.behaviors.give_way import CLEAR_S, RESUME_S, free_room_m, lane_objects, seen_before
from vinenav.bt import Blackboard, BtContext, Status
from vinenav.bt.errors import TreeError
from vinenav.core.bus import Bus
from vinenav.core.clock import Clock
from vinenav.core.geometry import Pose2D
from vinenav.core.messages import Header, LaserScan, RowLine, RowLines
from vinenav.core.tf import TfBuffer

R, F = Status.RUNNING, Status.FAILURE
HALF_CORRIDOR_M = 1.1  # walls at y = ±1.1 m: a 2.8 m row with 0.6 m of canopy
N_BEAMS = 1081
ANGLES = np.linspace(-0.75 * math.pi, 0.75 * math.pi, N_BEAMS)


def _ranges(circles: list[tuple[float, float, float]]) -> np.ndarray:
    """Ranges from the origin to the nearest of two walls y = ±HALF_CORRIDOR_M and the
    circles (x, y, r): the ray–line and ray–circle intersections."""
    dx, dy = np.cos(ANGLES), np.sin(ANGLES)
    with np.errstate(divide="ignore"):
        out = np.where(np.abs(dy) > 1e-9, HALF_CORRIDOR_M / np.abs(dy), np.inf)
    for cx, cy, r in circles:
        b = dx * cx + dy * cy
        disc = b * b - (cx * cx + cy * cy - r * r)
        t = b - np.sqrt(np.maximum(disc, 0.0))
        out = np.where((disc >= 0.0) & (t > 0.0), np.minimum(out, t), out)
    return np.minimum(out, 30.0)


def _scan(t_s: float, circles: list[tuple[float, float, float]]) -> LaserScan:
    inc = float(ANGLES[1] - ANGLES[0])
    return LaserScan(
        Header(t_s, "laser"), float(ANGLES[0]), float(ANGLES[-1]), inc, 0.0, 0.1, 0.05, 30.0,
        _ranges(circles),
    )  # fmt: skip


@pytest.fixture
def env() -> tuple[GiveWayAction, Bus, Clock, Blackboard]:
    clock, bus, tf = Clock(), Bus(), TfBuffer()
    tf.set_transform("local", "odom", Pose2D(), 0.0, static=True)
    tf.set_transform("odom", "base_link", Pose2D(), 0.0)
    tf.set_transform("base_link", "laser", Pose2D(), 0.0, static=True)
    left = RowLine(0.0, HALF_CORRIDOR_M, -2.0, 10.0)
    right = RowLine(0.0, -HALF_CORRIDOR_M, -2.0, 10.0)
    bus.publish("/row_lines", RowLines(Header(0.0, "local"), left, right))
    bb = Blackboard()
    bb.set("inrow", True)
    node = GiveWayAction()
    node.bind(bb, {"inrow": "{inrow}", "max_wait_s": "20.0"})
    node.setup(context=BtContext.of(clock, bus, tf, blackboard=bb))
    return node, bus, clock, bb


def _step(env: Any, t_s: float, circles: list[tuple[float, float, float]]) -> Status:
    node, bus, clock, _bb = env
    clock.advance_to(round(t_s * 1e9))
    bus.publish("/scan", _scan(t_s, circles))
    for _ in node.tick():
        pass
    return node.status  # type: ignore[no-any-return]


def test_a_person_ahead_holds_the_robot_until_they_leave(env: Any) -> None:
    node = env[0]
    person = (2.0, 0.1, 0.25)  # 2 m ahead, 0.1 m off the row's centre
    statuses = {}
    for k in range(160):  # 10 Hz; the person stands from 1.0 s to 12.0 s
        t = round(0.1 * k, 1)
        statuses[t] = _step(env, t, [person] if 1.0 <= t < 12.0 else [])
    assert all(statuses[t] is F for t in (0.0, 0.5, 0.9))  # nothing in the way
    assert statuses[1.0] is F
    assert statuses[1.1] is F
    assert all(statuses[round(1.2 + 0.1 * i, 1)] is R for i in range(108))  # 1.2–12.0 s
    # Last seen at 11.9 s: the robot drives on RESUME_S later.
    assert statuses[round(11.9 + RESUME_S - 0.1, 1)] is R
    assert statuses[round(11.9 + RESUME_S, 1)] is F
    assert node.waits_s == [pytest.approx(11.9 + RESUME_S - 1.2)]
    assert not node.waiting


def test_an_obstacle_that_stays_is_waited_for_once_then_left_to_the_navigation(env: Any) -> None:
    node = env[0]
    bin_ = (1.8, -0.3, 0.2)
    seen = [_step(env, round(0.1 * k, 1), [bin_]) for k in range(260)]  # 26 s
    first_running = seen.index(R)
    assert first_running == 2  # the third scan
    assert all(s is R for s in seen[2:202])  # 0.2 s … 20.1 s: the 20 s wait
    assert all(s is F for s in seen[203:])  # then the NavBT's to pass
    assert node.waits_s == [pytest.approx(20.1, abs=0.11)]
    # Once the lane has been clear for CLEAR_S, the next obstacle is waited for again.
    t = 26.0
    for _ in range(round(CLEAR_S / 0.1) + 1):
        assert _step(env, t, []) is F
        t = round(t + 0.1, 1)
    states = [_step(env, round(t + 0.1 * k, 1), [(2.2, 0.0, 0.25)]) for k in range(4)]
    assert states == [F, F, R, R]


def _silhouette_half_m(distance_m: float, radius_m: float) -> float:
    """Half the width across the row of a circle seen from the origin: its tangent
    points lie r·√(d² − r²)/d off the line of sight."""
    return radius_m * math.sqrt(distance_m**2 - radius_m**2) / distance_m


def _stops(bus: Bus) -> list[str]:
    heard: list[str] = []
    bus.subscribe("/safety_stop", lambda msg: heard.append(msg.data))
    return heard


def test_an_obstacle_with_no_room_beside_it_stops_the_run_after_the_wait(env: Any) -> None:
    node, bus = env[0], env[1]
    heard = _stops(bus)
    # 0.45 m in radius on the centre, 1.8 m ahead: 1.1 − 0.436 = 0.664 m free either
    # side, less than the lane's 2 · (0.2159 + 0.15) = 0.732 m.
    bin_ = (1.8, 0.0, 0.45)
    seen = [_step(env, round(0.1 * k, 1), [bin_]) for k in range(300)]  # 30 s
    assert all(s is R for s in seen[2:])  # waited, then held: never left to the NavBT
    # The outermost beam that hits lies up to one 0.25° step inside the tangent, where
    # a grazing ray's hit falls back by up to 2.7 cm across (r 0.45 m at 1.8 m).
    free = HALF_CORRIDOR_M - _silhouette_half_m(1.8, 0.45)
    assert node.room_m is not None
    assert free <= node.room_m <= free + 0.03
    assert len(heard) == 1
    assert heard[0].startswith("blocked_row: ")
    assert "1.35 m ahead" in heard[0]  # the bin's near face, 1.8 − 0.45
    assert f"{node.room_m:.2f} m free beside it, 0.73 m needed" in heard[0]


def test_an_obstacle_with_room_beside_it_is_passed_even_with_leaves_in_the_gap(
    env: Any,
) -> None:
    node, bus = env[0], env[1]
    heard = _stops(bus)
    # 0.3 m in radius on the centre: 1.1 − 0.296 = 0.804 m free either side. Leaves
    # in every other scan stand in both gaps; the widest of three scans counts.
    bin_, leaves = (1.8, 0.0, 0.3), [(1.6, 0.7, 0.03), (1.6, -0.7, 0.03)]
    seen = [_step(env, round(0.1 * k, 1), [bin_, *leaves] if k % 2 else [bin_]) for k in range(260)]
    assert all(s is R for s in seen[2:202])
    assert all(s is F for s in seen[203:])  # the NavBT's to pass
    free = HALF_CORRIDOR_M - _silhouette_half_m(1.8, 0.3)
    assert node.room_m is not None
    assert free <= node.room_m <= free + 0.03
    assert heard == []


def test_the_free_room_is_the_widest_gap_between_the_walls() -> None:
    # Walls at ±1.0 m; points across the row at −0.6 and 0.2 (an object 0.8 m wide seen
    # as its two edges) and one at 0.9: gaps 0.4, 0.8, 0.7, 0.1 → 0.8. Points outside
    # the stretch (0.5, 2.5] or outside the walls' lines do not count.
    along = np.array([1.0, 1.0, 2.0, 3.0, 0.4, 1.0, 1.5])
    across = np.array([-0.6, 0.2, 0.9, 0.0, 0.5, 1.2, -1.3])
    room = free_room_m(along, across, from_m=0.5, to_m=2.5, half_corridor_m=1.0)
    assert room == pytest.approx(0.8)
    empty = free_room_m(along[:0], across[:0], from_m=0.5, to_m=2.5, half_corridor_m=1.0)
    assert empty == 2.0


def test_leaves_and_grass_in_the_corridor_do_not_stop_the_robot(env: Any) -> None:
    rng = np.random.default_rng(7)
    for k in range(200):  # 20 s of 3–12 fresh 3 cm tufts per scan, 0.6–4 m ahead
        n = int(rng.integers(3, 13))
        tufts = [
            (float(rng.uniform(0.6, 4.0)), float(rng.uniform(-1.05, 1.05)), 0.03) for _ in range(n)
        ]
        assert _step(env, round(0.1 * k, 1), tufts) is F, k


def test_what_stands_beside_the_lane_or_beyond_it_is_not_in_the_way(env: Any) -> None:
    # The lane is ±(0.2159 + 0.15) m: a person 0.65 m off the centre (their near edge at
    # 0.40 m) is beside it; one 3.0 m ahead is beyond ahead_m = 2.5 m.
    for k in range(30):
        t = round(0.1 * k, 1)
        assert _step(env, t, [(1.5, 0.65, 0.25), (3.3, 0.0, 0.25)]) is F


def test_outside_the_row_or_without_row_lines_the_robot_is_never_held(env: Any) -> None:
    node, bus, _clock, bb = env
    person = (2.0, 0.0, 0.25)
    assert [_step(env, round(0.1 * k, 1), [person]) for k in range(4)] == [F, F, R, R]
    bb.set("inrow", False)  # the row ended: the turn is not this node's
    assert _step(env, 0.4, [person]) is F
    bb.set("inrow", True)
    bus.publish("/row_lines", RowLines(Header(0.5, "local"), None, None))
    assert all(_step(env, round(0.5 + 0.1 * k, 1), [person]) is F for k in range(5))
    assert node.waits_s == [pytest.approx(0.2)]


def test_a_bad_port_is_an_error_naming_the_node(env: Any) -> None:
    _node, bus, clock, bb = env
    node = GiveWayAction()
    node.bind(bb, {"ahead_m": "-1"})
    node.setup(context=BtContext.of(clock, bus, TfBuffer(), blackboard=bb))
    with pytest.raises(TreeError, match="ahead_m must be > 0"):
        for _ in node.tick():
            pass


def test_the_lane_keeps_objects_and_drops_specks() -> None:
    # In lane axes: a 0.3 m wide object 2 m ahead, a 4 cm speck 1 m ahead, and a wall
    # run beside the lane; in beam order.
    obj_c = np.linspace(-0.15, 0.15, 13)  # 2.5 cm apart
    speck_c = np.linspace(0.2, 0.24, 3)
    wall_a = np.linspace(0.5, 2.0, 20)
    along = np.concatenate([np.full(13, 2.0), np.full(3, 1.0), wall_a])
    across = np.concatenate([obj_c, speck_c, np.full(20, 1.1)])
    keep = lane_objects(along, across, ahead_m=2.5, half_lane_m=0.366, min_width_m=0.1)
    assert keep[:13].all()
    assert not keep[13:].any()
    # Two parts 0.15 m apart are two objects: each must be wide enough on its own.
    along2 = np.full(8, 2.0)
    across2 = np.array([-0.3, -0.27, -0.24, -0.21, -0.06, -0.03, 0.0, 0.03])
    keep2 = lane_objects(along2, across2, ahead_m=2.5, half_lane_m=0.366, min_width_m=0.09)
    assert keep2.tolist() == [True] * 4 + [True] * 4
    keep3 = lane_objects(along2, across2, ahead_m=2.5, half_lane_m=0.366, min_width_m=0.1)
    assert not keep3.any()


def test_an_object_is_the_same_when_it_is_near_where_it_was() -> None:
    now = np.array([[2.0, 0.0], [2.0, 0.1]])
    assert seen_before(now, [np.array([[2.1, 0.05]]), np.array([[1.95, 0.1]])])
    assert not seen_before(now, [np.array([[2.1, 0.05]]), np.array([[2.5, 0.5]])])
    assert not seen_before(now, [np.zeros((0, 2))])


def test_the_lane_follows_the_row_wherever_the_robot_and_its_laser_stand() -> None:
    # The row runs at 0.3 rad in `local` = `odom`, its centre through (5, 2); the robot
    # stands 0.2 m left of the centre, turned 0.1 rad off the row, its laser 0.12 m
    # ahead and 0.02 m left of base_link, turned 0.05 rad. Rays are cast in `local`.
    row_yaw, robot_yaw = 0.3, 0.4
    u = np.array([math.cos(row_yaw), math.sin(row_yaw)])
    n = np.array([-u[1], u[0]])
    centre = np.array([5.0, 2.0])
    robot = centre + 0.2 * n
    laser = Pose2D(0.12, 0.02, 0.05)
    c, s = math.cos(robot_yaw), math.sin(robot_yaw)
    origin = robot + np.array([c * laser.x_m - s * laser.y_m, s * laser.x_m + c * laser.y_m])

    def scan(t_s: float, person_along_m: float, person_across_m: float) -> LaserScan:
        yaw = ANGLES + robot_yaw + laser.yaw_rad
        d = np.column_stack([np.cos(yaw), np.sin(yaw)])
        ranges = np.full(N_BEAMS, np.inf)
        for side in (1.0, -1.0):  # the walls: centre ± 1.1 n, along u
            dn = d @ n
            with np.errstate(divide="ignore", invalid="ignore"):
                t = ((centre + side * HALF_CORRIDOR_M * n - origin) @ n) / dn
            ranges = np.where((t > 0) & np.isfinite(t), np.minimum(ranges, t), ranges)
        p = centre + person_along_m * u + person_across_m * n - origin
        b = d @ p
        disc = b * b - (p @ p - 0.25**2)
        t = b - np.sqrt(np.maximum(disc, 0.0))
        ranges = np.where((disc >= 0) & (t > 0), np.minimum(ranges, t), ranges)
        inc = float(ANGLES[1] - ANGLES[0])
        return LaserScan(
            Header(t_s, "laser"), float(ANGLES[0]), float(ANGLES[-1]), inc, 0.0, 0.1, 0.05,
            30.0, np.minimum(ranges, 30.0),
        )  # fmt: skip

    def statuses(person_along_m: float, person_across_m: float) -> list[Status]:
        clock, bus, tf = Clock(), Bus(), TfBuffer()
        tf.set_transform("local", "odom", Pose2D(), 0.0, static=True)
        tf.set_transform("odom", "base_link", Pose2D(robot[0], robot[1], robot_yaw), 0.0)
        tf.set_transform("base_link", "laser", laser, 0.0, static=True)
        walls = []
        for side in (1.0, -1.0):  # y = m x + q through centre ± 1.1 n
            x0, y0 = centre + side * HALF_CORRIDOR_M * n
            m = math.tan(row_yaw)
            walls.append(RowLine(m, y0 - m * x0, 0.0, 12.0))
        bus.publish("/row_lines", RowLines(Header(0.0, "local"), walls[0], walls[1]))
        bb = Blackboard()
        bb.set("inrow", True)
        node = GiveWayAction()
        node.bind(bb, {"inrow": "{inrow}"})
        node.setup(context=BtContext.of(clock, bus, tf, blackboard=bb))
        out = []
        for k in range(5):
            clock.advance_to(k * 100_000_000)
            bus.publish("/scan", scan(0.1 * k, person_along_m, person_across_m))
            for _ in node.tick():
                pass
            out.append(node.status)
        return out

    # Along the row from the robot's foot on the centre line, across from the centre.
    assert statuses(2.0, 0.0) == [F, F, R, R, R]  # on the centre, 2 m ahead
    assert statuses(2.0, -0.55) == [F, F, R, R, R]  # its near edge 0.30 m right: in the lane
    assert statuses(2.0, -0.65) == [F] * 5  # near edge 0.40 m right: beside the lane
    assert statuses(2.8, 0.0) == [F] * 5  # its near edge 2.55 m ahead: beyond the lane
