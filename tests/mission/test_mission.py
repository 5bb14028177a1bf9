"""Whole missions in the thesis world (§4.2): seeded runs judged by the §4.3 metrics."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from vinenav.evaluation.metrics import compute_metrics
from vinenav.evaluation.output import run_timed, write_run
from vinenav.mission.scenarios import start_config, teleop_plan
from vinenav.mission.spec import MissionSpec
from vinenav.world import WorldConfig


@pytest.mark.parametrize("algorithm", ["lidar", "gnss"])
def test_standard_mission_covers_three_rows(algorithm: str, tmp_path: Path) -> None:
    result = run_timed(MissionSpec(algorithm=algorithm, scenario="standard", seed=0))
    metrics = write_run(result, tmp_path)
    assert metrics["success"] is True, metrics["failure_reason"]
    assert metrics["collisions"] == 0
    assert metrics["rows_completed"] == 3
    # Thesis: position agnostic stays within 0.25 m of the centre on average.
    assert metrics["center_deviation_m"]["mean"] <= 0.25
    assert metrics["center_deviation_m"]["max"] <= 0.7
    assert metrics["endrow"]["accuracy_pct"] == 100.0
    assert metrics["endrow"]["precision_pct"] == 100.0
    # Serpentine coverage of 3 rows of 20 m: about 66–75 m of path (§4.2.2).
    assert 60.0 <= metrics["path_length_m"] <= 85.0
    assert metrics["row_lines"]["m"]["abs_error_deg_mean"] <= 3.0
    # The files of a run, metrics.json last and complete.
    assert json.loads((tmp_path / "metrics.json").read_text())["schema"] == 2
    csv = (tmp_path / "trajectory.csv").read_text().splitlines()
    assert csv[0].startswith("t_s,true_x_m,true_y_m,true_yaw_rad,est_x_m")
    assert len(csv) == len(result.record) + 1
    assert (tmp_path / "trajectory.png").stat().st_size > 10_000
    modes = set(result.record.mode.tolist())
    assert modes == {"inrow", "endrow"}


def test_misaligned_start_is_right_of_the_centre_as_far_as_the_rows_allow() -> None:
    # Thesis world: 2.8 m rows, 0.5 m canopy, 0.43 m Jackal → 0.935 m free, 5 cm kept.
    cfg = start_config(WorldConfig(), "misaligned", offset_m=-1.0)
    assert cfg.start.lateral_offset_m == pytest.approx(-0.885)
    wide = WorldConfig.model_validate({"vineyard": {"row_spacing_m": 3.2}})
    assert start_config(wide, "misaligned", offset_m=-1.0).start.lateral_offset_m == -1.0
    assert start_config(WorldConfig(), "standard", offset_m=-1.0).start.lateral_offset_m == 0.0


@pytest.mark.parametrize("seed", [0, 1, 7])
def test_teleop_plan_is_seeded_and_covers_rows_and_turns(seed: int) -> None:
    plan = teleop_plan(seed, 5)
    assert plan == teleop_plan(seed, 5)
    phases = sorted({w.phase for w in plan})
    assert len(phases) >= 3
    assert {p % 2 for p in phases} == {0, 1}  # in rows (even) and in turns (odd)
    for phase in phases:
        swerve = [w for w in plan if w.phase == phase]
        total_s = sum(w.duration_s for w in swerve)
        assert 1.0 <= total_s <= 3.0
        yaws = np.array([w.twist.angular_z_radps * w.duration_s for w in swerve])
        assert 0.25 <= abs(yaws[0]) <= 0.45  # pushed in yaw …
        assert np.sign(yaws[1]) == -np.sign(yaws[0])  # … and swerved back: shifted sideways
    assert teleop_plan(seed + 1, 5) != plan


def test_lidar_misaligned_start_recovers_to_the_centre() -> None:
    result = run_timed(MissionSpec(algorithm="lidar", scenario="misaligned", seed=0))
    metrics = compute_metrics(result.record, result.world)
    assert metrics["success"] is True, metrics["failure_reason"]
    assert result.world.config.start.lateral_offset_m == pytest.approx(-0.885)
    rows = metrics["center_deviation_m"]["per_row"]
    # Row 1 starts 0.885 m off; rows 2 and 3 are driven near the centre (§4.2.4).
    assert rows[0]["max"] >= 0.8
    assert rows[1]["mean"] <= 0.1
    assert rows[2]["mean"] <= 0.1
