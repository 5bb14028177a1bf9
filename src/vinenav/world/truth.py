"""Ground truth from the world's true geometry: corridors, wall lines, the allowed area.

For evaluation only (the stack never sees it). Everything is read in the world's
:class:`~vinenav.world.frame.RowFrame` — ``s`` along row 1's centre line, ``v`` to
its left — where every row's centre curve, every wall's plant line and canopy face
is a line of constant ``v`` (concentric arcs on curved rows), for any heading,
curvature, jitter and gaps the schema accepts::

    corridor c   v ∈ [v_c − w/2, v_c + w/2),  v_c = (c − 1)·w   (row c when 1 ≤ c ≤ rows)
    in a row     0 ≤ s ≤ L and between the block's outermost walls
    centre deviation of a point in row k    |v − v_k|  (exact: distance to an arc)
    along row k (metres on its centre curve, from where the mission enters it)
                 a = s·(1 − κ·v_k)          (direction +1)
                 a = (L − s)·(1 − κ·v_k)    (direction −1)
    plant line of a wall          v = v_wall (the trunks' nominal line)
    canopy face seen from row k   v = v_wall ∓ f,  f = max(canopy_thickness/2, trunk_radius)

The *allowed area* (issue 11) is the vine block grown by the headland at the row
ends and by one row spacing at the sides, less every neighbouring block: the
headland in metres at lateral offset ``v`` is ``s·(1 − κ·v)`` beyond the row end.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from vinenav.core.geometry import FloatArray
from vinenav.world.model import Row, World

IntArray = NDArray[np.int64]
BoolArray = NDArray[np.bool_]


@dataclass(frozen=True, slots=True)
class Location:
    """Row coordinates of points and where they fall.

    ``corridor`` is meaningful where ``in_block``: the corridor index (row index for
    the rows of the mission, ≤ 0 or > rows between the extra walls).
    """

    s_m: FloatArray
    v_m: FloatArray
    in_block: BoolArray
    corridor: IntArray

    def row_index(self, rows: int) -> IntArray:
        """The row each point is in (1-based), 0 outside the rows 1..``rows``."""
        inside = self.in_block & (self.corridor >= 1) & (self.corridor <= rows)
        return np.where(inside, self.corridor, 0).astype(np.int64)


class FieldTruth:
    """The true geometry of ``world`` (see the module docstring)."""

    def __init__(self, world: World) -> None:
        self.world = world
        v = world.config.vineyard
        self.spacing_m = v.row_spacing_m
        self.headland_m = v.headland_m
        self.curvature_1pm = world.frame.curvature_1pm
        self.length_m = world.frame.length_m
        self.face_offset_m = max(0.5 * v.canopy_thickness_m, v.trunk_radius_m)
        self.block = world.blocks[0]
        self.neighbours = world.blocks[1:]
        self.n_rows = len(world.rows)

    # ---------------------------------------------------------------- where
    def locate(self, xy: FloatArray) -> Location:
        """Row coordinates, block membership and corridor of map points (N, 2)."""
        pts = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
        s, v = self.world.frame.from_map(pts)
        in_block = self.block.contains(s, v)
        corridor = np.floor(v / self.spacing_m + 0.5).astype(np.int64) + 1
        return Location(s, v, in_block, corridor)

    def along_row_m(self, row: Row, s_m: FloatArray) -> FloatArray:
        """Metres along ``row``'s centre curve from where the mission enters it."""
        scale = 1.0 - self.curvature_1pm * row.v_m
        s = np.asarray(s_m, dtype=np.float64)
        along = s if row.direction > 0 else self.length_m - s
        return np.asarray(along * scale)

    def beyond_row_end_m(self, row: Row, loc: Location) -> FloatArray:
        """Metres beyond ``row``'s mission exit along the rows (≤ 0 before it), at each point."""
        scale = 1.0 - self.curvature_1pm * loc.v_m
        if row.direction > 0:
            return np.asarray((loc.s_m - self.length_m) * scale)
        return np.asarray(-loc.s_m * scale)

    def allowed(self, loc: Location) -> BoolArray:
        """True where the robot may be: our block grown by headland and a row spacing."""
        scale = 1.0 - self.curvature_1pm * loc.v_m
        head_s = self.headland_m / scale
        ok = (loc.s_m >= self.block.s_min_m - head_s) & (loc.s_m <= self.block.s_max_m + head_s)
        ok &= (loc.v_m >= self.block.v_min_m - self.spacing_m) & (
            loc.v_m <= self.block.v_max_m + self.spacing_m
        )
        for block in self.neighbours:
            ok &= ~block.contains(loc.s_m, loc.v_m)
        return np.asarray(ok)

    def allowed_outline(self, n: int = 64) -> FloatArray:
        """The allowed area's boundary (closed polyline, map) before neighbours are cut out."""
        lo = self.block.v_min_m - self.spacing_m
        hi = self.block.v_max_m + self.spacing_m
        v = np.linspace(lo, hi, n)
        head = self.headland_m / (1.0 - self.curvature_1pm * v)
        s_end = self.block.s_max_m + head
        s_start = self.block.s_min_m - head
        top = np.linspace(s_end[-1], s_start[-1], n)  # along v = hi, towards the starts
        bottom = np.linspace(s_start[0], s_end[0], n)  # along v = lo, towards the ends
        s_all = np.concatenate([s_end, top, s_start[::-1], bottom])
        v_all = np.concatenate([v, np.full(n, hi), v[::-1], np.full(n, lo)])
        return self.points(s_all, v_all)

    # ---------------------------------------------------------------- walls
    def wall_offset_m(self, wall_index: int, row: Row, *, face: bool) -> float:
        """Lateral offset ``v`` (m) of a wall's canopy face seen from ``row``, or its plant line."""
        v_wall = self.world.walls[wall_index].v_m
        if not face:
            return v_wall
        toward = -1.0 if v_wall > row.v_m else 1.0
        return v_wall + toward * self.face_offset_m

    def tangent_heading_rad(self, s_m: FloatArray) -> FloatArray:
        """Heading (rad, map) of every constant-``v`` line at ``s`` (towards +s)."""
        return self.world.frame.heading_at(s_m)

    def points(self, s_m: FloatArray, v_m: FloatArray | float) -> FloatArray:
        """Map points (N, 2) of row coordinates."""
        return self.world.frame.to_map(s_m, v_m)
