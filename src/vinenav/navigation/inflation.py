"""Inflation of lethal cells (nav2_costmap_2d ``InflationLayer``).

Nav2's cost of a cell at distance ``d`` (m, centre to centre) from the nearest
lethal cell::

    d = 0                        → 254  LETHAL_OBSTACLE
    d ≤ r_inscribed              → 253  INSCRIBED_INFLATED_OBSTACLE
    d ≤ ceil(r_inflation / res)·res → ⌊252 · exp(−k (d − r_inscribed))⌋
    otherwise                    → 0

The distance comes from an exact separable squared distance transform, capped at
the inflation reach (:func:`capped_squared_distance`), instead of Nav2's
wavefront; both give the distance to the nearest lethal cell centre.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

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


def inflation_table(
    *,
    resolution_m: float,
    inscribed_radius_m: float,
    inflation_radius_m: float,
    cost_scaling_factor: float,
) -> NDArray[np.uint8]:
    """Cost by squared centre-to-centre distance (cells²), 0 … reach² (Nav2's cached costs).

    ``reach = ceil(r_inflation / res) + 1`` cells; the last entry (reach²) is 0 and
    stands for every farther cell.
    """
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
    return table


def capped_squared_distance(
    lethal: NDArray[np.bool_], reach: int
) -> NDArray[np.signedinteger[Any]]:
    """min(d², reach²) per cell, d the distance (cells) to the nearest lethal cell centre.

    Exact, separable (the squared Euclidean distance transform splits into a pass
    along y and a pass along x): g²(y, x) = min over |dy| < reach of dy² + f(y + dy, x),
    f = 0 on lethal cells and reach² elsewhere, then d² = min over |dx| < reach of
    dx² + g²(y, x + dx). Offsets of reach cells or more cost at least reach², the
    cap, and are skipped, so the work is O(cells · reach) array operations.
    """
    cap = reach * reach
    # d² + dx² < 2·reach² fits in int16 for the usual reaches (half the memory traffic).
    dtype = np.int16 if 2 * cap < np.iinfo(np.int16).max else np.int32
    f = np.where(lethal, dtype(0), dtype(cap))
    g2 = _min_plus_offsets_along_rows(f, reach, cap)
    # The x pass on the transpose: offsets along the first axis are whole contiguous
    # row blocks, much faster than strided column slices.
    return _min_plus_offsets_along_rows(np.ascontiguousarray(g2.T), reach, cap).T


def _min_plus_offsets_along_rows(
    f: NDArray[np.signedinteger[Any]], reach: int, cap: int
) -> NDArray[np.signedinteger[Any]]:
    """out[i] = min over |k| < reach of k² + f[i + k] along axis 0 (f = cap outside)."""
    n = f.shape[0]
    c0 = reach - 1
    padded = np.full((n + 2 * c0, *f.shape[1:]), cap, dtype=f.dtype)
    padded[c0 : c0 + n] = f
    out = f.copy()
    tmp = np.empty_like(f)
    for k in range(1, reach):
        np.minimum(padded[c0 - k : c0 - k + n], padded[c0 + k : c0 + k + n], out=tmp)
        tmp += k * k
        np.minimum(out, tmp, out=out)
    return out


def inflate_with_table(lethal: NDArray[np.bool_], table: NDArray[np.uint8]) -> NDArray[np.uint8]:
    """Costs of a grid with lethal cells ``lethal``, looked up in an :func:`inflation_table`."""
    if not lethal.any():
        return np.zeros(lethal.shape, dtype=np.uint8)
    reach = round(math.sqrt(len(table) - 1))
    out: NDArray[np.uint8] = table.take(capped_squared_distance(lethal, reach))
    return out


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
    table = inflation_table(
        resolution_m=resolution_m,
        inscribed_radius_m=inscribed_radius_m,
        inflation_radius_m=inflation_radius_m,
        cost_scaling_factor=cost_scaling_factor,
    )
    return inflate_with_table(lethal, table)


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
