"""Campaigns with vinenav's ``hybrid`` algorithm and ``gnss_degraded`` scenario.

The per-run function is the scripted one of ``tests.evaluation.campaign_fns``: these
tests check the names flow through validation, summary, report labels and figures.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from tests.evaluation import campaign_fns
from vinenav.evaluation.campaign import (
    ALGORITHMS,
    SCENARIOS,
    CampaignConfig,
    CampaignError,
    run_campaign,
)
from vinenav.evaluation.report import build_report
from vinenav.evaluation.summary import group_order


def test_defaults_stay_the_thesis_pair_and_scenarios() -> None:
    assert ALGORITHMS == ("gnss", "lidar")
    assert SCENARIOS == ("standard", "misaligned", "teleop")
    assert group_order("w", "a", "gnss_degraded") > group_order("w", "a", "teleop")


def test_hybrid_and_gnss_degraded_reach_summary_report_and_figures(tmp_path: Path) -> None:
    world = tmp_path / "tiny.yaml"
    world.write_text("name: tiny\nvineyard: {rows: 2, row_length_m: 8.0}\n")
    out = tmp_path / "camp"
    cfg = CampaignConfig(
        out_dir=out,
        algorithms=("lidar", "hybrid"),
        scenarios=("gnss_degraded",),
        runs=1,
        world_files=(world,),
        jobs=1,
        run_fn=campaign_fns.scripted_run,
    )
    result = run_campaign(cfg)
    assert (result.total, result.done, result.failed) == (2, 2, 0)
    files = build_report(out)
    summary = json.loads(files.summary.read_text())
    assert {(g["algorithm"], g["scenario"]) for g in summary["groups"]} == {
        ("hybrid", "gnss_degraded"),
        ("lidar", "gnss_degraded"),
    }
    names = {p.name for p in (out / "figures").iterdir()}
    assert "tiny_hybrid_gnss_degraded_trajectories.png" in names
    assert "tiny_comparison.png" in names
    report = files.report.read_text()
    assert "Hybrid (LiDAR + GNSS end of row)" in report
    assert "gnss_degraded" in report


def test_unknown_names_are_still_rejected(tmp_path: Path) -> None:
    with pytest.raises(CampaignError, match="unknown algorithm 'fusion'"):
        run_campaign(CampaignConfig(out_dir=tmp_path, algorithms=("fusion",)))
    with pytest.raises(CampaignError, match="choose from standard, misaligned, teleop, gnss_"):
        run_campaign(CampaignConfig(out_dir=tmp_path, scenarios=("fog",)))
