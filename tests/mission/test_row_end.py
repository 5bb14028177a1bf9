"""Position agnostic's end of row on the vineyards that defeat §3.4.4's x_max test (issue 12).

Short worlds (2 rows) keep each run to a few seconds; success, detections and their
errors come from the §4.3 metrics against the true geometry:

- an aligned neighbouring block beyond a short headland: the row ends at our
  headland, not in the other block;
- rows curved to the issue's limit, 0.05 1/m (R = 20 m), both ways: every end is
  found, none is invented by the bend;
- rows with 30 % of the plants missing and a sparse canopy (density 0.25): no false
  end in the gaps (two layouts).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

from vinenav.evaluation.metrics import compute_metrics
from vinenav.evaluation.output import run_timed
from vinenav.mission.spec import MissionSpec


def _metrics(tmp_path: Path, world: dict[str, Any], layout_seed: int | None = None) -> Any:
    path = tmp_path / "world.yaml"
    path.write_text(json.dumps(world))  # JSON is YAML
    spec = MissionSpec(algorithm="lidar", world_file=str(path), seed=0, layout_seed=layout_seed)
    result = run_timed(spec)
    return compute_metrics(result.record, result.world)


def _assert_every_end_found(m: Any) -> None:
    assert m["success"], (m["failure_reason"], m["failure_at"])
    endrow = m["endrow"]
    assert (endrow["true_positives"], endrow["false_positives"]) == (m["rows_target"], 0), endrow
    assert endrow["distance_error_m"]["max"] < 0.5, endrow


def test_an_aligned_block_beyond_a_short_headland_does_not_hide_the_row_end(
    tmp_path: Path,
) -> None:
    world = {
        "name": "neighbour",
        "vineyard": {"rows": 2, "row_length_m": 12.0, "headland_m": 2.5},
        "neighbours": [{"side": "end", "gap_m": 2.5, "rows": 2, "aligned": True}],
    }
    m = _metrics(tmp_path, world)
    _assert_every_end_found(m)
    assert all(t["inside_headland"] for t in m["turns"]), m["turns"]


@pytest.mark.parametrize("curvature_1pm", [0.05, -0.05])
def test_rows_curved_to_a_20_m_radius_end_where_they_end(
    tmp_path: Path, curvature_1pm: float
) -> None:
    world = {
        "name": "curved",
        "vineyard": {"rows": 2, "row_length_m": 12.0, "curvature_1pm": curvature_1pm},
    }
    _assert_every_end_found(_metrics(tmp_path, world))


@pytest.mark.parametrize("layout_seed", [1, 2])
def test_missing_plants_and_a_sparse_canopy_make_no_false_end(
    tmp_path: Path, layout_seed: int
) -> None:
    world = {
        "name": "sparse",
        "vineyard": {
            "rows": 2,
            "row_length_m": 25.0,
            "missing_plant_prob": 0.3,
            "canopy_density": 0.25,
        },
    }
    _assert_every_end_found(_metrics(tmp_path, world, layout_seed))
