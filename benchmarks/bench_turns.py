"""Headland turns at every commanded speed (issue 12, item 4): speed × headland × algorithm.

Generates short straight-row worlds (3 rows × 12 m, so two turns, one each way) with
headlands {2.5, 5} m at the thesis' 2.8 m spacing, and 1.9 m and 3.2 m spacings
with a 2.5 m headland, runs gnss, lidar and hybrid at ``--speed`` {0.3, 0.5, 1.0,
1.5} m/s (standard scenario, seed 0) and prints per run: success, collisions,
mission time, centre deviation and, over its turns, the worst turn metrics of
``metrics.json`` (``max_excursion_m`` beyond the row end, ``loops``,
``heading_reversals``, ``min_clearance_m``) with the acceptance: every turn stays
``headland − 0.3 m`` beyond the row end or less, with 0 loops and 0 heading
reversals, and mission time falls as speed rises. The 3.2 m spacing does not fit
the half circle in a 2.5 m headland at speed: those turns are two quarter arcs.

``python -m benchmarks.bench_turns [--jobs N] [--out DIR] [--speeds 0.5,1.5]`` keeps
the run directories (``trajectory.png`` per run) in DIR; ``make bench`` runs it in a
temporary directory.
"""

from __future__ import annotations

import argparse
import itertools
import json
import os
import tempfile
from pathlib import Path
from typing import Any

from vinenav.evaluation.campaign import CampaignConfig, run_campaign

SPEEDS_MPS = (0.3, 0.5, 1.0, 1.5)
ALGORITHMS = ("gnss", "lidar", "hybrid")
#: (headland m, row spacing m) of the generated worlds
FIELDS = ((2.5, 2.8), (5.0, 2.8), (2.5, 1.9), (2.5, 3.2))
ROWS = 3
ROW_LENGTH_M = 12.0
MARGIN_M = 0.3


def world_documents() -> dict[str, dict[str, Any]]:
    """World name → world YAML document (see ``vinenav.world.config``)."""
    docs: dict[str, dict[str, Any]] = {}
    for headland, spacing in FIELDS:
        name = f"hl{headland:g}_sp{spacing:g}"
        docs[name] = {
            "name": name,
            "vineyard": {
                "rows": ROWS,
                "row_length_m": ROW_LENGTH_M,
                "row_spacing_m": spacing,
                "headland_m": headland,
            },
        }
    return docs


def summarise(run_dir: Path, headland_m: float) -> dict[str, Any]:
    """One table row from a run's ``metrics.json``."""
    m = json.loads((run_dir / "metrics.json").read_text())
    turns = m.get("turns") or []
    dev = (m.get("center_deviation_m") or {}).get("mean")
    excursion = max((t["max_excursion_m"] for t in turns), default=None)
    clearance = [t["min_clearance_m"] for t in turns if t["min_clearance_m"] is not None]
    fits = bool(turns) and all(
        t["completed"]
        and t["max_excursion_m"] <= headland_m - MARGIN_M
        and t["loops"] == 0
        and t["heading_reversals"] == 0
        for t in turns
    )
    return {
        "success": m["success"],
        "failure": m.get("failure_reason") or "",
        "collisions": m["collisions"],
        "time_s": m["mission_time_s"],
        "dev_mean_m": dev,
        "turns": len(turns),
        "excursion_max_m": excursion,
        "loops": sum(t["loops"] for t in turns),
        "reversals": sum(t["heading_reversals"] for t in turns),
        "clearance_min_m": min(clearance, default=None),
        "turns_fit": fits,
    }


def run_grid(out_dir: Path, *, jobs: int, speeds: tuple[float, ...]) -> list[dict[str, Any]]:
    """Write the worlds, run one campaign per speed, return one row per run."""
    world_dir = out_dir / "worlds"
    world_dir.mkdir(parents=True, exist_ok=True)
    docs = world_documents()
    files = []
    for name, doc in docs.items():
        path = world_dir / f"{name}.yaml"
        path.write_text(json.dumps(doc))  # JSON is YAML
        files.append(path)
    rows = []
    for speed in speeds:
        speed_dir = out_dir / f"v{speed:g}"
        cfg = CampaignConfig(
            out_dir=speed_dir,
            algorithms=ALGORITHMS,
            scenarios=("standard",),
            runs=1,
            world_files=tuple(files),
            jobs=jobs,
            speed_mps=speed,
            fixed_layout=True,
        )
        run_campaign(cfg)
        for name, doc in docs.items():
            for algorithm in ALGORITHMS:
                run_dir = speed_dir / name / f"{algorithm}-standard-0"
                row = {"speed_mps": speed, "world": name, "algorithm": algorithm}
                row.update(summarise(run_dir, doc["vineyard"]["headland_m"]))
                row["figure"] = str(run_dir / "trajectory.png")
                rows.append(row)
    return rows


def _fmt(value: Any) -> str:
    return f"{value:.3f}" if isinstance(value, float) else str(value)


def time_falls_with_speed(rows: list[dict[str, Any]]) -> tuple[int, int]:
    """(pairs where mission time fell from one speed to the next, pairs compared)."""
    by_key: dict[tuple[str, str], list[tuple[float, float]]] = {}
    for r in rows:
        if r["success"]:
            key = (r["world"], r["algorithm"])
            by_key.setdefault(key, []).append((r["speed_mps"], r["time_s"]))
    fell = total = 0
    for runs in by_key.values():
        runs.sort()
        for (_, t0), (_, t1) in itertools.pairwise(runs):
            total += 1
            fell += t1 < t0
    return fell, total


def print_table(rows: list[dict[str, Any]], *, figures: bool) -> None:
    """The grid as a Markdown table, then the totals against the target."""
    keys = [k for k in rows[0] if figures or k != "figure"]
    print("| " + " | ".join(keys) + " |")
    print("|" + " --- |" * len(keys))
    for row in rows:
        print("| " + " | ".join(_fmt(row[k]) for k in keys) + " |")
    ok = sum(1 for r in rows if r["success"] and r["collisions"] == 0)
    fit = sum(1 for r in rows if r["turns_fit"])
    fell, total = time_falls_with_speed(rows)
    print(f"succeeded with 0 collisions: {ok}/{len(rows)} (target {len(rows)}/{len(rows)})")
    print(
        f"every turn within headland − {MARGIN_M} m, 0 loops, 0 reversals: {fit}/{len(rows)} "
        f"(target {len(rows)}/{len(rows)})"
    )
    print(f"mission time fell with speed: {fell}/{total} speed steps (target {total}/{total})")


def main(argv: list[str] | None = None) -> None:
    """Run the grid (``make bench``: in a temporary directory, all CPUs)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    parser.add_argument("--out", type=Path, default=None, help="keep the runs here")
    parser.add_argument(
        "--speeds", default=",".join(f"{s:g}" for s in SPEEDS_MPS), help="m/s, comma-separated"
    )
    args = parser.parse_args([] if argv is None else argv)
    speeds = tuple(float(s) for s in args.speeds.split(","))
    print(f"(load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} CPUs)")
    if args.out is not None:
        print_table(run_grid(args.out, jobs=args.jobs, speeds=speeds), figures=True)
        return
    with tempfile.TemporaryDirectory() as tmp:
        print_table(run_grid(Path(tmp), jobs=args.jobs, speeds=speeds), figures=False)


if __name__ == "__main__":
    import sys

    main(sys.argv[1:])
