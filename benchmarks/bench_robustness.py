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
``--long`` runs the long-row set instead: :data:`LONG_CONDITIONS`, 4 rows of
``--length`` (100 m by default there), every algorithm — field-length rows, where a
missed row end or a lost wall shows.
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

#: Long rows: realistic bends for 100–150 m rows (0.01 1/m turns a 100 m row 57°).
LONG_CONDITIONS = (
    Condition(0.0, 0.0, 2.8, 5.0, 0.0, False),
    Condition(90.0, 0.01, 2.2, 2.5, 0.3, True),
    Condition(135.0, -0.005, 1.9, 5.0, 0.3, False),
    Condition(270.0, 0.005, 2.8, 2.5, 0.0, True),
)


def run_sweep(
    out_dir: Path,
    *,
    rows: int,
    length_m: float,
    seeds: int,
    jobs: int,
    design: tuple[Condition, ...] | None = None,
) -> list[dict[str, Any]]:
    """Write the worlds, run the campaign, return one summary row per run."""
    world_dir = out_dir / "worlds"
    world_dir.mkdir(parents=True, exist_ok=True)
    design = design or tuple(covering_design())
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
    parser.add_argument("--rows", type=int, default=None, help="rows per world (2; --long 4)")
    parser.add_argument("--length", type=float, default=None, help="row length, m (10; --long 100)")
    parser.add_argument("--long", action="store_true", help="the long-row set")
    parser.add_argument("--seeds", type=int, default=1)
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    parser.add_argument("--out", type=Path, default=None, help="keep the runs here")
    parser.add_argument("--report", type=Path, default=None, help="write the results page")
    args = parser.parse_args([] if argv is None else argv)
    print(f"(load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} CPUs)")
    keys = ["world", "algorithm", "success", "failure", "collisions", "time_s"]
    keys += ["dev_mean_m", "endrow_err_m", "excursion_m", "loops"]

    n_rows = args.rows or (4 if args.long else 2)
    length = args.length or (100.0 if args.long else 10.0)
    design = LONG_CONDITIONS if args.long else None

    def go(out: Path) -> None:
        rows = run_sweep(
            out, rows=n_rows, length_m=length, seeds=args.seeds, jobs=args.jobs, design=design
        )
        print("\n".join(table(rows, keys)))
        print("\n".join(totals(rows)))
        (out / "sweep.json").write_text(json.dumps(rows, indent=1))
        if args.report is not None:
            from benchmarks.robustness_report import write_report

            write_report(
                rows, args.report, rows_per_world=n_rows, length_m=length, long_rows=args.long
            )

    if args.out is not None:
        go(args.out)
        return
    with tempfile.TemporaryDirectory() as tmp:
        go(Path(tmp))


if __name__ == "__main__":
    import sys

    main(sys.argv[1:])
