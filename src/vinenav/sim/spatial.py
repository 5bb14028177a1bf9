"""A uniform grid over circles: the spatial prefilter of the collision check.

Each circle is entered in every cell its bounding box touches. The table is a dense
``(cells, K)`` array of circle indices padded with −1, so a query over a box is one
fancy-indexing gather, with no Python loop over cells.
"""

from __future__ import annotations

import math

import numpy as np

from vinenav.core.geometry import FloatArray


class CircleGrid:
    """Circles binned into square cells of ``cell_m``."""

    def __init__(self, circles: FloatArray, cell_m: float = 1.0) -> None:
        self.cell_m = float(cell_m)
        c = np.asarray(circles, dtype=np.float64).reshape(-1, 3)
        if len(c) == 0:
            self._x0 = self._y0 = 0.0
            self._nx = self._ny = 1
            self._table = np.full((1, 1), -1, dtype=np.int64)
            return
        lo = c[:, :2] - c[:, 2:3]
        hi = c[:, :2] + c[:, 2:3]
        self._x0, self._y0 = float(lo[:, 0].min()), float(lo[:, 1].min())
        ix0 = np.floor((lo[:, 0] - self._x0) / self.cell_m).astype(np.int64)
        iy0 = np.floor((lo[:, 1] - self._y0) / self.cell_m).astype(np.int64)
        ix1 = np.floor((hi[:, 0] - self._x0) / self.cell_m).astype(np.int64)
        iy1 = np.floor((hi[:, 1] - self._y0) / self.cell_m).astype(np.int64)
        self._nx, self._ny = int(ix1.max()) + 1, int(iy1.max()) + 1
        wx, wy = ix1 - ix0 + 1, iy1 - iy0 + 1
        per = wx * wy
        owner = np.repeat(np.arange(len(c)), per)
        k = np.arange(int(per.sum())) - np.repeat(np.cumsum(per) - per, per)
        cx = ix0[owner] + k % wx[owner]
        cy = iy0[owner] + k // wx[owner]
        cell = cy * self._nx + cx
        order = np.argsort(cell, kind="stable")
        cell, owner = cell[order], owner[order]
        counts = np.bincount(cell, minlength=self._nx * self._ny)
        width = max(1, int(counts.max()))
        slot = np.arange(len(cell)) - np.repeat(np.cumsum(counts) - counts, counts)
        self._table = np.full((self._nx * self._ny, width), -1, dtype=np.int64)
        self._table[cell, slot] = owner

    def query(self, xmin: float, ymin: float, xmax: float, ymax: float) -> np.ndarray:
        """Indices (sorted, unique) of the circles whose cells overlap the box."""
        ix0 = max(0, int(np.floor((xmin - self._x0) / self.cell_m)))
        iy0 = max(0, int(np.floor((ymin - self._y0) / self.cell_m)))
        ix1 = min(self._nx - 1, int(np.floor((xmax - self._x0) / self.cell_m)))
        iy1 = min(self._ny - 1, int(np.floor((ymax - self._y0) / self.cell_m)))
        if ix0 > ix1 or iy0 > iy1:
            return np.zeros(0, dtype=np.int64)
        xs = np.arange(ix0, ix1 + 1)
        ys = np.arange(iy0, iy1 + 1)
        cells = (ys[:, None] * self._nx + xs[None, :]).ravel()
        found = self._table[cells].ravel()
        return np.unique(found[found >= 0])


class NearList:
    """The circles that can come within ``reach_m`` of a moving point (a Verlet list).

    The list holds every circle within ``reach_m + margin_m`` of a reference position
    (by the grid's cells, so a few more), and serves every query until the point has
    moved ``margin_m`` from the reference; then it is gathered anew around the point.
    A circle within ``reach_m`` of the point is always in it.
    """

    def __init__(self, circles: FloatArray, reach_m: float, *, margin_m: float = 2.0) -> None:
        self.circles = np.asarray(circles, dtype=np.float64).reshape(-1, 3)
        self.reach_m = float(reach_m)
        self.margin_m = float(margin_m)
        self._grid = CircleGrid(self.circles, cell_m=max(1.0, self.margin_m))
        self._ref: tuple[float, float] | None = None
        self._near = self.circles[:0]

    def around(self, x_m: float, y_m: float) -> FloatArray:
        """The circles (K, 3) of the list serving the point (x, y)."""
        ref = self._ref
        if ref is None or math.hypot(x_m - ref[0], y_m - ref[1]) > self.margin_m:
            r = self.reach_m + self.margin_m
            self._near = self.circles[self._grid.query(x_m - r, y_m - r, x_m + r, y_m + r)]
            self._ref = (x_m, y_m)
        return self._near
