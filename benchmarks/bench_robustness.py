"""Every algorithm on the any-vineyard sweep (issue 12's acceptance).

Runs the pairwise covering design of ``vinenav.evaluation.sweep`` (30 worlds:
heading × curvature crossed in full, every pair of levels of spacing, headland,
missing plants and an aligned neighbouring block in some world) with gnss, lidar
and hybrid, standard scenario, as one campaign; prints one row per run (success,
failure reason, collisions, centre deviation, end-of-row error, the worst turn's
excursion beyond the row end against the headland, loops) and the totals against
the target (every run succeeds, 0 collisions, 0 ``left_field``).

``python -m benchmarks.bench_robustness [--rows N] [--length M] [--seeds N] [--jobs N]
[--out DIR] [--report FILE]`` keeps the runs in DIR; ``--report`` writes the
Markdown results page (docs/results/robustness.md) with its figures beside it.
"""

from __future__ import annotations

import argparse
import json
import os
import tempfile
from pathlib import Path
from typing import Any

from vinenav.evaluation.campaign import CampaignConfig, run_campaign
from vinenav.evaluation.sweep import Condition, covering_design, world_document

ALGORITHMS = ("gnss", "lidar", "hybrid")


def run_sweep(
    out_dir: Path, *, rows: int, length_m: float, seeds: int, jobs: int
) -> list[dict[str, Any]]:
    """Write the worlds, run the campaign, return one summary row per run."""
    world_dir = out_dir / "worlds"
    world_dir.mkdir(parents=True, exist_ok=True)
    design = covering_design()
    files = []
    for cond in design:
        path = world_dir / f"{cond.name}.yaml"
        path.write_text(json.dumps(world_document(cond, rows=rows, row_length_m=length_m)))
        files.append(path)
    cfg = CampaignConfig(
        out_dir=out_dir,
        algorithms=ALGORITHMS,
        scenarios=("standard",),
        runs=seeds,
        world_files=tuple(files),
        jobs=jobs,
        fixed_layout=True,
    )
    run_campaign(cfg)
    return [
        summarise(cond, out_dir / cond.name / f"{algorithm}-standard-{seed}", algorithm, seed)
        for cond in design
        for algorithm in ALGORITHMS
        for seed in range(seeds)
    ]


def summarise(cond: Condition, run_dir: Path, algorithm: str, seed: int) -> dict[str, Any]:
    """One run's row: its conditions and the metrics the acceptance reads."""
    m = json.loads((run_dir / "metrics.json").read_text())
    dev = m.get("center_deviation_m") or {}
    err = (m.get("endrow") or {}).get("distance_error_m") or {}
    turns = m.get("turns") or []
    excursion = max((t["max_excursion_m"] or 0.0 for t in turns), default=None)
    return {
        "world": cond.name,
        "heading_deg": cond.heading_deg,
        "curvature_1pm": cond.curvature_1pm,
        "spacing_m": cond.row_spacing_m,
        "headland_m": cond.headland_m,
        "missing": cond.missing_plant_prob,
        "neighbour": cond.neighbour,
        "algorithm": algorithm,
        "seed": seed,
        "success": bool(m["success"]),
        "failure": m.get("failure_reason") or "",
        "collisions": m["collisions"],
        "time_s": m["mission_time_s"],
        "dev_mean_m": dev.get("mean"),
        "endrow_err_m": err.get("max"),
        "excursion_m": excursion,
        "loops": sum(t.get("loops") or 0 for t in turns),
        "figure": str(run_dir / "trajectory.png"),
    }


def _fmt(value: Any) -> str:
    if isinstance(value, bool):
        return "yes" if value else "no"
    return f"{value:.3f}" if isinstance(value, float) else str(value)


def table(rows: list[dict[str, Any]], keys: list[str]) -> list[str]:
    """Markdown table lines of ``rows`` over ``keys``."""
    out = ["| " + " | ".join(keys) + " |", "|" + " --- |" * len(keys)]
    out += ["| " + " | ".join(_fmt(r[k]) for k in keys) + " |" for r in rows]
    return out


def totals(rows: list[dict[str, Any]]) -> list[str]:
    """Per algorithm: successes, collisions, left_field, against the target."""
    lines = []
    for algorithm in ALGORITHMS:
        mine = [r for r in rows if r["algorithm"] == algorithm]
        ok = sum(r["success"] for r in mine)
        collisions = sum(r["collisions"] > 0 for r in mine)
        left = sum(r["failure"] == "left_field" for r in mine)
        lines.append(
            f"{algorithm}: {ok}/{len(mine)} succeeded ({100.0 * ok / max(1, len(mine)):.0f} %), "
            f"{collisions} with collisions, {left} left_field (target ≥ 99 %, 0, 0)"
        )
    return lines


def main(argv: list[str] | None = None) -> None:
    """Run the sweep (``make bench``: in a temporary directory, all CPUs, one seed)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rows", type=int, default=2)
    parser.add_argument("--length", type=float, default=10.0, help="row length, m")
    parser.add_argument("--seeds", type=int, default=1)
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    parser.add_argument("--out", type=Path, default=None, help="keep the runs here")
    parser.add_argument("--report", type=Path, default=None, help="write the results page")
    args = parser.parse_args([] if argv is None else argv)
    print(f"(load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} CPUs)")
    keys = ["world", "algorithm", "success", "failure", "collisions", "time_s"]
    keys += ["dev_mean_m", "endrow_err_m", "excursion_m", "loops"]

    def go(out: Path) -> None:
        rows = run_sweep(
            out, rows=args.rows, length_m=args.length, seeds=args.seeds, jobs=args.jobs
        )
        print("\n".join(table(rows, keys)))
        print("\n".join(totals(rows)))
        (out / "sweep.json").write_text(json.dumps(rows, indent=1))
        if args.report is not None:
            from benchmarks.robustness_report import write_report

            write_report(rows, args.report, rows_per_world=args.rows, length_m=args.length)

    if args.out is not None:
        go(args.out)
        return
    with tempfile.TemporaryDirectory() as tmp:
        go(Path(tmp))


if __name__ == "__main__":
    import sys

    main(sys.argv[1:])
