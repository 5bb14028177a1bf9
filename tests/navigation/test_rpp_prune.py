"""Pruning from a prefix of the path gives the pose a search over the whole path gives."""

from __future__ import annotations

import numpy as np

from vinenav.core.geometry import Pose2D
from vinenav.navigation.rpp import prune_path


def reference_nearest(path: np.ndarray, robot: Pose2D, search_dist_m: float) -> int:
    """Nearest pose within ``search_dist_m`` of arc length, over the whole path."""
    steps = np.hypot(*np.diff(path[:, :2], axis=0).T)
    along = np.concatenate([[0.0], np.cumsum(steps)])
    window = np.flatnonzero(along <= search_dist_m)
    d = np.hypot(path[window, 0] - robot.x_m, path[window, 1] - robot.y_m)
    return int(window[int(np.argmin(d))])


def test_prefix_pruning_matches_the_whole_path_search() -> None:
    rng = np.random.default_rng(4)
    for _ in range(200):
        n = int(rng.integers(1, 3000))
        spacing = float(rng.choice([0.01, 0.05, 0.5]))
        heading = np.cumsum(rng.normal(0.0, 0.05, size=n))
        xy = np.cumsum(np.column_stack([np.cos(heading), np.sin(heading)]) * spacing, axis=0)
        path = np.column_stack([xy, heading])
        robot = Pose2D(*(xy[int(rng.integers(n))] + rng.normal(0.0, 0.3, size=2)), 0.0)
        search = float(rng.uniform(0.0, 40.0))
        pruned, nearest = prune_path(path, robot, search)
        assert nearest == reference_nearest(path, robot, search)
        np.testing.assert_array_equal(pruned, path[nearest:])
