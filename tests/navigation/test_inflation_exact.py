"""The separable capped distance transform equals scipy's exact EDT where it matters."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.typing import NDArray
from scipy.ndimage import distance_transform_edt

from vinenav.navigation.inflation import (
    capped_squared_distance,
    inflate,
    inflate_with_table,
    inflation_table,
)

KW = {
    "resolution_m": 0.05,
    "inscribed_radius_m": 0.2159,
    "inflation_radius_m": 0.55,
    "cost_scaling_factor": 3.0,
}


def reference_inflate(lethal: NDArray[np.bool_], table: NDArray[np.uint8]) -> NDArray[np.uint8]:
    """Inflation through scipy's full Euclidean distance transform."""
    if not lethal.any():
        return np.zeros(lethal.shape, dtype=np.uint8)
    cap = len(table) - 1
    d = distance_transform_edt(~lethal)
    d2 = np.minimum(np.rint(d * d).astype(np.int64), cap)
    out: NDArray[np.uint8] = table[d2]
    return out


@pytest.mark.parametrize("density", [0.0005, 0.01, 0.1, 0.6, 0.99])
def test_capped_squared_distance_equals_the_full_edt(density: float) -> None:
    rng = np.random.default_rng(int(density * 1e4))
    for _ in range(40):
        ny, nx = (int(v) for v in rng.integers(1, 90, size=2))
        reach = int(rng.integers(1, 25))
        lethal = rng.random((ny, nx)) < density
        lethal[int(rng.integers(ny)), int(rng.integers(nx))] = True
        d = distance_transform_edt(~lethal)
        expected = np.minimum(np.rint(d * d).astype(np.int64), reach * reach)
        np.testing.assert_array_equal(capped_squared_distance(lethal, reach), expected)


def test_large_reach_uses_wide_integers() -> None:
    lethal = np.zeros((300, 5), dtype=bool)
    lethal[0, 2] = True
    d2 = capped_squared_distance(lethal, 200)
    assert d2[199, 2] == 199 * 199
    assert d2[299, 0] == 200 * 200


def test_inflation_equals_the_scipy_reference_on_random_vineyard_like_grids() -> None:
    rng = np.random.default_rng(11)
    table = inflation_table(**KW)
    for _ in range(30):
        lethal = np.zeros((120, 120), dtype=bool)
        rows = rng.integers(0, 120, size=int(rng.integers(0, 400)))
        cols = rng.integers(0, 120, size=len(rows))
        lethal[rows, cols] = True
        expected = reference_inflate(lethal, table)
        np.testing.assert_array_equal(inflate_with_table(lethal, table), expected)
        np.testing.assert_array_equal(inflate(lethal, **KW), expected)
