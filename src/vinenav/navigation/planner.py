"""Grid planner through an ordered list of poses (Smac Planner 2D, Humble).

Each leg is the cheapest 8-connected path on the global costmap from where the
previous leg ended to the next goal. A move into cell ``c`` costs, as in Smac2D's
``Node2D::getTraversalCost``::

    step + w · cost(c) / 252        step = 1 (side) or √2 (diagonal), in cells

with ``w = cost_travel_multiplier``. Cells of cost ≥ 253 (inscribed, lethal) are
not traversable; unknown (255) is when ``allow_unknown``. The search is an exact
Dijkstra (scipy.sparse.csgraph) over the leg's bounding box grown by
``window_margin_m``, widened to the whole map when the box holds no path.
The path is then smoothed like Smac's smoother (w_smooth, w_data), kept only if
it stays out of inscribed cells, and resampled every ``downsample_step_m``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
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


def grid_graph(
    costs: NDArray[np.uint8], *, cost_travel_multiplier: float, allow_unknown: bool
) -> csr_matrix:
    """Directed 8-connected graph of a cost grid, weights = Smac2D traversal cost.

    Built straight in CSR form: each cell's (up to 8) out-edges in offset order.
    """
    ny, nx = costs.shape
    ok = np.pad(traversable(costs, allow_unknown=allow_unknown), 1)
    penalty = np.pad(cost_travel_multiplier * costs.astype(np.float64) / MAX_NON_OBSTACLE, 1)
    ids = np.pad(np.arange(ny * nx, dtype=np.int32).reshape(ny, nx), 1)
    dest = np.empty((ny, nx, 8), dtype=np.int32)
    weight = np.empty((ny, nx, 8), dtype=np.float64)
    valid = np.empty((ny, nx, 8), dtype=bool)
    inner = ok[1:-1, 1:-1]
    for k, (dy, dx) in enumerate(_OFFSETS):
        window = (slice(1 + dy, 1 + dy + ny), slice(1 + dx, 1 + dx + nx))
        step = math.sqrt(2.0) if dx and dy else 1.0
        dest[:, :, k] = ids[window]
        weight[:, :, k] = step + penalty[window]
        valid[:, :, k] = inner & ok[window]
    counts = valid.sum(axis=2).ravel()
    indptr = np.concatenate([[0], np.cumsum(counts)]).astype(np.int32)
    return csr_matrix((weight[valid], dest[valid], indptr), shape=(ny * nx, ny * nx))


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
    graph = grid_graph(
        costs, cost_travel_multiplier=cost_travel_multiplier, allow_unknown=allow_unknown
    )
    s = start[0] * nx + start[1]
    g = goal[0] * nx + goal[1]
    if s == g:
        return GridPath(np.array([start], dtype=np.intp), 0.0)
    dist, pred = dijkstra(graph, directed=True, indices=s, return_predecessors=True)
    if not np.isfinite(dist[g]):
        return None
    chain = [g]
    node = g
    while node != s:  # walks the path only, not the grid
        node = int(pred[node])
        chain.append(node)
    flat = np.array(chain[::-1], dtype=np.intp)
    cells = np.column_stack(np.divmod(flat, nx)).astype(np.intp)
    return GridPath(cells, float(dist[g]))


def plan_leg(
    costmap: Costmap2D, start_xy: FloatArray, goal_xy: FloatArray, config: PlannerConfig
) -> GridPath:
    """Cheapest path between two points of the costmap, cells in full-grid indices."""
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
    ny, nx = costmap.costs.shape
    margin = math.ceil(config.window_margin_m / costmap.resolution_m)
    windows = [
        (
            max(0, int(iy.min()) - margin),
            min(ny, int(iy.max()) + margin + 1),
            max(0, int(ix.min()) - margin),
            min(nx, int(ix.max()) + margin + 1),
        ),
        (0, ny, 0, nx),
    ]
    for y0, y1, x0, x1 in windows:
        if (y1 - y0) * (x1 - x0) > config.max_iterations:
            raise PlanningError(
                PlannerErrorCode.TIMEOUT,
                f"search over {(y1 - y0) * (x1 - x0)} cells exceeds max_iterations "
                f"{config.max_iterations}",
            )
        found = shortest_grid_path(
            costmap.costs[y0:y1, x0:x1],
            (int(iy[0]) - y0, int(ix[0]) - x0),
            (int(iy[1]) - y0, int(ix[1]) - x0),
            cost_travel_multiplier=config.cost_travel_multiplier,
            allow_unknown=config.allow_unknown,
        )
        if found is not None:
            return GridPath(found.cells + np.array([y0, x0]), found.cost)
        if (y0, y1, x0, x1) == (0, ny, 0, nx):
            break
    raise PlanningError(PlannerErrorCode.NO_VALID_PATH, "no collision-free path to the goal")


def smooth_path(xy: FloatArray, *, w_smooth: float, w_data: float, iterations: int) -> FloatArray:
    """Smac's gradient smoother, vectorised: endpoints fixed."""
    out = xy.copy()
    if len(xy) < 3:
        return out
    for _ in range(iterations):
        inner = out[1:-1]
        out[1:-1] = (
            inner + w_data * (xy[1:-1] - inner) + w_smooth * (out[:-2] + out[2:] - 2.0 * inner)
        )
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
    for goal in goals:
        leg = plan_leg(costmap, current, goal[:2], config)
        total += leg.cost
        xy = costmap.map_to_world(leg.cells[:, 1], leg.cells[:, 0])
        xy[0] = current
        xy[-1] = goal[:2]
        if config.smooth_iterations > 0 and len(xy) > 2:
            smoothed = smooth_path(
                xy,
                w_smooth=config.smooth_w_smooth,
                w_data=config.smooth_w_data,
                iterations=config.smooth_iterations,
            )
            cost = costmap.cost_at(smoothed)
            if traversable(cost, allow_unknown=config.allow_unknown).all():
                xy = smoothed
        xy = downsample(xy, config.downsample_step_m)
        poses = np.column_stack([xy, path_yaws(xy, float(goal[2]))])
        pieces.append(poses if not pieces else poses[1:])
        current = goal[:2]
    return np.vstack(pieces), total
