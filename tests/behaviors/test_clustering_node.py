"""``ClusteringNodeAction`` at a row's entry: the walls' sides come from the last row's
axis until the new row's averaged walls are a row (issue 12).

Walls y = ±1.4, ±4.2, ±7.0 m in ``map`` start at x = 10 m. The robot ends its turn
at (9.0, 0.2), 1 m short of them in the headland, heading 21° across the row;
``local`` is re-anchored there and ``row_ends`` counts the new row. Split by the
robot's heading line, which meets the y = 1.4 m wall 3.2 m ahead, the far plants of
one wall fall on the other's side and no pair of walls comes out (checked below);
split about the last row's axis (x, read from the averaged walls of row 1 while the
robot drove it) the two walls of the row come out along y = ±1.4 m.
"""

from __future__ import annotations

import math

import numpy as np

from tests.perception.synthetic import wall_scan
from vinenav.behaviors import ClusteringNodeAction
from vinenav.bt import Blackboard, BtContext
from vinenav.core.bus import Bus
from vinenav.core.clock import Clock
from vinenav.core.geometry import Pose2D
from vinenav.core.messages import Header, LaserScan, RowLine, RowLines
from vinenav.core.tf import TfBuffer

WALLS_M = [-7.0, -4.2, -1.4, 1.4, 4.2, 7.0]
ENTRY = Pose2D(9.0, 0.2, math.radians(21.0))


def _scan(pose: Pose2D, rng: np.random.Generator, stamp_s: float) -> LaserScan:
    return wall_scan(pose, WALLS_M, fill=0.5, rng=rng, x0_m=10.0, x1_m=40.0, stamp_s=stamp_s)


def _entry_lines(*, drove_row_1: bool, row_ends: int = 1) -> RowLines:
    """The raw lines at the entry, in ``map``, after the robot drove row 1 (or not),
    with ``row_ends`` (1: a new row) on the blackboard there."""
    clock, bus, tf = Clock(), Bus(), TfBuffer()
    node = ClusteringNodeAction()
    bb = Blackboard()
    bb.set("row_ends", 0)
    node.bind(bb, {"enable": "true", "frame_id": "local"})
    node.setup(context=BtContext.of(clock, bus, tf))
    tf.set_transform("base_link", "laser", Pose2D(), 0.0)
    rng = np.random.default_rng(3)
    if drove_row_1:  # along row 1's centre, averaged walls y = ±1.4 m (local = map)
        tf.set_transform("map", "local", Pose2D(), 0.0)
        walls = RowLines(
            Header(0.0, "local"), RowLine(0.0, 1.4, 15.0, 26.0), RowLine(0.0, -1.4, 15.0, 26.0)
        )
        for i in range(5):
            clock.advance(0.1)
            robot = Pose2D(20.0 + 0.05 * i, 0.0, 0.0)
            tf.set_transform("local", "base_link", robot, clock.now_s)
            bus.publish("/row_lines", walls)
            bus.publish("/scan", _scan(robot, rng, clock.now_s))
            for _ in node.tick():
                pass
    # the row's entry: local anchored at the robot, the new row's filter empty
    bb.set("row_ends", row_ends)
    clock.advance(5.0)
    tf.set_transform("map", "local", ENTRY, clock.now_s)
    tf.set_transform("local", "base_link", Pose2D(), clock.now_s)
    bus.publish("/row_lines", RowLines(Header(clock.now_s, "local"), None, None))
    bus.publish("/scan", _scan(ENTRY, rng, clock.now_s))
    for _ in node.tick():
        pass
    raw = bus.latest("/row_lines_raw", RowLines)
    assert raw is not None
    assert raw.header.frame_id == "local"

    def in_map(line: RowLine | None) -> RowLine | None:
        if line is None:
            return None
        ends = np.array([[x, line.m * x + line.q_m] for x in (line.x_min_m, line.x_max_m)])
        (x0, y0), (x1, y1) = ENTRY.transform_points(ends)
        m = (y1 - y0) / (x1 - x0)
        return RowLine(m, y0 - m * x0, min(x0, x1), max(x0, x1))

    return RowLines(raw.header, in_map(raw.left), in_map(raw.right))


def _along(line: RowLine | None, wall_y_m: float) -> bool:
    if line is None:
        return False
    xs = np.linspace(line.x_min_m, line.x_max_m, 5)
    return bool(np.all(np.abs(line.m * xs + line.q_m - wall_y_m) < 0.05))


def test_at_a_row_entry_the_walls_sides_come_from_the_last_rows_axis() -> None:
    lines = _entry_lines(drove_row_1=True)
    assert _along(lines.left, 1.4)
    assert _along(lines.right, -1.4)


def test_without_a_row_before_the_robots_heading_splits_the_sides() -> None:
    # the thesis' split, kept for the mission's first row: here it finds no row
    lines = _entry_lines(drove_row_1=False)
    assert not (_along(lines.left, 1.4) and _along(lines.right, -1.4))


def test_inside_a_row_the_robots_heading_splits_the_sides() -> None:
    # the same scan without a new row (row_ends unchanged): walls that stop being a row
    # inside it are split by the robot's heading, as the thesis does (the kept axis
    # lags a curved row)
    lines = _entry_lines(drove_row_1=True, row_ends=0)
    assert not (_along(lines.left, 1.4) and _along(lines.right, -1.4))
