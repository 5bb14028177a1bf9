"""Headland turns that fit the headland at any commanded speed (issue 12, item 4).

Whole missions on short worlds (2 rows × 8 m: one turn, a few seconds each) at the
ends of the speed range and the tightest headland of the class, every algorithm.
The acceptance is the turn metrics of ``metrics.json`` (ground truth): the turn is
completed, its farthest point beyond the row end is at most ``headland − 0.3 m``,
with no loop and no reversal of the sense of rotation; the run succeeds without a
collision. ``make bench`` (``benchmarks/bench_turns.py``) runs the speed × headland ×
algorithm grid.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

from vinenav.evaluation.metrics import compute_metrics
from vinenav.evaluation.output import run_timed
from vinenav.mission.spec import MissionSpec

MARGIN_M = 0.3


def _metrics(
    tmp_path: Path, algorithm: str, speed: float, headland: float, spacing: float
) -> dict[str, Any]:
    world = {
        "name": f"hl{headland:g}_sp{spacing:g}",
        "vineyard": {
            "rows": 2,
            "row_length_m": 8.0,
            "row_spacing_m": spacing,
            "headland_m": headland,
        },
    }
    path = tmp_path / "world.yaml"
    path.write_text(json.dumps(world))  # JSON is YAML
    spec = MissionSpec(algorithm=algorithm, world_file=str(path), seed=0, speed_mps=speed)
    result = run_timed(spec)
    return compute_metrics(result.record, result.world)


@pytest.mark.parametrize(
    ("algorithm", "speed", "headland", "spacing"),
    [
        ("gnss", 1.5, 2.5, 2.8),  # chattered in place at 1.0 m/s, 147.5 s in the thesis world
        ("gnss", 0.3, 2.5, 3.2),
        ("lidar", 1.5, 2.5, 3.2),  # looped twice per turn at 1.5 m/s; here two quarter arcs
        ("lidar", 0.5, 2.5, 2.8),  # overshot the circle and turned back at 0.5 m/s
        ("hybrid", 1.0, 2.5, 2.8),
        ("hybrid", 1.5, 5.0, 3.2),
    ],
)
def test_the_turn_fits_the_headland_without_loops_or_reversals(
    tmp_path: Path, algorithm: str, speed: float, headland: float, spacing: float
) -> None:
    metrics = _metrics(tmp_path, algorithm, speed, headland, spacing)
    assert metrics["success"] is True, metrics["failure_reason"]
    assert metrics["collisions"] == 0
    (turn,) = metrics["turns"]
    assert turn["completed"] is True
    assert turn["max_excursion_m"] <= headland - MARGIN_M
    assert turn["loops"] == 0
    assert turn["heading_reversals"] == 0
    assert 150.0 <= turn["rotation_deg"] <= 210.0  # one U-turn, no spinning in place


def test_a_headland_too_short_for_an_arc_is_turned_in_place(tmp_path: Path) -> None:
    # 1.2 m leave 0.75 m at 0.5 m/s: no arc of 0.5 m fits beyond the 0.35 m clearance.
    # The robot drives out, turns in place, crosses, turns in place and enters: the
    # most compact turn whose body clears the last plants, inside the headland.
    metrics = _metrics(tmp_path, "lidar", 0.5, 1.2, 2.8)
    assert metrics["success"] is True, metrics["failure_reason"]
    assert metrics["collisions"] == 0
    (turn,) = metrics["turns"]
    assert turn["inside_headland"] is True
    assert turn["loops"] == 0
    assert turn["heading_reversals"] == 0
