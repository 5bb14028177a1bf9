"""The 2D cost grid and its cost values (nav2_costmap_2d ``Costmap2D``).

Costs are ``uint8`` in Nav2's convention: 0 free, 1–252 inflated, 253 inscribed
(the robot's centre there means a collision for a circle of the inscribed radius),
254 lethal (an obstacle), 255 unknown. Cell ``(iy, ix)`` covers
``[origin + i·res, origin + (i+1)·res)``; arrays are indexed ``[iy, ix]``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

FREE_SPACE = 0
MAX_NON_OBSTACLE = 252
INSCRIBED_INFLATED_OBSTACLE = 253
LETHAL_OBSTACLE = 254
NO_INFORMATION = 255

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]
CostArray = NDArray[np.uint8]


@dataclass(slots=True)
class Costmap2D:
    """A cost grid in ``frame``: origin (m) of its lower-left corner and resolution."""

    frame: str
    origin_x_m: float
    origin_y_m: float
    resolution_m: float
    costs: CostArray

    @staticmethod
    def empty(
        frame: str,
        origin_x_m: float,
        origin_y_m: float,
        width_m: float,
        height_m: float,
        resolution_m: float,
    ) -> Costmap2D:
        """A free grid of ``width_m × height_m`` with its lower-left corner at the origin."""
        nx = max(1, round(width_m / resolution_m))
        ny = max(1, round(height_m / resolution_m))
        return Costmap2D(
            frame, origin_x_m, origin_y_m, resolution_m, np.zeros((ny, nx), dtype=np.uint8)
        )

    @property
    def size_x(self) -> int:
        """Cells along x."""
        return int(self.costs.shape[1])

    @property
    def size_y(self) -> int:
        """Cells along y."""
        return int(self.costs.shape[0])

    def world_to_map(self, xy_m: FloatArray) -> tuple[IntArray, IntArray, NDArray[np.bool_]]:
        """Cell indices ``(ix, iy)`` of (N, 2) points and a mask of those inside the grid."""
        pts = np.asarray(xy_m, dtype=np.float64).reshape(-1, 2)
        ix = np.floor((pts[:, 0] - self.origin_x_m) / self.resolution_m).astype(np.intp)
        iy = np.floor((pts[:, 1] - self.origin_y_m) / self.resolution_m).astype(np.intp)
        inside = (ix >= 0) & (ix < self.size_x) & (iy >= 0) & (iy < self.size_y)
        return ix, iy, inside

    def map_to_world(self, ix: IntArray | int, iy: IntArray | int) -> FloatArray:
        """Centres (m) of cells ``(ix, iy)`` as an (N, 2) array."""
        x = self.origin_x_m + (np.asarray(ix, dtype=np.float64) + 0.5) * self.resolution_m
        y = self.origin_y_m + (np.asarray(iy, dtype=np.float64) + 0.5) * self.resolution_m
        return np.column_stack([np.atleast_1d(x), np.atleast_1d(y)])

    def cost_at(self, xy_m: FloatArray) -> NDArray[np.uint8]:
        """Cost of the cells under (N, 2) points; outside the grid counts as unknown."""
        pts = np.asarray(xy_m, dtype=np.float64).reshape(-1, 2)
        return self.cost_at_xy(pts[:, 0], pts[:, 1])

    def cost_at_point(self, x_m: float, y_m: float) -> int:
        """:meth:`cost_at` of one point, in Python floats (the same IEEE arithmetic)."""
        ix = math.floor((x_m - self.origin_x_m) / self.resolution_m)
        iy = math.floor((y_m - self.origin_y_m) / self.resolution_m)
        if 0 <= ix < self.size_x and 0 <= iy < self.size_y:
            return int(self.costs[iy, ix])
        return NO_INFORMATION

    def cost_at_xy(self, x_m: FloatArray, y_m: FloatArray) -> NDArray[np.uint8]:
        """:meth:`cost_at` for coordinates given as two arrays of any (equal) shape."""
        nx, ny = self.size_x, self.size_y
        ix = np.floor((x_m - self.origin_x_m) / self.resolution_m).astype(np.intp)
        iy = np.floor((y_m - self.origin_y_m) / self.resolution_m).astype(np.intp)
        # Negative indices read as unsigned exceed any grid size: two comparisons.
        inside = (ix.view(np.uintp) < nx) & (iy.view(np.uintp) < ny)
        if inside.all():
            out: NDArray[np.uint8] = self.costs[iy, ix]
            return out
        out = np.full(ix.shape, NO_INFORMATION, dtype=np.uint8)
        out[inside] = self.costs[iy[inside], ix[inside]]
        return out


def footprint_outline(
    footprint: tuple[tuple[float, float], ...] | FloatArray, spacing_m: float
) -> FloatArray:
    """Points every ``spacing_m`` along the closed footprint polygon (robot frame).

    Nav2's ``footprintCostAtPose`` takes the maximum cost along the outline's edges;
    sampling the edges at the grid resolution visits the same cells.
    """
    poly = np.asarray(footprint, dtype=np.float64)
    nxt = np.roll(poly, -1, axis=0)
    lengths = np.hypot(*(nxt - poly).T)
    counts = np.maximum(1, np.ceil(lengths / spacing_m).astype(int))
    seg = np.repeat(np.arange(len(poly)), counts)
    start = np.concatenate([[0], np.cumsum(counts)[:-1]])
    t = (np.arange(counts.sum()) - np.repeat(start, counts)) / np.repeat(counts, counts)
    out: FloatArray = poly[seg] + (nxt[seg] - poly[seg]) * t[:, None]
    return out


def footprint_cost(costmap: Costmap2D, outline_m: FloatArray, poses: FloatArray) -> FloatArray:
    """Max cost along the footprint outline at each of (M, 3) poses (x, y, yaw).

    Cells outside the grid count as :data:`NO_INFORMATION`.
    """
    poses = np.asarray(poses, dtype=np.float64).reshape(-1, 3)
    c, s = np.cos(poses[:, 2]), np.sin(poses[:, 2])
    ox, oy = outline_m[:, 0], outline_m[:, 1]
    x = poses[:, 0:1] + c[:, None] * ox[None, :] - s[:, None] * oy[None, :]
    y = poses[:, 1:2] + s[:, None] * ox[None, :] + c[:, None] * oy[None, :]
    out: FloatArray = costmap.cost_at_xy(x, y).max(axis=1).astype(np.float64)
    return out


def inscribed_radius_m(footprint: tuple[tuple[float, float], ...]) -> float:
    """Distance (m) from the origin to the nearest footprint edge (Nav2 inscribed radius)."""
    poly = np.asarray(footprint, dtype=np.float64)
    nxt = np.roll(poly, -1, axis=0)
    d = nxt - poly
    t = np.clip(-(poly * d).sum(axis=1) / np.maximum((d * d).sum(axis=1), 1e-12), 0.0, 1.0)
    closest = poly + d * t[:, None]
    return float(np.hypot(*closest.T).min())


def cells_within(radius_m: float, resolution_m: float) -> int:
    """Nav2 ``cellDistance``: ceil(radius / resolution) cells."""
    return max(0, math.ceil(radius_m / resolution_m - 1e-9))
