"""The trial report's failure map: each run drawn where its world lies, in both views."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from vinenav.evaluation.trial_report import failure_map
from vinenav.evaluation.trial_summary import TrialRun
from vinenav.world.generator import generate_world


def _run(index: int, algorithm: str, reason: str | None) -> TrialRun:
    world = generate_world("hard", index)
    metrics = {"success": reason is None, "failure_reason": reason, "path_length_m": 100.0}
    return TrialRun(index, algorithm, world, metrics, Path(f"/nonexistent/{index}"))


def _points(ax: object) -> dict[str, np.ndarray]:
    """Legend label → the (x, y) points of that scatter series."""
    out = {}
    for series in ax.collections:  # type: ignore[attr-defined]
        out[series.get_label()] = np.asarray(series.get_offsets())
    return out


def test_each_run_is_drawn_at_its_world_s_heading_curvature_and_density_gaps() -> None:
    runs = [_run(0, "lidar", None), _run(1, "lidar", "wrong_row"), _run(2, "gnss", None)]
    fig = failure_map(runs, ["gnss", "lidar"])
    axes = fig.axes
    assert len(axes) == 4  # two views (rows) × two algorithms (columns)
    top_lidar, bottom_lidar = axes[1], axes[3]
    failed = runs[1].world.vineyard
    np.testing.assert_allclose(
        _points(top_lidar)["wrong_row (1)"], [[failed.heading_deg, failed.curvature_1pm]]
    )
    np.testing.assert_allclose(
        _points(bottom_lidar)["wrong_row (1)"],
        [[failed.canopy_density, failed.missing_plant_prob]],
    )
    ok = runs[0].world.vineyard
    np.testing.assert_allclose(
        _points(bottom_lidar)["success (1)"], [[ok.canopy_density, ok.missing_plant_prob]]
    )
    # The baseline's column holds only its own run, a success.
    assert set(_points(axes[2])) == {"success (1)"}
    assert bottom_lidar.get_xlabel() == "canopy density"
    assert bottom_lidar.get_ylim()[1] >= failed.missing_plant_prob
