"""Whole missions at any row heading and from the left-most row (issue 12, items 1 and 7).

Short straight rows (3 × 12 m) keep each run to a few seconds. A covering design
drives every heading once and every algorithm at two of them, the GNSS baseline —
which fitted its lines in `map` and could not drive north–south rows — at three;
`make bench` (``benchmarks/bench_headings.py``) runs the full heading × algorithm
grid. Success, collisions and deviation come from the §4.3 metrics; which rows
were driven, and the side of the first turn, from the true trajectory (its net yaw
change: position agnostic's turns can still loop, issue 12 item 4, so only its sign
is asserted; the row entered next is the side's proof).
"""

from __future__ import annotations

import itertools
import json
import math
from pathlib import Path

import numpy as np
import pytest

from vinenav.evaluation.metrics import compute_metrics
from vinenav.evaluation.output import run_timed
from vinenav.mission.runner import MissionResult
from vinenav.mission.spec import MissionSpec


def _run(tmp_path: Path, algorithm: str, heading_deg: float, start_row: int = 1) -> MissionResult:
    world = {
        "name": f"h{heading_deg:g}",
        "vineyard": {"rows": 3, "row_length_m": 12.0, "heading_deg": heading_deg},
        "start": {"row": start_row},
    }
    path = tmp_path / "world.yaml"
    path.write_text(json.dumps(world))  # JSON is YAML
    return run_timed(MissionSpec(algorithm=algorithm, world_file=str(path), seed=0))


def _rows_driven(result: MissionResult) -> list[int]:
    """The rows the true position passed through in-row, in order, from the geometry."""
    record, world = result.record, result.world
    order: list[tuple[int, int]] = []
    for row in world.rows:
        inside = row.distance_to_centerline(record.true_pose[:, :2]) < row.width_m / 2.0
        s, _v = world.to_row_coords(record.true_pose[:, :2])
        inside &= (s > 1.0) & (s < world.frame.length_m - 1.0) & (record.mode == "inrow")
        if inside.any():
            order.append((int(np.argmax(inside)), row.index))
    return [index for _t, index in sorted(order)]


def _first_turn_yaw_rad(result: MissionResult) -> float:
    """Signed yaw change (+ = left) of the true pose over the first end-row stretch."""
    record = result.record
    endrow = np.flatnonzero(record.mode == "endrow")
    assert endrow.size, "the mission never turned"
    stop = endrow[0] + int(np.argmax(record.mode[endrow[0] :] != "endrow"))
    yaw = record.true_pose[endrow[0] : stop + 1, 2]
    return float(sum(math.remainder(b - a, math.tau) for a, b in itertools.pairwise(yaw)))


@pytest.mark.parametrize(
    ("algorithm", "heading_deg"),
    [
        ("gnss", 90.0),  # north–south rows: timed out with 0 rows
        ("gnss", 135.0),  # collided within 30 s at 123°
        ("gnss", 270.0),
        ("lidar", 45.0),
        ("lidar", 180.0),
        ("hybrid", 0.0),
    ],
)
def test_every_algorithm_covers_rows_at_any_heading(
    tmp_path: Path, algorithm: str, heading_deg: float
) -> None:
    result = _run(tmp_path, algorithm, heading_deg)
    metrics = compute_metrics(result.record, result.world)
    assert metrics["success"] is True, metrics["failure_reason"]
    assert metrics["collisions"] == 0
    assert metrics["rows_completed"] == 3
    assert metrics["endrow"]["accuracy_pct"] == 100.0
    # The thesis world (rows along x) gives 0.031–0.038 m: the heading changes nothing.
    assert metrics["center_deviation_m"]["mean"] <= 0.08
    assert _rows_driven(result) == [1, 2, 3]
    assert _first_turn_yaw_rad(result) > 0.0  # a left turn (π, or 3π with item 4's loop)


@pytest.mark.parametrize("algorithm", ["gnss", "lidar"])
def test_a_start_in_the_left_most_row_turns_right_first(tmp_path: Path, algorithm: str) -> None:
    result = _run(tmp_path, algorithm, 90.0, start_row=3)
    metrics = compute_metrics(result.record, result.world)
    assert metrics["success"] is True, metrics["failure_reason"]
    assert metrics["collisions"] == 0
    assert _rows_driven(result) == [3, 2, 1]
    assert _first_turn_yaw_rad(result) < 0.0  # a right turn
