"""A costmap with its layers: obstacles (scan), artificial walls (cloud), inflation.

The stateful wrapper of nav2_costmap_2d's ``LayeredCostmap`` around the pure
functions of :mod:`~vinenav.navigation.layers` and
:mod:`~vinenav.navigation.inflation`. The local costmap is a rolling window that
follows the robot and is re-inflated whole at each update (120 × 120 cells by
default) unless its lethal cells are those of the last inflation and the costs are
still that inflation's (then they are already the result); the global costmap is
fixed and re-inflates only the band around the cells whose lethal state changed
since the last update; it rasterises the wall cloud at its own updates, since each
cloud replaces the previous one and only the newest can matter then.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from vinenav.core.geometry import Pose2D
from vinenav.core.messages import LaserScan
from vinenav.navigation.config import CostmapConfig
from vinenav.navigation.costmap import Costmap2D, footprint_outline, inscribed_radius_m
from vinenav.navigation.inflation import inflate_region, inflate_with_table, inflation_table
from vinenav.navigation.layers import (
    bbox_of_cells,
    points_to_cells,
    scan_clear_cells,
    scan_endpoints,
    shift_grid,
)

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]


class LayeredCostmap:
    """One costmap (local or global) and the state of its layers."""

    def __init__(self, config: CostmapConfig) -> None:
        self.config = config
        self.costmap = Costmap2D.empty(
            config.global_frame,
            config.origin_x_m,
            config.origin_y_m,
            config.width_m,
            config.height_m,
            config.resolution_m,
        )
        shape = self.costmap.costs.shape
        self._obstacles = np.zeros(shape, dtype=bool)
        self._cloud = np.zeros(shape, dtype=bool)
        self._lethal = np.zeros(shape, dtype=bool)
        self._cloud_xy: FloatArray = np.zeros((0, 2))
        self._cloud_cells: IntArray = np.zeros(0, dtype=np.intp)
        self._dirty: list[IntArray] = []
        self.inscribed_radius_m = inscribed_radius_m(config.footprint)
        self.outline_m = footprint_outline(config.footprint, config.resolution_m)
        infl = config.inflation_layer
        self._table = inflation_table(
            resolution_m=config.resolution_m,
            inscribed_radius_m=self.inscribed_radius_m,
            inflation_radius_m=infl.inflation_radius_m,
            cost_scaling_factor=infl.cost_scaling_factor,
        )
        # Rolling window: the lethal grid and the costs of the last inflation, and the
        # (cloud version, origin) the cloud was last rasterised for.
        self._inflated_from = self._lethal.copy()
        self._inflated_costs = self.costmap.costs.copy()
        self._cloud_version = 0
        self._rasterised_for: tuple[int, float, float] | None = None
        # Fixed grid: a cloud received since the last rasterisation.
        self._cloud_pending = False
        #: Stamp (s) of the last scan folded in, None before the first.
        self.last_scan_stamp_s: float | None = None
        #: Cleared entirely since the last update (Nav2 ``ObstacleLayer::reset``):
        #: not current until :meth:`update_costs` has run again.
        self.was_reset = False

    def is_current(self, now_s: float) -> bool:
        """Nav2's ``Costmap2DROS::isCurrent``: the scan source updated within its
        ``expected_update_rate`` (always, when that is 0 or the layer is off), and
        no whole clearing since the last update (``ObstacleLayer::reset`` sets
        ``current_`` false until the next ``updateBounds``)."""
        if self.was_reset:
            return False
        layer = self.config.obstacle_layer
        if not layer.enabled or layer.expected_update_rate <= 0.0:
            return True
        last = self.last_scan_stamp_s
        return last is not None and now_s - last <= layer.expected_update_rate + 1e-9

    @property
    def frame(self) -> str:
        """Frame of the grid."""
        return self.config.global_frame

    @property
    def lethal(self) -> NDArray[np.bool_]:
        """Cells marked by any obstacle source."""
        self._flush_cloud()
        return self._lethal

    def _flush_cloud(self) -> None:
        """Fixed grid: rasterise the newest cloud if one arrived since the last time."""
        if self._cloud_pending:
            self._cloud_pending = False
            self._rasterise_cloud()

    def _refresh_lethal(self, cells: IntArray | None = None) -> None:
        # lethal == obstacles | cloud holds everywhere outside ``cells``, so a whole-grid
        # refresh gives the same grid; it is the cheaper one for many cells.
        if cells is None or len(cells) * 4 >= self._lethal.size:
            np.logical_or(self._obstacles, self._cloud, out=self._lethal)
            return
        self._lethal.reshape(-1)[cells] = (
            self._obstacles.reshape(-1)[cells] | self._cloud.reshape(-1)[cells]
        )

    def update_origin(self, x_m: float, y_m: float) -> None:
        """Rolling window: centre the grid on (x, y), keeping the marks that stay inside."""
        cm = self.costmap
        res = cm.resolution_m
        new_ox = x_m - cm.size_x * res / 2.0
        new_oy = y_m - cm.size_y * res / 2.0
        dx = round((new_ox - cm.origin_x_m) / res)
        dy = round((new_oy - cm.origin_y_m) / res)
        if dx == 0 and dy == 0:
            return
        cm.origin_x_m += dx * res
        cm.origin_y_m += dy * res
        self._obstacles = shift_grid(self._obstacles, dx, dy)
        self._refresh_lethal()

    @property
    def recentres(self) -> bool:
        """True for a fixed grid that recentres near its edge (``recentre_within_m``)."""
        return not self.config.rolling_window and self.config.recentre_within_m > 0.0

    def recentre_near_edge(self, x_m: float, y_m: float) -> bool:
        """Fixed grid with ``recentre_within_m``: when (x, y) is that near an edge, move
        the grid (whole cells) to centre it there, keeping the marks still inside, and
        re-cost it whole. True when it moved.

        For a frame that drifts (odometry without GNSS: position agnostic's ``map``)
        the robot's estimate can wander off a grid sized for the field (192 m after
        700 m of a ``hard`` trial), and every goal beyond the edge fails (Nav2
        ``GOAL_OUTSIDE_MAP``); the grid moves with it, rarely, instead of rolling at
        every update."""
        if not self.recentres:
            return False
        within = self.config.recentre_within_m
        cm = self.costmap
        x1 = cm.origin_x_m + cm.size_x * cm.resolution_m
        y1 = cm.origin_y_m + cm.size_y * cm.resolution_m
        margin = min(x_m - cm.origin_x_m, x1 - x_m, y_m - cm.origin_y_m, y1 - y_m)
        if margin > within:
            return False
        self._flush_cloud()
        old_x, old_y = cm.origin_x_m, cm.origin_y_m
        self.update_origin(x_m, y_m)  # shifts the scan marks, refreshes lethal
        if (cm.origin_x_m, cm.origin_y_m) == (old_x, old_y):
            return False
        self._rasterise_cloud()
        self._dirty = [np.arange(cm.costs.size, dtype=np.intp)]
        self.update_costs()
        return True

    def update_scan(self, scan: LaserScan, T_frame_laser: Pose2D) -> None:
        """Clear free space along the beams, then mark the returns (ObstacleLayer)."""
        layer = self.config.obstacle_layer
        if not layer.enabled:
            return
        self.last_scan_stamp_s = scan.header.stamp_s
        cm = self.costmap
        shape = cm.costs.shape
        grid_origin = (cm.origin_x_m, cm.origin_y_m)
        dirs, clear_len, hits_xy, _ = scan_endpoints(scan, T_frame_laser, layer)
        flat = self._obstacles.reshape(-1)
        if layer.clearing:
            cleared = scan_clear_cells(
                np.array([T_frame_laser.x_m, T_frame_laser.y_m]),
                dirs,
                clear_len,
                start_m=layer.raytrace_min_range_m,
                max_range_m=layer.raytrace_max_range_m,
                angle_increment_rad=scan.angle_increment_rad,
                grid_origin_xy=grid_origin,
                resolution_m=cm.resolution_m,
                shape=shape,
            )
            if self.config.rolling_window:
                # Re-inflated whole: no need to know which cells changed.
                flat[cleared] = False
            else:
                cleared = cleared[flat[cleared]]
                flat[cleared] = False
                self._dirty.append(cleared)
            self._refresh_lethal(cleared)
        if layer.marking:
            marked = points_to_cells(hits_xy, grid_origin, cm.resolution_m, shape)
            if not self.config.rolling_window:
                self._dirty.append(marked[~flat[marked]])
            flat[marked] = True
            self._refresh_lethal(marked)

    def update_cloud(self, points_xy: FloatArray) -> None:
        """Replace the artificial wall points (frame of the grid) with a new cloud."""
        if not self.config.point_cloud_layer.enabled:
            return
        self._cloud_xy = np.asarray(points_xy, dtype=np.float64).reshape(-1, 2)
        self._cloud_version += 1
        if not self.config.rolling_window:
            # Rasterised when the costs are next computed (or the lethal grid read):
            # clouds replace each other, so the ones in between never matter.
            self._cloud_pending = True

    def update_costs(self) -> None:
        """The map update's last step: the master costs from the layers (InflationLayer
        last); the map is current again after a whole clearing."""
        self.was_reset = False
        self._recost()

    def _recost(self) -> None:
        cm = self.costmap
        infl = self.config.inflation_layer
        if self.config.rolling_window:
            key = (self._cloud_version, cm.origin_x_m, cm.origin_y_m)
            if key != self._rasterised_for:
                self._rasterise_cloud()
                self._rasterised_for = key
            self._dirty.clear()
            lethal = self.lethal
            if np.array_equal(lethal, self._inflated_from) and np.array_equal(
                cm.costs, self._inflated_costs
            ):
                return  # the costs are already those of these lethal cells
            if infl.enabled:
                cm.costs = inflate_with_table(lethal, self._table)
            else:
                cm.costs = np.where(lethal, np.uint8(254), np.uint8(0)).astype(np.uint8)
            np.copyto(self._inflated_from, lethal)
            np.copyto(self._inflated_costs, cm.costs)
            return
        self._flush_cloud()
        if not self._dirty:
            return
        bbox = bbox_of_cells(np.concatenate(self._dirty), cm.size_x)
        self._dirty.clear()
        if bbox is None:
            return
        lethal = self.lethal
        if infl.enabled:
            inflate_region(
                lethal,
                cm.costs,
                bbox,
                resolution_m=cm.resolution_m,
                inscribed_radius_m=self.inscribed_radius_m,
                inflation_radius_m=infl.inflation_radius_m,
                cost_scaling_factor=infl.cost_scaling_factor,
            )
        else:
            iy0, iy1, ix0, ix1 = bbox
            cm.costs[iy0:iy1, ix0:ix1] = np.where(lethal[iy0:iy1, ix0:ix1], 254, 0)

    def clear_entirely(self) -> None:
        """Nav2 ``clear_entirely_*_costmap``: forget every mark of every layer.

        The map is not current again (:meth:`is_current`) until its next update,
        which marks the newest wall cloud again (and the navigator folds the newest
        scan): Nav2's observation buffers keep their last observation through a reset.
        """
        self.was_reset = True
        self._obstacles[:] = False
        self._cloud[:] = False
        self._lethal[:] = False
        self._cloud_cells = np.zeros(0, dtype=np.intp)
        self._cloud_version += 1  # rolling window: rasterised again at the next update
        self._cloud_pending = not self.config.rolling_window and len(self._cloud_xy) > 0
        self._dirty.clear()
        self.costmap.costs[:] = 0

    def clear_area(
        self, center_x_m: float, center_y_m: float, reset_distance_m: float, *, inside: bool
    ) -> None:
        """Nav2 ``clearRegion``: forget the obstacle-layer marks inside (``inside``) or
        outside the square of side ``reset_distance_m`` centred on the point, then re-cost.

        As ``CostmapLayer::clearArea``, the square holds the cells strictly between
        the cells of its corners (``worldToMapNoBounds``).
        """
        cm = self.costmap
        res = cm.resolution_m
        half = reset_distance_m / 2.0
        x0 = int((center_x_m - half - cm.origin_x_m) / res)
        y0 = int((center_y_m - half - cm.origin_y_m) / res)
        x1 = int((center_x_m - half + reset_distance_m - cm.origin_x_m) / res)
        y1 = int((center_y_m - half + reset_distance_m - cm.origin_y_m) / res)
        ny, nx = cm.costs.shape
        box = np.zeros_like(self._obstacles)
        box[max(y0 + 1, 0) : max(min(y1, ny), 0), max(x0 + 1, 0) : max(min(x1, nx), 0)] = True
        cleared = self._obstacles & (box if inside else ~box)
        changed = np.flatnonzero(cleared)
        if len(changed) == 0:
            return
        self._obstacles[cleared] = False
        self._refresh_lethal(changed)
        self._dirty.append(changed)
        self._recost()  # a region's clearing leaves ``was_reset`` as it was (Nav2)

    def _rasterise_cloud(self) -> None:
        cm = self.costmap
        cells = points_to_cells(
            self._cloud_xy, (cm.origin_x_m, cm.origin_y_m), cm.resolution_m, cm.costs.shape
        )
        flat = self._cloud.reshape(-1)
        if self.config.rolling_window:
            flat[:] = False
            flat[cells] = True
            self._refresh_lethal()
            return
        # The cloud grid is True exactly on the (sorted, unique) previous cells: the
        # set differences come from it, in sorted order as np.setdiff1d gives them.
        cells = np.unique(cells)
        old = self._cloud_cells
        added = cells[~flat[cells]]
        flat[old] = False
        flat[cells] = True
        removed = old[~flat[old]]
        self._cloud_cells = cells
        changed = np.concatenate([removed, added])
        self._dirty.append(changed)
        self._refresh_lethal(changed)
