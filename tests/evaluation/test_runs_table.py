"""``runs.parquet``: one row per run, read back with pandas and checked against metrics.json."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pandas as pd
import pytest
import yaml

from tests.evaluation import campaign_fns
from vinenav.evaluation.campaign import CampaignConfig, run_campaign
from vinenav.evaluation.report import build_report
from vinenav.evaluation.runs_table import COLUMNS

ROOT = Path(__file__).resolve().parents[2]
WORLDS = {
    "tiny": "name: tiny\nvineyard: {rows: 2, row_length_m: 8.0}\n",
    "tilted": (
        "name: tilted\nseed: 4\n"
        "vineyard: {rows: 2, row_length_m: 9.0, heading_deg: 30.0, row_spacing_m: 2.5,"
        " headland_m: 4.0, missing_plant_prob: 0.1, canopy_density: 0.4}\n"
        "neighbours: [{side: end, gap_m: 6.0}, {side: left, gap_m: 3.0, rows: 2, aligned: false}]\n"
        "obstacles: [{x_m: 40.0, y_m: 40.0, radius_m: 0.2}]\n"
    ),
}


def test_campaign_writes_one_row_per_run_matching_its_metrics(tmp_path: Path) -> None:
    files = []
    for name, text in WORLDS.items():
        path = tmp_path / f"{name}.yaml"
        path.write_text(text)
        files.append(path)
    out = tmp_path / "camp"
    cfg = CampaignConfig(
        out_dir=out,
        algorithms=("gnss", "lidar"),
        scenarios=("standard",),
        runs=2,
        world_files=tuple(files),
        jobs=1,
        run_fn=campaign_fns.raising_run,  # seed 1 raises: a failed row with few metrics
    )
    run_campaign(cfg)
    report = build_report(out)
    assert report.runs == out / "runs.parquet"
    table = pd.read_parquet(out / "runs.parquet")
    assert list(table.columns) == list(COLUMNS)
    assert len(table) == 8
    for _, row in table.iterrows():
        metrics = json.loads((out / row["run"] / "metrics.json").read_text())
        world = yaml.safe_load(WORLDS[row["world"]])
        v = world["vineyard"]
        assert row["algorithm"] == metrics["algorithm"]
        assert row["scenario"] == "standard"
        assert row["seed"] == metrics["seed"]
        assert row["faults"] == ""
        assert bool(row["success"]) is metrics["success"]
        assert row["rows"] == v["rows"]
        assert row["row_length_m"] == v["row_length_m"]
        assert row["heading_deg"] == v.get("heading_deg", 0.0)
        assert row["row_spacing_m"] == v.get("row_spacing_m", 2.8)
        assert row["headland_m"] == v.get("headland_m", 5.0)
        assert row["missing_plant_prob"] == v.get("missing_plant_prob", 0.0)
        assert row["canopy_density"] == v.get("canopy_density", 0.6)
        neighbours = world.get("neighbours", [])
        assert row["neighbours"] == len(neighbours)
        assert row["neighbour_sides"] == ",".join(n["side"] for n in neighbours)
        assert bool(row["neighbour_aligned_end"]) is (row["world"] == "tilted")
        assert row["obstacles"] == len(world.get("obstacles", []))
        if metrics["seed"] == 1:  # raised: no path, no deviation, a reason
            assert row["failure_reason"] == "exception"
            assert pd.isna(row["km"])
            assert pd.isna(row["center_dev_mean_m"])
            continue
        assert pd.isna(row["failure_reason"])
        assert row["km"] == pytest.approx(metrics["path_length_m"] / 1000.0)
        assert row["km"] > 0.016  # two rows of 8 m at least
        assert row["center_dev_mean_m"] == metrics["center_deviation_m"]["mean"]
        assert row["center_dev_max_m"] == metrics["center_deviation_m"]["max"]
        assert row["endrow_error_m"] == metrics["endrow"]["distance_error_m"]["mean"]
        assert row["mission_time_s"] == metrics["mission_time_s"]
        assert row["layout_seed"] == metrics["layout_seed"]
        turns = [t for t in metrics["turns"] if t["completed"]]
        assert row["turns"] == len(turns) == 1
        assert row["turn_max_excursion_m"] == max(t["max_excursion_m"] for t in turns)
        assert row["turn_loops"] == sum(t["loops"] for t in turns)
        assert row["turn_heading_reversals"] == sum(t["heading_reversals"] for t in turns)
        assert math.isfinite(row["turn_max_excursion_m"])


def test_readme_names_every_column() -> None:
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    section = text.split("<!-- section:campaign -->", 1)[1].split("<!-- /section:campaign -->")[0]
    for name in COLUMNS:
        assert f"`{name}`" in section, name
