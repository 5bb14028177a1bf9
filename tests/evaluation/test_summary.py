"""Summary statistics equal a hand computation on fixed inputs (§4.3, §4.4)."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import pytest

from vinenav.evaluation.summary import SummaryError, describe, load_runs, summarize

#: Student's t quantile t_0.975 with 2 degrees of freedom, from the printed tables.
T_975_DF2 = 4.302652729911275


def _metrics(seed: int, success: bool, time_s: float, path_m: float, dev: float) -> dict[str, Any]:
    return {
        "schema": 1,
        "algorithm": "lidar",
        "scenario": "standard",
        "world": "thesis",
        "seed": seed,
        "success": success,
        "failure_reason": None if success else "collision",
        "collisions": 0 if success else 1,
        "mission_time_s": time_s,
        "path_length_m": path_m,
        "wall_time_s": 2.0,
        "center_deviation_m": {
            "mean": dev,
            "max": 2 * dev,
            "per_row": [
                {"row": 1, "mean": dev, "max": 2 * dev},
                {"row": 2, "mean": dev / 2, "max": dev},
            ],
        },
        "endrow": {
            "true_positives": 3 if success else 2,
            "false_positives": 0 if success else 1,
            "missed": 0,
            "accuracy_pct": 100.0 if success else 200.0 / 3.0,
            "precision_pct": 100.0 if success else 200.0 / 3.0,
            "distance_error_m": {"mean": 0.1, "max": 0.2},
        },
        "row_lines": {
            "m": {"accuracy_pct": 99.0 - seed, "precision": 0.01 * (seed + 1)},
            "q": {"accuracy_pct": 90.0 + seed, "precision": 0.05},
            "per_row": [
                {
                    "row": 1,
                    "wall": "left",
                    "m": {"accuracy_pct": 98.0 + seed, "precision": 0.02},
                    "q": {"accuracy_pct": 80.0, "precision": 0.1 * seed},
                }
            ],
        },
    }


RUNS = [
    _metrics(0, True, 100.0, 70.0, 0.10),
    _metrics(1, True, 110.0, 72.0, 0.20),
    _metrics(2, True, 120.0, 77.0, 0.30),
    _metrics(3, False, 40.0, 20.0, 0.90),
]


def _write(root: Path, runs: list[dict[str, Any]]) -> None:
    for m in runs:
        d = root / f"{m['algorithm']}-{m['scenario']}-{m['seed']}"
        d.mkdir(parents=True)
        (d / "metrics.json").write_text(json.dumps(m))


def test_describe_matches_hand_computation() -> None:
    d = describe([100.0, 110.0, 120.0, None])
    assert d["n"] == 3
    assert d["mean"] == pytest.approx(110.0)
    assert d["std"] == pytest.approx(10.0)  # sqrt((100 + 0 + 100) / 2)
    half = T_975_DF2 * 10.0 / math.sqrt(3.0)  # = 24.8414...
    assert d["ci95_low"] == pytest.approx(110.0 - half)
    assert d["ci95_high"] == pytest.approx(110.0 + half)
    assert (d["min"], d["max"]) == (100.0, 120.0)


def test_describe_of_one_value_has_no_spread() -> None:
    assert describe([5.0]) == {
        "n": 1,
        "mean": 5.0,
        "std": None,
        "ci95_low": None,
        "ci95_high": None,
        "min": 5.0,
        "max": 5.0,
    }
    assert describe([])["mean"] is None


def test_summary_of_fixed_runs(tmp_path: Path) -> None:
    _write(tmp_path, RUNS)
    summary = summarize(load_runs(tmp_path))
    assert summary["runs"] == 4
    (g,) = summary["groups"]
    assert (g["world"], g["algorithm"], g["scenario"]) == ("thesis", "lidar", "standard")
    assert g["success_rate_pct"] == pytest.approx(75.0)
    assert g["failed_runs"] == [{"seed": 3, "failure_reason": "collision", "error": None}]
    # Time and path over the three successful runs only.
    assert g["mission_time_s"]["mean"] == pytest.approx(110.0)
    assert g["mission_time_s"]["ci95_high"] == pytest.approx(110.0 + T_975_DF2 * 10 / math.sqrt(3))
    assert g["path_length_m"]["mean"] == pytest.approx(73.0)
    assert g["path_length_m"]["std"] == pytest.approx(math.sqrt((9 + 1 + 16) / 2))
    # Deviation over all four runs: means 0.1, 0.2, 0.3, 0.9; maxes twice that.
    assert g["center_deviation_m"]["mean"]["mean"] == pytest.approx(0.375)
    assert g["center_deviation_m"]["max"]["max"] == pytest.approx(1.8)
    row2 = g["center_deviation_m"]["per_row"][1]
    assert row2["row"] == 2
    assert row2["mean"]["mean"] == pytest.approx(0.375 / 2)
    assert g["endrow"]["accuracy_pct"]["mean"] == pytest.approx((300 + 200 / 3) / 4)
    assert (g["endrow"]["true_positives"], g["endrow"]["false_positives"]) == (11, 1)
    assert g["row_lines"]["m"]["accuracy_pct"]["mean"] == pytest.approx(97.5)  # 99, 98, 97, 96
    assert g["row_lines"]["m"]["precision"]["mean"] == pytest.approx(0.025)
    cell = g["row_lines"]["per_row"][0]
    assert (cell["row"], cell["wall"]) == (1, "left")
    assert cell["m"]["accuracy_pct"]["mean"] == pytest.approx(99.5)
    assert cell["q"]["precision"]["std"] == pytest.approx(math.sqrt(5 / 3) * 0.1)
    assert g["collisions"] == 1


def test_groups_split_by_algorithm_and_scenario(tmp_path: Path) -> None:
    other = _metrics(0, True, 200.0, 75.0, 0.1) | {"algorithm": "gnss", "scenario": "teleop"}
    _write(tmp_path, [*RUNS[:2], other])
    keys = [
        (g["algorithm"], g["scenario"], g["runs"]) for g in summarize(load_runs(tmp_path))["groups"]
    ]
    assert keys == [("gnss", "teleop", 1), ("lidar", "standard", 2)]


def test_empty_campaign_is_a_clear_error(tmp_path: Path) -> None:
    with pytest.raises(SummaryError, match="no finished runs"):
        load_runs(tmp_path)
