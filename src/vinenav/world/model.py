"""The vineyard world: circles for the simulator, ground truth for the evaluation.

Layout (top view, ``heading_deg = 0``, ``rows = 3``, ``extra_walls = 1``)::

      y ↑   wall 5  ─────────────────────────   (extra)
            wall 4  ═════════════════════════
                       row 3  ←  ←  ←            serpentine (§4.2.2):
            wall 3  ═════════════════════════    row 1 start → end,
                       row 2  →  →  →  (dir −1: ←)  row 2 end → start, …
            wall 2  ═════════════════════════
             (0,0) ●  row 1  →  →  →  end
            wall 1  ═════════════════════════
            wall 0  ─────────────────────────   (extra)
                                              → x

Row 1's centre line starts at the map origin and runs along ``heading_deg``; rows
2..N lie to its left (the robot starts in the right-most row and turns left,
§4.2.2). Walls are numbered from the right, 0 … ``rows + 2·extra_walls``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

import numpy as np

from vinenav.core.geodesy import GeodeticPoint, enu_to_geodetic, enu_to_geodetic_many
from vinenav.core.geometry import FloatArray, Pose2D, wrap_angle
from vinenav.io.config import load_config
from vinenav.world.blocks import Block, neighbour_block
from vinenav.world.config import WorldConfig
from vinenav.world.frame import RowFrame
from vinenav.world.layout import CircleKind, WallCircles, generate_wall, wall_offsets_m

#: Angular step (rad) between centre-line samples of curved rows.
_ARC_STEP_RAD = 0.01

WaypointKind = Literal["start", "end"]


#: ``circle_walls`` value of the circles of a neighbouring block.
NEIGHBOUR_WALL = -2


def _circles(frame: RowFrame, wall: WallCircles, s0_m: float) -> FloatArray:
    """(N, 3) x_m, y_m, radius_m in map of a wall generated from ``s = s0_m``."""
    if not len(wall.radius_m):
        return np.zeros((0, 3))
    s = wall.s_m if s0_m == 0.0 else wall.s_m + s0_m
    return np.column_stack([frame.to_map(s, wall.v_m), wall.radius_m])


def _line_s(frame: RowFrame) -> FloatArray:
    n = max(2, math.ceil(abs(frame.curvature_1pm) * frame.length_m / _ARC_STEP_RAD) + 1)
    return np.linspace(0.0, frame.length_m, n)


@dataclass(frozen=True)
class Row:
    """One corridor between two walls, with its ground-truth centre line (§4.3.1).

    ``start_xy``/``end_xy`` are the centre line's ends at ``s = 0`` and ``s = L``;
    ``direction`` is +1 if the mission drives the row from start to end, −1 if from
    end to start (serpentine coverage). ``heading_rad`` is the centre line's heading
    at ``start_xy``, pointing towards ``end_xy``.
    """

    index: int
    v_m: float
    frame: RowFrame = field(repr=False)
    centerline: FloatArray = field(repr=False)
    start_xy: FloatArray
    end_xy: FloatArray
    heading_rad: float
    direction: int
    length_m: float
    width_m: float
    right_wall: int
    left_wall: int

    def offset_from_centerline(self, points: FloatArray) -> FloatArray:
        """Signed offset (m) of map points (N, 2) from the centre line, + = left of start→end."""
        _s, v = self.frame.from_map(points)
        return v - self.v_m

    def distance_to_centerline(self, points: FloatArray) -> FloatArray:
        """Euclidean distance (m) of map points (N, 2) to the centre line (exact for arcs).

        Beside the row the distance is the lateral offset; beyond its ends, the
        distance to the nearer end point.
        """
        pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
        s, v = self.frame.from_map(pts)
        inside = np.abs(v - self.v_m)
        to_start = np.hypot(pts[:, 0] - self.start_xy[0], pts[:, 1] - self.start_xy[1])
        to_end = np.hypot(pts[:, 0] - self.end_xy[0], pts[:, 1] - self.end_xy[1])
        return np.where(
            s < 0.0, to_start, np.where(s > self.frame.length_m, to_end, inside)
        ).astype(np.float64)

    def entry_xy(self) -> FloatArray:
        """Where the mission enters the row (start or end, by ``direction``)."""
        return self.start_xy if self.direction > 0 else self.end_xy

    def exit_xy(self) -> FloatArray:
        """Where the mission leaves the row."""
        return self.end_xy if self.direction > 0 else self.start_xy


@dataclass(frozen=True)
class Wall:
    """One vine wall; ``line`` (M, 2) is the centre of its canopy band in map."""

    index: int
    v_m: float
    line: FloatArray = field(repr=False)


@dataclass(frozen=True, slots=True)
class MissionWaypoint:
    """A row entry or exit in mission order, in map and in WGS84 (§3.3.3)."""

    row: int
    kind: WaypointKind
    x_m: float
    y_m: float
    point: GeodeticPoint


class World:
    """A generated vineyard: circles, rows, walls and geodetic origin."""

    def __init__(
        self,
        config: WorldConfig,
        circles: FloatArray,
        circle_kinds: np.ndarray,
        circle_walls: np.ndarray,
        rows: list[Row],
        walls: list[Wall],
        frame: RowFrame,
        blocks: list[Block],
    ) -> None:
        self.config = config
        self.circles = circles
        self.circle_kinds = circle_kinds
        self.circle_walls = circle_walls
        self.rows = rows
        self.walls = walls
        self.frame = frame
        self.blocks = blocks
        """Our block (index 0) and the neighbours (world file ``neighbours:``)."""
        for array in (circles, circle_kinds, circle_walls):
            array.setflags(write=False)

    @property
    def name(self) -> str:
        """The world's name (world file ``name``)."""
        return self.config.name

    @property
    def origin(self) -> GeodeticPoint:
        """WGS84 position of map (0, 0)."""
        o = self.config.origin
        return GeodeticPoint(o.latitude, o.longitude, o.altitude)

    @classmethod
    def from_config(cls, config: WorldConfig) -> World:
        """Generate the world described by ``config`` (same seed → same layout)."""
        v = config.vineyard
        frame = RowFrame(math.radians(v.heading_deg), v.curvature_1pm, v.row_length_m)
        rng = np.random.default_rng(config.seed)
        offsets = wall_offsets_m(v)
        parts_c: list[FloatArray] = []
        parts_k: list[np.ndarray] = []
        parts_w: list[np.ndarray] = []
        walls: list[Wall] = []
        line_s = _line_s(frame)
        for index, v_m in enumerate(offsets):
            generated = generate_wall(frame.length_m, frame.curvature_1pm, v, float(v_m), rng)
            parts_c.append(_circles(frame, generated, 0.0))
            parts_k.append(generated.kinds)
            parts_w.append(np.full(len(generated.kinds), index, dtype=np.int32))
            walls.append(Wall(index, float(v_m), frame.to_map(line_s, float(v_m))))
        ours = Block(0, 0.0, frame.length_m, np.asarray(offsets, dtype=np.float64))
        blocks = [ours]
        for n, neighbour in enumerate(config.neighbours, start=1):
            block = neighbour_block(n, neighbour, ours, v)
            blocks.append(block)
            for v_m in block.wall_v_m:
                generated = generate_wall(block.length_m, frame.curvature_1pm, v, float(v_m), rng)
                parts_c.append(_circles(frame, generated, block.s_min_m))
                parts_k.append(generated.kinds)
                parts_w.append(np.full(len(generated.kinds), NEIGHBOUR_WALL, dtype=np.int32))
        if config.obstacles:
            obstacles = np.array([[o.x_m, o.y_m, o.radius_m] for o in config.obstacles])
            parts_c.append(obstacles)
            parts_k.append(np.full(len(obstacles), CircleKind.OBSTACLE, dtype=np.int8))
            parts_w.append(np.full(len(obstacles), -1, dtype=np.int32))
        rows = []
        for i in range(1, v.rows + 1):
            v_row = (i - 1) * v.row_spacing_m
            line = frame.to_map(line_s, v_row)
            rows.append(
                Row(
                    index=i,
                    v_m=v_row,
                    frame=frame,
                    centerline=line,
                    start_xy=line[0].copy(),
                    end_xy=line[-1].copy(),
                    heading_rad=wrap_angle(frame.heading_rad),
                    direction=1 if i % 2 == 1 else -1,
                    length_m=v.row_length_m * (1.0 - v.curvature_1pm * v_row),
                    width_m=v.row_spacing_m,
                    right_wall=v.extra_walls + i - 1,
                    left_wall=v.extra_walls + i,
                )
            )
        return cls(
            config,
            np.concatenate(parts_c),
            np.concatenate(parts_k),
            np.concatenate(parts_w),
            rows,
            walls,
            frame,
            blocks,
        )

    def with_layout_seed(self, seed: int | None) -> World:
        """This world with another layout seed (None or its own: itself)."""
        if seed is None or seed == self.config.seed:
            return self
        return World.from_config(self.config.model_copy(update={"seed": seed}))

    def mission_order(self) -> list[int]:
        """The rows in the order a serpentine from the start row covers them (§4.2.2).

        The start row first, then the rows on the side of it that holds more rows
        (the left, rows start+1…N, on a tie: the thesis turns left first), nearest
        first; a serpentine from a middle row cannot reach the other side. From the
        right-most row (the thesis' start): 1, 2, …, N.
        """
        start = self.config.start.row
        n = len(self.rows)
        left = list(range(start + 1, n + 1))
        right = list(range(start - 1, 0, -1))
        return [start, *(left if len(left) >= len(right) else right)]

    def row(self, index: int) -> Row:
        """Row ``index`` (1-based)."""
        return self.rows[index - 1]

    def start_pose(self) -> Pose2D:
        """The robot's true start pose in map, from the world file's ``start``."""
        st = self.config.start
        row = self.row(st.row)
        d = row.direction
        length = self.frame.length_m
        scale = 1.0 - self.frame.curvature_1pm * row.v_m
        s0 = (0.0 if d > 0 else length) + d * st.distance_into_row_m / scale
        v0 = row.v_m + d * st.lateral_offset_m
        xy = self.frame.to_map(s0, v0)[0]
        yaw = float(self.frame.heading_at(s0)) + (0.0 if d > 0 else math.pi)
        return Pose2D(float(xy[0]), float(xy[1]), wrap_angle(yaw + math.radians(st.yaw_offset_deg)))

    def mission_waypoints(self) -> list[MissionWaypoint]:
        """Entry and exit of every row in serpentine mission order (§3.3.3, §4.2.2).

        The order is :meth:`mission_order`: the start row first (row 1 in the thesis).

        ``kind`` is ``start`` where the mission enters a row and ``end`` where it leaves.
        """
        out: list[MissionWaypoint] = []
        for row in (self.row(i) for i in self.mission_order()):
            ends: tuple[tuple[WaypointKind, FloatArray], ...] = (
                ("start", row.entry_xy()),
                ("end", row.exit_xy()),
            )
            for kind, xy in ends:
                x, y = float(xy[0]), float(xy[1])
                out.append(
                    MissionWaypoint(row.index, kind, x, y, enu_to_geodetic(self.origin, x, y))
                )
        return out

    def outline_rows(self, step_m: float = 2.0) -> list[list[GeodeticPoint]]:
        """Per row, WGS84 points along its centre line, about ``step_m`` apart, ends
        included: the field's outline as the field file gives it. A curved row bulges
        beyond the chord of its ends (the waypoints) by its sagitta, L²κ/8, and is
        longer than that chord."""
        out: list[list[GeodeticPoint]] = []
        for row in self.rows:
            line = row.centerline
            seg = np.hypot(*np.diff(line, axis=0).T)
            arc = np.concatenate(([0.0], np.cumsum(seg)))
            marks = np.arange(0.0, float(arc[-1]), step_m)
            keep = np.unique(np.append(np.searchsorted(arc, marks), len(line) - 1))
            out.append(enu_to_geodetic_many(self.origin, line[keep, 0], line[keep, 1]))
        return out

    def outline_points(self, step_m: float = 2.0) -> list[GeodeticPoint]:
        """:meth:`outline_rows`, every row's points in one list."""
        return [p for row in self.outline_rows(step_m) for p in row]

    def waypoints(self) -> list[GeodeticPoint]:
        """WGS84 entry and exit of every row, in mission order (the GNSS baseline's file)."""
        return [w.point for w in self.mission_waypoints()]

    def to_row_coords(self, points: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Row coordinates (s along row 1, v left of it) of map points (N, 2)."""
        return self.frame.from_map(points)

    def in_vine_block(self, points: FloatArray) -> np.ndarray:
        """True for map points (N, 2) inside a vine block (ours or a neighbour, under canopy)."""
        s, v = self.frame.from_map(points)
        inside = self.blocks[0].contains(s, v)
        for block in self.blocks[1:]:
            inside |= block.contains(s, v)
        return inside

    def bounds(self) -> tuple[float, float, float, float]:
        """(xmin, ymin, xmax, ymax) in map of every circle and the headlands around them."""
        head = self.config.vineyard.headland_m
        s = np.linspace(-head, self.frame.length_m + head, 64)
        lo, hi = self.walls[0].v_m, self.walls[-1].v_m
        edge = np.concatenate([self.frame.to_map(s, lo), self.frame.to_map(s, hi)])
        c = self.circles
        xmin = min(float(edge[:, 0].min()), float((c[:, 0] - c[:, 2]).min()))
        ymin = min(float(edge[:, 1].min()), float((c[:, 1] - c[:, 2]).min()))
        xmax = max(float(edge[:, 0].max()), float((c[:, 0] + c[:, 2]).max()))
        ymax = max(float(edge[:, 1].max()), float((c[:, 1] + c[:, 2]).max()))
        return xmin, ymin, xmax, ymax


def load_world(path: str | Path | None = None) -> World:
    """Load a world file (None = the built-in ``thesis`` world); bad files raise ConfigError."""
    config = WorldConfig() if path is None else load_config(WorldConfig, path)
    return World.from_config(config)
