"""Obstacle sources of a costmap: the LiDAR scan and the artificial wall cloud.

:func:`scan_clear_cells` and :func:`points_to_cells` are the vectorised core of
Nav2's ObstacleLayer: clearing ray-traces free space from the sensor to every
return (here sampled at the grid resolution along each ray, with beams thinned
to about one per cell at the ray-trace range), marking sets the cells of the
returns lethal. Clearing runs before marking, as in Nav2, so one scan never
erases its own returns.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from vinenav.core.geometry import Pose2D
from vinenav.core.messages import LaserScan
from vinenav.navigation.config import ObstacleLayerConfig

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]


def scan_endpoints(
    scan: LaserScan, T_frame_laser: Pose2D, config: ObstacleLayerConfig
) -> tuple[FloatArray, FloatArray, FloatArray, NDArray[np.bool_]]:
    """Unit directions, clearing lengths and hit points of a scan in the costmap frame.

    Returns ``(dirs (N, 2), clear_len_m (N,), hits_xy (M, 2), beam_hit (N,))``: a
    beam without return (inf) clears up to the ray-trace range when
    ``inf_is_valid``; NaN (filtered) beams neither clear nor mark.
    """
    r = np.asarray(scan.ranges, dtype=np.float64)
    ang = scan.angles_rad() + T_frame_laser.yaw_rad
    dirs = np.column_stack([np.cos(ang), np.sin(ang)])
    finite = np.isfinite(r) & (r >= scan.range_min_m)
    inf_beam = np.isposinf(r) | (np.isfinite(r) & (r > scan.range_max_m))
    clear_len = np.where(finite, np.minimum(r, config.raytrace_max_range_m), 0.0)
    if config.inf_is_valid:
        clear_len = np.where(inf_beam, config.raytrace_max_range_m, clear_len)
    hit = finite & (r <= scan.range_max_m)
    hit &= (r >= config.obstacle_min_range_m) & (r <= config.obstacle_max_range_m)
    origin = np.array([T_frame_laser.x_m, T_frame_laser.y_m])
    hits_xy = origin + dirs[hit] * r[hit, None]
    return dirs, clear_len, hits_xy, hit


def scan_clear_cells(
    origin_xy: FloatArray,
    dirs: FloatArray,
    clear_len_m: FloatArray,
    *,
    start_m: float,
    max_range_m: float,
    angle_increment_rad: float,
    grid_origin_xy: tuple[float, float],
    resolution_m: float,
    shape: tuple[int, int],
) -> IntArray:
    """Flat indices of the cells crossed by the clearing rays (duplicates allowed).

    Samples every ``resolution_m`` along each kept ray, computed in cell units.
    """
    step = max(1, math.floor(resolution_m / max(max_range_m * abs(angle_increment_rad), 1e-9)))
    d = dirs[::step].astype(np.float32)
    length = clear_len_m[::step]
    n_samples = max(1, math.ceil(float(length.max(initial=0.0)) / resolution_m))
    k = np.arange(n_samples, dtype=np.float32)
    along_m = (start_m + resolution_m * k)[None, :]
    fx = (origin_xy[0] - grid_origin_xy[0] + d[:, 0] * start_m) / resolution_m
    fy = (origin_xy[1] - grid_origin_xy[1] + d[:, 1] * start_m) / resolution_m
    # In blocks of rays: a whole scan's (rays × samples) float64 grid is ~170 KiB, over
    # glibc's 128 KiB mmap threshold, so each temporary would be fresh pages mapped and
    # faulted in on every call; a block's fit in the heap. As few blocks as fit: each
    # costs a dozen numpy calls. The cells come out in the same order as from one
    # whole-scan pass.
    rays = max(1, _BLOCK_BYTES // (8 * n_samples))
    blocks = [
        _block_cells(
            fx[i : i + rays],
            fy[i : i + rays],
            d[i : i + rays],
            k,
            along_m < length[i : i + rays, None],
            shape,
        )
        for i in range(0, len(d), rays)
    ]
    out: IntArray = np.concatenate(blocks).astype(np.intp)
    return out


#: Bytes of one float64 temporary of a block of :func:`scan_clear_cells`, under glibc's
#: 128 KiB mmap threshold: 204 rays of 60 samples (a 3 m ray-trace at 0.05 m).
_BLOCK_BYTES = 96 * 1024


def _block_cells(
    fx: FloatArray,
    fy: FloatArray,
    d: NDArray[np.float32],
    k: NDArray[np.float32],
    valid: NDArray[np.bool_],
    shape: tuple[int, int],
) -> FloatArray:
    """Flat indices (as float64) of the samples ``k`` of rays starting at cell
    coordinates (fx, fy) along ``d``, where ``valid`` and inside the grid.

    The cell coordinates are floored in place; one mask keeps the samples on their
    ray and inside the grid, and the flat index is formed in float64 (exact: whole
    numbers far below 2**53) before the caller's one cast. The same cells, in the
    same order, as masking and casting x and y apart, with fewer temporaries.
    """
    gx = fx[:, None] + d[:, 0:1] * k[None, :]
    np.floor(gx, out=gx)
    gy = fy[:, None] + d[:, 1:2] * k[None, :]
    np.floor(gy, out=gy)
    ny, nx = shape
    valid &= gx >= 0.0
    valid &= gx < nx
    valid &= gy >= 0.0
    valid &= gy < ny
    gy *= nx
    gy += gx
    cells: FloatArray = gy[valid]
    return cells


def _inside(ix: IntArray, iy: IntArray, nx: int, ny: int) -> NDArray[np.bool_]:
    """0 ≤ ix < nx and 0 ≤ iy < ny in two comparisons: a negative index read as
    unsigned is larger than any grid size."""
    inside: NDArray[np.bool_] = (ix.view(np.uintp) < nx) & (iy.view(np.uintp) < ny)
    return inside


def points_to_cells(
    xy_m: FloatArray,
    grid_origin_xy: tuple[float, float],
    resolution_m: float,
    shape: tuple[int, int],
) -> IntArray:
    """Flat indices ``iy·nx + ix`` of the cells holding (N, 2) points inside the grid."""
    ny, nx = shape
    ix = np.floor((xy_m[:, 0] - grid_origin_xy[0]) / resolution_m).astype(np.intp)
    iy = np.floor((xy_m[:, 1] - grid_origin_xy[1]) / resolution_m).astype(np.intp)
    inside = _inside(ix, iy, nx, ny)
    return iy[inside] * nx + ix[inside]


def bbox_of_cells(flat: IntArray, nx: int) -> tuple[int, int, int, int] | None:
    """Half-open bounding box ``(iy0, iy1, ix0, ix1)`` of flat cell indices, or None."""
    if len(flat) == 0:
        return None
    iy, ix = np.divmod(flat, nx)
    return int(iy.min()), int(iy.max()) + 1, int(ix.min()), int(ix.max()) + 1


def shift_grid(grid: NDArray[np.bool_], dx_cells: int, dy_cells: int) -> NDArray[np.bool_]:
    """The grid seen from an origin moved by (dx, dy) cells; uncovered cells are False."""
    ny, nx = grid.shape
    out = np.zeros_like(grid)
    if abs(dx_cells) >= nx or abs(dy_cells) >= ny:
        return out
    sy0, sy1 = max(0, dy_cells), min(ny, ny + dy_cells)
    sx0, sx1 = max(0, dx_cells), min(nx, nx + dx_cells)
    out[sy0 - dy_cells : sy1 - dy_cells, sx0 - dx_cells : sx1 - dx_cells] = grid[sy0:sy1, sx0:sx1]
    return out
