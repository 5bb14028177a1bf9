"""Every algorithm at every row heading: short straight-row worlds (issue 12, item 1).

Generates 3-row × 12 m worlds at the headings {0, 45, 90, 135, 180, 270}° and, at 0°
and 90°, a start in the left-most row (item 7: its first turn goes right), then runs
gnss, lidar and hybrid on each (standard scenario, seed 0) in a campaign and prints,
per run: success, failure reason, collisions, rows completed, mission time, centre
deviation (mean / max, from the chord-based metrics, exact for straight rows), the
side of the first headland turn read from the true trajectory (the sign of its yaw
change: + = left) and the run's ``trajectory.png``. Target: every run succeeds with
0 collisions; the left-most starts turn right first, the others left.

``python -m benchmarks.bench_headings [--jobs N] [--seeds N] [--out DIR]`` keeps the
run directories (figures) in DIR; ``make bench`` runs it in a temporary directory.
"""

from __future__ import annotations

import argparse
import csv
import itertools
import json
import math
import os
import tempfile
from pathlib import Path
from typing import Any

from vinenav.evaluation.campaign import CampaignConfig, run_campaign

HEADINGS_DEG = (0.0, 45.0, 90.0, 135.0, 180.0, 270.0)
LEFT_MOST_START_HEADINGS_DEG = (0.0, 90.0)
ALGORITHMS = ("gnss", "lidar", "hybrid")
ROWS = 3
ROW_LENGTH_M = 12.0


def world_documents() -> dict[str, dict[str, Any]]:
    """World name → world YAML document (see ``vinenav.world.config``)."""
    docs: dict[str, dict[str, Any]] = {}
    for heading in HEADINGS_DEG:
        name = f"h{heading:03.0f}"
        docs[name] = {
            "name": name,
            "vineyard": {"rows": ROWS, "row_length_m": ROW_LENGTH_M, "heading_deg": heading},
        }
    for heading in LEFT_MOST_START_HEADINGS_DEG:
        name = f"h{heading:03.0f}_leftmost"
        docs[name] = {
            "name": name,
            "vineyard": {"rows": ROWS, "row_length_m": ROW_LENGTH_M, "heading_deg": heading},
            "start": {"row": ROWS},
        }
    return docs


def first_turn_side(trajectory_csv: Path) -> str:
    """``left``/``right``: the sign of the true yaw change over the first end-row stretch."""
    with trajectory_csv.open() as f:
        rows = list(csv.DictReader(f))
    yaws = []
    for row in rows:
        if row["mode"] == "endrow":
            yaws.append(float(row["true_yaw_rad"]))
        elif yaws:
            break
    if len(yaws) < 2:
        return "none"
    turned = sum(math.remainder(b - a, math.tau) for a, b in itertools.pairwise(yaws))
    return "left" if turned > 0.0 else "right"


def run_grid(out_dir: Path, *, jobs: int, seeds: int) -> list[dict[str, Any]]:
    """Write the worlds, run the campaign, return one summary row per run."""
    world_dir = out_dir / "worlds"
    world_dir.mkdir(parents=True, exist_ok=True)
    files = []
    for name, doc in world_documents().items():
        path = world_dir / f"{name}.yaml"
        path.write_text(json.dumps(doc))  # JSON is YAML
        files.append(path)
    cfg = CampaignConfig(
        out_dir=out_dir,
        algorithms=ALGORITHMS,
        scenarios=("standard",),
        runs=seeds,
        world_files=tuple(files),
        jobs=jobs,
    )
    run_campaign(cfg)
    rows = []
    for name in world_documents():
        for algorithm in ALGORITHMS:
            for seed in range(seeds):
                run_dir = out_dir / name / f"{algorithm}-standard-{seed}"
                m = json.loads((run_dir / "metrics.json").read_text())
                dev = m.get("center_deviation_m") or {}
                rows.append(
                    {
                        "world": name,
                        "algorithm": algorithm,
                        "seed": seed,
                        "success": m["success"],
                        "failure": m.get("failure_reason") or "",
                        "collisions": m["collisions"],
                        "rows": f"{m['rows_completed']}/{m['rows_target']}",
                        "time_s": m["mission_time_s"],
                        "dev_mean_m": dev.get("mean"),
                        "dev_max_m": dev.get("max"),
                        "first_turn": first_turn_side(run_dir / "trajectory.csv"),
                        "figure": str(run_dir / "trajectory.png"),
                    }
                )
    return rows


def _fmt(value: Any) -> str:
    return f"{value:.3f}" if isinstance(value, float) else str(value)


def print_table(rows: list[dict[str, Any]], *, figures: bool) -> None:
    """The grid as a Markdown table, then the totals against the target."""
    keys = [k for k in rows[0] if figures or k != "figure"]
    print("| " + " | ".join(keys) + " |")
    print("|" + " --- |" * len(keys))
    for row in rows:
        print("| " + " | ".join(_fmt(row[k]) for k in keys) + " |")
    ok = sum(1 for r in rows if r["success"] and r["collisions"] == 0)
    expected_turn = sum(
        1
        for r in rows
        if r["first_turn"] == ("right" if r["world"].endswith("leftmost") else "left")
    )
    print(f"succeeded with 0 collisions: {ok}/{len(rows)} (target {len(rows)}/{len(rows)})")
    print(
        f"first turn toward the other rows: {expected_turn}/{len(rows)} "
        f"(target {len(rows)}/{len(rows)}: right from the left-most row, else left)"
    )


def main(argv: list[str] | None = None) -> None:
    """Run the grid (``make bench``: in a temporary directory, all CPUs, one seed)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    parser.add_argument("--seeds", type=int, default=1)
    parser.add_argument("--out", type=Path, default=None, help="keep the runs here")
    args = parser.parse_args([] if argv is None else argv)
    print(f"(load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} CPUs)")
    if args.out is not None:
        print_table(run_grid(args.out, jobs=args.jobs, seeds=args.seeds), figures=True)
        return
    with tempfile.TemporaryDirectory() as tmp:
        print_table(run_grid(Path(tmp), jobs=args.jobs, seeds=args.seeds), figures=False)


if __name__ == "__main__":
    import sys

    main(sys.argv[1:])
