"""The headland ahead: where the walls on each side end in free ground (issue 12, §3.4.4).

The thesis ends a row when the robot nears the far end (x_max) of its wall lines
(§3.4.4). That reads the row's end from the lines' extent, which fails in two common
vineyards: an aligned neighbouring block (the lines run on across the headland into
the next block's walls) and curved rows (x_max is measured along the navigation
frame's x axis, which no longer runs along the row). This test reads the end from the
scan itself, in the row's own axes at the robot::

        left side band   ▓▓▓▓▓▓▓▓▓▓▓▓▓▓▓▓▓▓▓▓▓▓░░░░░░░░░░░░░  ▓▓▓▓ (next block)
                         adjacent wall … own left wall  ↑ free ≥ headland_min_m
        robot ●──► s     ───────────────────────────── e ──────────────►
                         own right wall … adjacent wall
        right side band  ▓▓▓▓▓▓▓▓▓▓▓▓▓▓▓▓▓▓▓▓▓▓░░░░░░░░░░░░░  ▓▓▓▓

Each side's band runs across the robot's own wall and the wall beyond it (one row
spacing, measured as d0 + d1). Along the row it is cut in bins; a bin is occupied
when it holds ``min_bin_points`` returns. A side's wall end ``e`` is the start of the
first run of free bins at least ``headland_min_m`` long (``near_end_min_m`` once the
robot is near the plan's row end: see :class:`~vinenav.perception.config.HeadlandConfig`).
Free ground on both sides,
across two walls each, is what a headland is: a gap of missing plants in one wall
still shows the wall behind it, and whatever stands beyond the free stretch (a
neighbouring block) does not matter. The band is ±``band_margin_m`` wider than the
walls, which also holds a wall that bends away from the row's tangent by
κ·s²/2 (0.17 m at 2.6 m ahead for κ = 0.05 1/m): curvature alone does not empty it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from vinenav.core.geometry import Pose2D, wrap_angle
from vinenav.core.messages import LaserScan, RowLine, RowLines
from vinenav.perception.box_filter import valid_beams
from vinenav.perception.config import HeadlandConfig
from vinenav.perception.line_fit import signed_lateral_offset_m
from vinenav.perception.projection import transform_xy
from vinenav.perception.row_filter import line_heading_rad

FloatArray = NDArray[np.float64]


@dataclass(frozen=True, slots=True)
class WallAxes:
    """The row at the robot, in the robot's frame.

    ``heading_rad``: the row direction relative to the robot's heading (the travel
    direction, |heading| < π/2); ``left_m``/``right_m``: distances to the walls.
    """

    heading_rad: float
    left_m: float
    right_m: float

    @property
    def spacing_m(self) -> float:
        """The row spacing the robot measures (wall to wall)."""
        return self.left_m + self.right_m


@dataclass(frozen=True, slots=True)
class HeadlandView:
    """Along-row distance (m) from the robot to each side's wall end (inf: not ending)."""

    left_end_m: float
    right_end_m: float

    @property
    def end_m(self) -> float:
        """Where both sides have ended: the farther of the two ends."""
        return max(self.left_end_m, self.right_end_m)

    def within(self, reach_m: float) -> HeadlandView:
        """The view with the ends farther than ``reach_m`` not ending (inf)."""
        return HeadlandView(
            self.left_end_m if self.left_end_m <= reach_m else math.inf,
            self.right_end_m if self.right_end_m <= reach_m else math.inf,
        )


@dataclass(frozen=True, slots=True)
class WallsEnd:
    """Where a :class:`HeadlandView` saw each side's wall end, fixed in the navigation
    frame: ``axis`` is the robot's position then, heading along the row in the travel
    direction; past a side's end lies free ground at least ``free_m`` long.

    A row line of that side reaching more than ``free_m`` past its end was fitted
    through the headland to whatever stands beyond (an aligned block's walls, 1.9 m
    across in a 1.9 m row): it is no wall of this row (:meth:`crosses`).
    """

    axis: Pose2D
    view: HeadlandView
    free_m: float

    def crosses(self, line: RowLine | None, *, left: bool) -> bool:
        """True when ``line`` (the robot's ``left`` wall or its right one) reaches past
        that side's end by more than the free run."""
        end = self.view.left_end_m if left else self.view.right_end_m
        if line is None or not math.isfinite(end):
            return False
        c, s = math.cos(self.axis.yaw_rad), math.sin(self.axis.yaw_rad)
        reach = max(
            (x - self.axis.x_m) * c + (line.m * x + line.q_m - self.axis.y_m) * s
            for x in (line.x_min_m, line.x_max_m)
        )
        return reach > end + self.free_m


def walls_end(lines: RowLines, robot: Pose2D, view: HeadlandView, free_m: float) -> WallsEnd | None:
    """:class:`WallsEnd` of ``view``, seen by the robot at ``robot`` (navigation frame)
    along the walls of ``lines``; None unless both sides end ahead of the robot (a
    headland: free ground on both sides; one side's free stretch, or one starting
    behind the robot, is a shadow — a person in the row hides the walls behind it)."""
    axes = wall_axes(lines, robot)
    ends = (view.left_end_m, view.right_end_m)
    if axes is None or not (min(ends) > 0.0 and math.isfinite(max(ends))):
        return None
    return WallsEnd(Pose2D(robot.x_m, robot.y_m, robot.yaw_rad + axes.heading_rad), view, free_m)


def wall_axes(lines: RowLines, robot: Pose2D) -> WallAxes | None:
    """The averaged walls as :class:`WallAxes` (None without a wall on each side).

    The sides are read from where each line lies relative to the robot, not from the
    lines' labels.
    """
    left, right = lines.left, lines.right
    if left is None or right is None:
        return None
    offsets = sorted((signed_lateral_offset_m(left, robot), signed_lateral_offset_m(right, robot)))
    d_right, d_left = -offsets[0], offsets[1]
    if not (d_left > 0.0 and d_right > 0.0):
        return None
    heading = math.atan2(
        math.sin(line_heading_rad(left)) + math.sin(line_heading_rad(right)),
        math.cos(line_heading_rad(left)) + math.cos(line_heading_rad(right)),
    )
    relative = wrap_angle(heading - robot.yaw_rad)
    if abs(relative) > 0.5 * math.pi:  # lines are undirected: take the travel direction
        relative = wrap_angle(relative + math.pi)
    return WallAxes(relative, d_left, d_right)


def _first_free_run_m(
    occupied: NDArray[np.bool_], run_bins: int, s_lo_m: float, bin_m: float
) -> float:
    """Start (m) of the first run of ``run_bins`` free bins, inf if there is none."""
    free = ~occupied
    if len(free) < run_bins:
        return math.inf
    # runs[k] = free bins among k … k+run_bins−1 (a sliding sum by cumulative sums)
    csum = np.concatenate(([0], np.cumsum(free)))
    runs = csum[run_bins:] - csum[:-run_bins]
    starts = np.flatnonzero(runs == run_bins)
    if len(starts) == 0:
        return math.inf
    return s_lo_m + float(starts[0]) * bin_m


def headland_view(
    x_m: FloatArray,
    y_m: FloatArray,
    axes: WallAxes,
    cfg: HeadlandConfig,
    *,
    reach_m: float,
    min_free_m: float | None = None,
) -> HeadlandView:
    """Each side's wall end from scan points (``x_m``, ``y_m`` in the robot's frame).

    Bins run from ``cfg.behind_m`` behind the robot to ``reach_m`` + the free length
    ahead: an end farther than ``reach_m`` is reported as inf (not yet in view). The
    free length is ``min_free_m``, default ``cfg.headland_min_m``.
    """
    free_m = cfg.headland_min_m if min_free_m is None else min_free_m
    c, s = math.cos(axes.heading_rad), math.sin(axes.heading_rad)
    along = x_m * c + y_m * s
    across = -x_m * s + y_m * c
    bin_m = cfg.bin_m
    s_lo = -cfg.behind_m
    n_bins = math.ceil((reach_m + free_m - s_lo) / bin_m)
    run_bins = math.ceil(free_m / bin_m - 1e-9)
    idx = np.floor((along - s_lo) / bin_m).astype(np.int64)
    in_reach = (idx >= 0) & (idx < n_bins)
    beyond = axes.spacing_m + cfg.band_margin_m
    ends = []
    for sign, d in ((1.0, axes.left_m), (-1.0, axes.right_m)):
        v = sign * across  # + toward this side's walls
        band = in_reach & (v >= d - cfg.band_margin_m) & (v <= d + beyond)
        counts = np.bincount(idx[band], minlength=n_bins)
        end = _first_free_run_m(counts >= cfg.min_bin_points, run_bins, s_lo, bin_m)
        ends.append(end if end <= reach_m else math.inf)
    return HeadlandView(ends[0], ends[1])


def standing_beyond_m(
    along_m: FloatArray,
    across_m: FloatArray,
    cfg: HeadlandConfig,
    *,
    from_m: float,
    reach_m: float,
    band_m: tuple[float, float],
    free_m: float,
) -> float:
    """Along-row distance (m) to the first thing standing beyond the headland's free
    ground: an aligned block's first canopy, a person in the headland (inf: nothing
    within ``reach_m``).

    ``along_m``/``across_m`` are scan points in the row's axes at the robot (+ ahead,
    + left); only those across within ``band_m`` count. From ``from_m`` (where the
    walls end) the points are binned as :func:`headland_view`'s; past the first run of
    free bins ``free_m`` long (ground the robot could stand on: a shorter gap is still
    the row's last plants), the first occupied bin holds what stands beyond, and its
    nearest point is returned.
    """
    n_bins = math.ceil((reach_m - from_m) / cfg.bin_m)
    if n_bins <= 0:
        return math.inf
    idx = np.floor((along_m - from_m) / cfg.bin_m).astype(np.int64)
    keep = (idx >= 0) & (idx < n_bins) & (across_m >= band_m[0]) & (across_m <= band_m[1])
    occupied = np.bincount(idx[keep], minlength=n_bins) >= cfg.min_bin_points
    free_start = _first_free_run_m(occupied, max(1, math.ceil(free_m / cfg.bin_m)), 0.0, 1.0)
    if not math.isfinite(free_start):
        return math.inf
    beyond = np.flatnonzero(occupied[int(free_start) :])
    if len(beyond) == 0:
        return math.inf
    first = int(free_start) + int(beyond[0])
    return float(along_m[keep][idx[keep] == first].min())


def scan_points_xy(scan: LaserScan, pose: Pose2D) -> FloatArray:
    """(2, N) points of the valid beams of ``scan`` in the frame where its own frame
    sits at ``pose``."""
    valid = valid_beams(scan)
    cos_a, sin_a = scan.beam_trig()
    ranges = scan.ranges[valid]
    return transform_xy(pose, ranges * cos_a[valid], ranges * sin_a[valid])


def scan_headland_view(
    scan: LaserScan,
    base_laser: Pose2D,
    axes: WallAxes,
    cfg: HeadlandConfig,
    *,
    reach_m: float,
    min_free_m: float | None = None,
) -> HeadlandView:
    """:func:`headland_view` of a LaserScan whose frame sits at ``base_laser`` in the
    robot's frame (the valid beams only)."""
    xy = scan_points_xy(scan, base_laser)
    return headland_view(xy[0], xy[1], axes, cfg, reach_m=reach_m, min_free_m=min_free_m)
