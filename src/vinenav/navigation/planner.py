"""Grid planner through an ordered list of poses (Smac Planner 2D, Humble).

Each leg is the cheapest 8-connected path on the global costmap from where the
previous leg ended to the next goal. A move into cell ``c`` costs, as in Smac2D's
``Node2D::getTraversalCost``::

    step + w · cost(c) / 252        step = 1 (side) or √2 (diagonal), in cells

with ``w = cost_travel_multiplier``. Cells of cost ≥ 253 (inscribed, lethal) are
not traversable; unknown (255) is when ``allow_unknown``. The search is an exact
Dijkstra (scipy.sparse.csgraph) over the leg's bounding box grown by
``window_margin_m``, then four times that, then the whole map while no path is
found. The path is then smoothed like Smac's smoother (w_smooth, w_data), kept
only if it stays out of inscribed cells, and resampled every ``downsample_step_m``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.linalg import solve_banded
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from vinenav.navigation.config import PlannerConfig
from vinenav.navigation.costmap import (
    INSCRIBED_INFLATED_OBSTACLE,
    MAX_NON_OBSTACLE,
    NO_INFORMATION,
    Costmap2D,
)
from vinenav.navigation.errors import PlannerErrorCode, PlanningError

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]

_SQRT2 = math.sqrt(2.0)
_OFFSETS = ((-1, -1), (-1, 0), (-1, 1), (0, -1), (0, 1), (1, -1), (1, 0), (1, 1))


@dataclass(frozen=True, slots=True)
class GridPath:
    """A leg on the grid: (K, 2) cells ``(iy, ix)`` from start to goal, and its cost."""

    cells: IntArray
    cost: float


def traversable(costs: NDArray[np.uint8], *, allow_unknown: bool) -> NDArray[np.bool_]:
    """Cells a path may enter: below inscribed, or unknown when allowed."""
    ok = costs < INSCRIBED_INFLATED_OBSTACLE
    if allow_unknown:
        ok |= costs == NO_INFORMATION
    return ok


def grid_edges(
    costs: NDArray[np.uint8],
    *,
    cost_travel_multiplier: float,
    allow_unknown: bool,
    valid: NDArray[np.bool_] | None = None,
) -> tuple[FloatArray, NDArray[np.int32]]:
    """Out-edges of every cell, 8 per cell in offset order: (weights, destination ids).

    ``costs`` is one grid (H, W) or a stack of grids (L, H, W) searched as separate
    blocks (ids run over the stack in C order). Weight = Smac2D traversal cost; a
    move out of the grid, out of a non-traversable cell or into one weighs ``inf``,
    which Dijkstra never relaxes. ``valid`` masks cells out (padding of a stack).
    """
    grids = costs.reshape((-1, *costs.shape[-2:]))
    n_grids, ny, nx = grids.shape
    ok = traversable(grids, allow_unknown=allow_unknown)
    if valid is not None:
        ok &= valid.reshape(grids.shape)
    entry_pad = np.full((n_grids, ny + 2, nx + 2), np.inf)
    entry_pad[:, 1:-1, 1:-1] = np.where(
        ok, cost_travel_multiplier * grids / MAX_NON_OBSTACLE, np.inf
    )
    # moves off a grid point at that grid's first cell (weight inf): ids stay in-block
    ids_pad = np.empty((n_grids, ny + 2, nx + 2), dtype=np.int32)
    ids_pad[:] = (np.arange(n_grids, dtype=np.int32) * (ny * nx))[:, None, None]
    ids_pad[:, 1:-1, 1:-1] = np.arange(grids.size, dtype=np.int32).reshape(grids.shape)
    dest = np.empty((n_grids, ny, nx, 8), dtype=np.int32)
    weight = np.empty((n_grids, ny, nx, 8), dtype=np.float64)
    for k, (dy, dx) in enumerate(_OFFSETS):
        window = (slice(None), slice(1 + dy, 1 + dy + ny), slice(1 + dx, 1 + dx + nx))
        dest[..., k] = ids_pad[window]
        weight[..., k] = entry_pad[window] + (_SQRT2 if dx and dy else 1.0)
    weight[~ok] = np.inf
    return weight.reshape(-1), dest.reshape(-1)


def grid_graph(
    costs: NDArray[np.uint8], *, cost_travel_multiplier: float, allow_unknown: bool
) -> csr_matrix:
    """Directed 8-connected graph of a cost grid (CSR, see :func:`grid_edges`)."""
    n = costs.size
    weight, dest = grid_edges(
        costs, cost_travel_multiplier=cost_travel_multiplier, allow_unknown=allow_unknown
    )
    indptr = np.arange(0, 8 * n + 1, 8, dtype=np.int32)
    return csr_matrix((weight, dest, indptr), shape=(n, n))


def _walk(pred: NDArray[np.int32], s: int, g: int) -> NDArray[np.intp]:
    chain = [g]
    node = g
    while node != s:  # walks the path only, not the grid
        node = int(pred[node])
        chain.append(node)
    return np.array(chain[::-1], dtype=np.intp)


def shortest_grid_path(
    costs: NDArray[np.uint8],
    start: tuple[int, int],
    goal: tuple[int, int],
    *,
    cost_travel_multiplier: float,
    allow_unknown: bool,
) -> GridPath | None:
    """Cheapest path between two cells ``(iy, ix)`` of a grid, or None if unreachable."""
    nx = costs.shape[1]
    s = start[0] * nx + start[1]
    g = goal[0] * nx + goal[1]
    if s == g:
        return GridPath(np.array([start], dtype=np.intp), 0.0)
    graph = grid_graph(
        costs, cost_travel_multiplier=cost_travel_multiplier, allow_unknown=allow_unknown
    )
    dist, pred = dijkstra(graph, directed=True, indices=s, return_predecessors=True)
    if not np.isfinite(dist[g]):
        return None
    cells = np.column_stack(np.divmod(_walk(pred, s, g), nx)).astype(np.intp)
    return GridPath(cells, float(dist[g]))


Window = tuple[int, int, int, int]


def _leg_cells(
    costmap: Costmap2D, start_xy: FloatArray, goal_xy: FloatArray, config: PlannerConfig
) -> tuple[IntArray, IntArray]:
    """Cells ``(iy, ix)`` of a leg's start and goal, with the planner's error checks."""
    ix, iy, inside = costmap.world_to_map(np.vstack([start_xy, goal_xy]))
    if not inside[0]:
        raise PlanningError(PlannerErrorCode.START_OUTSIDE_MAP, "start is outside the costmap")
    if not inside[1]:
        raise PlanningError(PlannerErrorCode.GOAL_OUTSIDE_MAP, "goal is outside the costmap")
    ok = traversable(costmap.costs[iy, ix], allow_unknown=config.allow_unknown)
    if not ok[0]:
        raise PlanningError(PlannerErrorCode.START_OCCUPIED, "start is in an occupied cell")
    if not ok[1]:
        raise PlanningError(PlannerErrorCode.GOAL_OCCUPIED, "goal is in an occupied cell")
    return iy, ix


def _window(iy: IntArray, ix: IntArray, grow: int, shape: tuple[int, int]) -> Window:
    ny, nx = shape
    return (
        max(0, int(iy.min()) - grow),
        min(ny, int(iy.max()) + grow + 1),
        max(0, int(ix.min()) - grow),
        min(nx, int(ix.max()) + grow + 1),
    )


def _check_budget(window: Window, config: PlannerConfig) -> None:
    y0, y1, x0, x1 = window
    if (y1 - y0) * (x1 - x0) > config.max_iterations:
        raise PlanningError(
            PlannerErrorCode.TIMEOUT,
            f"search over {(y1 - y0) * (x1 - x0)} cells exceeds max_iterations "
            f"{config.max_iterations}",
        )


def _search_in(
    costmap: Costmap2D, window: Window, iy: IntArray, ix: IntArray, config: PlannerConfig
) -> GridPath | None:
    y0, y1, x0, x1 = window
    found = shortest_grid_path(
        costmap.costs[y0:y1, x0:x1],
        (int(iy[0]) - y0, int(ix[0]) - x0),
        (int(iy[1]) - y0, int(ix[1]) - x0),
        cost_travel_multiplier=config.cost_travel_multiplier,
        allow_unknown=config.allow_unknown,
    )
    if found is None:
        return None
    return GridPath(found.cells + np.array([y0, x0]), found.cost)


def plan_leg(
    costmap: Costmap2D, start_xy: FloatArray, goal_xy: FloatArray, config: PlannerConfig
) -> GridPath:
    """Cheapest path between two points of the costmap, cells in full-grid indices."""
    iy, ix = _leg_cells(costmap, start_xy, goal_xy, config)
    margin = math.ceil(config.window_margin_m / costmap.resolution_m)
    shape = (costmap.size_y, costmap.size_x)
    full = (0, shape[0], 0, shape[1])
    for window in (_window(iy, ix, margin, shape), _window(iy, ix, 4 * margin, shape), full):
        _check_budget(window, config)
        found = _search_in(costmap, window, iy, ix, config)
        if found is not None:
            return found
        if window == full:
            break
    raise PlanningError(PlannerErrorCode.NO_VALID_PATH, "no collision-free path to the goal")


def plan_legs(costmap: Costmap2D, points: FloatArray, config: PlannerConfig) -> list[GridPath]:
    """Cheapest paths between consecutive (N + 1, 2) points.

    The windows of all legs are stacked, padded to one shape, and their edges built
    in one vectorised pass; each leg is then one Dijkstra over its block. A leg
    without a path in its window falls back to :func:`plan_leg`'s wider windows.
    """
    shape = (costmap.size_y, costmap.size_x)
    margin = math.ceil(config.window_margin_m / costmap.resolution_m)
    legs = [_leg_cells(costmap, points[i], points[i + 1], config) for i in range(len(points) - 1)]
    windows = [_window(iy, ix, margin, shape) for iy, ix in legs]
    for window in windows:
        _check_budget(window, config)
    height = max(y1 - y0 for y0, y1, _x0, _x1 in windows)
    width = max(x1 - x0 for _y0, _y1, x0, x1 in windows)
    cells = sum((y1 - y0) * (x1 - x0) for y0, y1, x0, x1 in windows)
    if len(legs) * height * width > 2 * cells:  # legs too unlike: padding would dominate
        return [plan_leg(costmap, points[k], points[k + 1], config) for k in range(len(legs))]
    stack = np.zeros((len(legs), height, width), dtype=np.uint8)
    inside = np.zeros((len(legs), height, width), dtype=bool)
    sources, targets = [], []
    for k, ((iy, ix), (y0, y1, x0, x1)) in enumerate(zip(legs, windows, strict=True)):
        stack[k, : y1 - y0, : x1 - x0] = costmap.costs[y0:y1, x0:x1]
        inside[k, : y1 - y0, : x1 - x0] = True
        base = k * height * width
        sources.append(base + (int(iy[0]) - y0) * width + int(ix[0]) - x0)
        targets.append(base + (int(iy[1]) - y0) * width + int(ix[1]) - x0)
    weight, dest = grid_edges(
        stack,
        cost_travel_multiplier=config.cost_travel_multiplier,
        allow_unknown=config.allow_unknown,
        valid=inside,
    )
    block = height * width
    indptr = np.arange(0, 8 * block + 1, 8, dtype=np.int32)
    searches = []
    for k in range(len(legs)):  # one small Dijkstra per block: outputs stay block-sized
        edges = slice(8 * k * block, 8 * (k + 1) * block)
        graph = csr_matrix((weight[edges], dest[edges] - k * block, indptr), shape=(block, block))
        searches.append(
            dijkstra(graph, directed=True, indices=sources[k] - k * block, return_predecessors=True)
        )
    out: list[GridPath] = []
    for k, ((iy, ix), (y0, _y1, x0, _x1)) in enumerate(zip(legs, windows, strict=True)):
        s, g = sources[k], targets[k]
        if s == g:
            out.append(GridPath(np.array([[iy[0], ix[0]]], dtype=np.intp), 0.0))
        elif np.isfinite(searches[k][0][g - k * block]):
            dist, pred = searches[k]
            local = _walk(pred, s - k * block, g - k * block)
            cells = np.column_stack(np.divmod(local, width)) + np.array([y0, x0])
            out.append(GridPath(cells.astype(np.intp), float(dist[g - k * block])))
        else:
            out.append(plan_leg(costmap, points[k], points[k + 1], config))
    return out


def smooth_path(xy: FloatArray, *, w_smooth: float, w_data: float) -> FloatArray:
    """The converged result of Smac's gradient smoother, endpoints fixed.

    Smac iterates ``y += w_data (x − y) + w_smooth (y[i−1] + y[i+1] − 2 y)`` until
    the change vanishes; its fixed point solves the tridiagonal system
    ``(w_data + 2 w_smooth) y_i − w_smooth (y_{i−1} + y_{i+1}) = w_data x_i``,
    solved here directly.
    """
    n = len(xy)
    if n < 3 or w_smooth <= 0.0:
        return xy.copy()
    m = n - 2
    ab = np.zeros((3, m))
    ab[0, 1:] = -w_smooth
    ab[1, :] = w_data + 2.0 * w_smooth
    ab[2, :-1] = -w_smooth
    rhs = w_data * xy[1:-1].copy()
    rhs[0] += w_smooth * xy[0]
    rhs[-1] += w_smooth * xy[-1]
    out = xy.copy()
    out[1:-1] = solve_banded((1, 1), ab, rhs)
    return out


def downsample(xy: FloatArray, step_m: float) -> FloatArray:
    """Keep points about every ``step_m`` of arc length, always the last one."""
    if step_m <= 0.0 or len(xy) < 3:
        return xy
    s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(xy, axis=0).T))])
    bins = np.floor(s / step_m)
    keep = np.concatenate([[True], bins[1:] != bins[:-1]])
    keep[-1] = True
    out: FloatArray = xy[keep]
    return out


def path_yaws(xy: FloatArray, final_yaw_rad: float) -> FloatArray:
    """Heading of each pose toward the next; the last one takes the goal's heading."""
    yaw = np.full(len(xy), final_yaw_rad)
    if len(xy) > 1:
        d = np.diff(xy, axis=0)
        yaw[:-1] = np.arctan2(d[:, 1], d[:, 0])
    return yaw


def plan_through_poses(
    costmap: Costmap2D, start_xy: FloatArray, goals: FloatArray, config: PlannerConfig
) -> tuple[FloatArray, float]:
    """(M, 3) path (x, y, yaw) through (N, 3) goals in order, and its grid cost.

    Each leg starts where the previous one ended (Nav2 ComputePathThroughPoses).
    """
    goals = np.asarray(goals, dtype=np.float64).reshape(-1, 3)
    if len(goals) == 0:
        raise PlanningError(PlannerErrorCode.NO_VIAPOINTS_GIVEN, "no goals given")
    pieces: list[FloatArray] = []
    total = 0.0
    current = np.asarray(start_xy, dtype=np.float64)[:2]
    points = np.vstack([current, goals[:, :2]])
    for goal, leg in zip(goals, plan_legs(costmap, points, config), strict=True):
        total += leg.cost
        xy = costmap.map_to_world(leg.cells[:, 1], leg.cells[:, 0])
        xy[0] = current
        xy[-1] = goal[:2]
        if config.smooth_path and len(xy) > 2:
            smoothed = smooth_path(xy, w_smooth=config.smooth_w_smooth, w_data=config.smooth_w_data)
            cost = costmap.cost_at(smoothed)
            if traversable(cost, allow_unknown=config.allow_unknown).all():
                xy = smoothed
        xy = downsample(xy, config.downsample_step_m)
        poses = np.column_stack([xy, path_yaws(xy, float(goal[2]))])
        pieces.append(poses if not pieces else poses[1:])
        current = goal[:2]
    return np.vstack(pieces), total
