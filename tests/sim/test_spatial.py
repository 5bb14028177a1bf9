"""The circle grid and the Verlet list the LiDAR casts against (sim/spatial.py)."""

from __future__ import annotations

import numpy as np

from vinenav.sim.spatial import CircleGrid, NearList


def _brute_within(circles: np.ndarray, x: float, y: float, reach_m: float) -> set[int]:
    gap = np.hypot(circles[:, 0] - x, circles[:, 1] - y) - circles[:, 2]
    return set(np.flatnonzero(gap < reach_m).tolist())


def test_a_grid_query_finds_every_circle_overlapping_the_box() -> None:
    rng = np.random.default_rng(3)
    circles = np.column_stack(
        [rng.uniform(-50, 50, 500), rng.uniform(-20, 80, 500), rng.uniform(0.05, 0.6, 500)]
    )
    grid = CircleGrid(circles, cell_m=2.0)
    found = set(grid.query(-10.0, 0.0, 5.0, 12.0).tolist())
    lo, hi = circles[:, :2] - circles[:, 2:3], circles[:, :2] + circles[:, 2:3]
    overlap = (hi[:, 0] >= -10.0) & (lo[:, 0] <= 5.0) & (hi[:, 1] >= 0.0) & (lo[:, 1] <= 12.0)
    assert set(np.flatnonzero(overlap).tolist()) <= found


def test_the_near_list_holds_every_circle_in_reach_along_a_drive() -> None:
    rng = np.random.default_rng(7)
    circles = np.column_stack(
        [rng.uniform(-200, 200, 4000), rng.uniform(-100, 100, 4000), rng.uniform(0.05, 0.5, 4000)]
    )
    near = NearList(circles, reach_m=30.0, margin_m=2.0)
    x = y = 0.0
    sizes = []
    for step in range(400):  # 0.35 m steps along a wandering line, 140 m in all
        heading = 0.01 * step
        x, y = x + 0.35 * np.cos(heading), y + 0.35 * np.sin(heading)
        listed = near.around(x, y)
        sizes.append(len(listed))
        keys = {tuple(c) for c in listed.tolist()}
        for i in _brute_within(circles, x, y, 30.0):
            assert tuple(circles[i].tolist()) in keys, (step, i)
    # and it is a short list: the disc of 32 m is a tenth of the field's 80 000 m²
    assert max(sizes) < 0.2 * len(circles)


def test_an_empty_world_has_an_empty_list() -> None:
    near = NearList(np.zeros((0, 3)), reach_m=30.0)
    assert near.around(1.0, 2.0).shape == (0, 3)
