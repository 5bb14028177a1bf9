"""Inflation of lethal cells (nav2_costmap_2d ``InflationLayer``).

Nav2's cost of a cell at distance ``d`` (m, centre to centre) from the nearest
lethal cell::

    d = 0                        → 254  LETHAL_OBSTACLE
    d ≤ r_inscribed              → 253  INSCRIBED_INFLATED_OBSTACLE
    d ≤ ceil(r_inflation / res)·res → ⌊252 · exp(−k (d − r_inscribed))⌋
    otherwise                    → 0

The distance comes from scipy's exact Euclidean distance transform instead of
Nav2's wavefront; both give the distance to the nearest lethal cell centre.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from scipy.ndimage import distance_transform_edt

from vinenav.navigation.costmap import (
    INSCRIBED_INFLATED_OBSTACLE,
    LETHAL_OBSTACLE,
    MAX_NON_OBSTACLE,
    cells_within,
)


def inflation_cost(
    distance_m: NDArray[np.float64],
    *,
    resolution_m: float,
    inscribed_radius_m: float,
    inflation_radius_m: float,
    cost_scaling_factor: float,
) -> NDArray[np.uint8]:
    """Nav2's ``computeCost`` for an array of distances (m) to the nearest lethal cell."""
    d = np.asarray(distance_m, dtype=np.float64)
    reach_m = cells_within(inflation_radius_m, resolution_m) * resolution_m + 1e-9
    decay = MAX_NON_OBSTACLE * np.exp(-cost_scaling_factor * (d - inscribed_radius_m))
    cost = np.where(d <= reach_m, np.floor(np.minimum(decay, MAX_NON_OBSTACLE)), 0.0)
    cost = np.where(d <= inscribed_radius_m, INSCRIBED_INFLATED_OBSTACLE, cost)
    cost = np.where(d <= 0.0, LETHAL_OBSTACLE, cost)
    return cost.astype(np.uint8)


def inflate(
    lethal: NDArray[np.bool_],
    *,
    resolution_m: float,
    inscribed_radius_m: float,
    inflation_radius_m: float,
    cost_scaling_factor: float,
) -> NDArray[np.uint8]:
    """Costs of a grid whose lethal cells are ``lethal`` (True), inflated as Nav2.

    Centre-to-centre distances are √(integer) cells, so the cost is looked up by the
    squared distance in a table of :func:`inflation_cost` (as Nav2 caches its costs).
    """
    if not lethal.any():
        return np.zeros(lethal.shape, dtype=np.uint8)
    reach = cells_within(inflation_radius_m, resolution_m) + 1
    cap = reach * reach
    table = inflation_cost(
        np.sqrt(np.arange(cap + 1, dtype=np.float64)) * resolution_m,
        resolution_m=resolution_m,
        inscribed_radius_m=inscribed_radius_m,
        inflation_radius_m=inflation_radius_m,
        cost_scaling_factor=cost_scaling_factor,
    )
    table[cap] = 0
    distance_cells = distance_transform_edt(~lethal)
    d2 = np.rint(distance_cells * distance_cells).astype(np.int32)
    np.minimum(d2, cap, out=d2)
    out: NDArray[np.uint8] = table[d2]
    return out


def inflate_region(
    lethal: NDArray[np.bool_],
    costs: NDArray[np.uint8],
    bbox: tuple[int, int, int, int],
    *,
    resolution_m: float,
    inscribed_radius_m: float,
    inflation_radius_m: float,
    cost_scaling_factor: float,
) -> None:
    """Recompute ``costs`` in place where a change of ``lethal`` inside ``bbox`` reaches.

    ``bbox = (iy0, iy1, ix0, ix1)`` (half-open) bounds the changed cells. Costs can
    change up to the inflation radius around it; the distance transform is taken
    over a band twice as wide so that every rewritten cell sees its nearest
    obstacle.
    """
    pad = cells_within(inflation_radius_m, resolution_m) + 1
    ny, nx = lethal.shape
    iy0, iy1, ix0, ix1 = bbox
    wy0, wy1, wx0, wx1 = (
        max(0, iy0 - pad),
        min(ny, iy1 + pad),
        max(0, ix0 - pad),
        min(nx, ix1 + pad),
    )
    ey0, ey1 = max(0, iy0 - 2 * pad), min(ny, iy1 + 2 * pad)
    ex0, ex1 = max(0, ix0 - 2 * pad), min(nx, ix1 + 2 * pad)
    region = inflate(
        lethal[ey0:ey1, ex0:ex1],
        resolution_m=resolution_m,
        inscribed_radius_m=inscribed_radius_m,
        inflation_radius_m=inflation_radius_m,
        cost_scaling_factor=cost_scaling_factor,
    )
    costs[wy0:wy1, wx0:wx1] = region[wy0 - ey0 : wy1 - ey0, wx0 - ex0 : wx1 - ex0]
