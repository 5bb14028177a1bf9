"""``vinenav campaign``: every algorithm × scenario × seed, in parallel, resumable (issue 7)."""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path
from typing import Any

from vinenav.cli.options import add_faults_option, csv_list
from vinenav.evaluation.atomic import writable_dir
from vinenav.evaluation.campaign import (
    ALGORITHMS,
    ENGINES,
    KNOWN_ALGORITHMS,
    KNOWN_SCENARIOS,
    SCENARIOS,
    CampaignConfig,
    LineProgress,
    ProgressSink,
    RichProgress,
    run_campaign,
)
from vinenav.evaluation.report import build_report


def register(subparsers: Any) -> None:
    """Add ``vinenav campaign``."""
    p = subparsers.add_parser(
        "campaign",
        help="run algorithms × scenarios × seeds, then write summary, report and figures",
        description="Run every combination in worker processes; re-running the same "
        "command resumes (finished runs are skipped, partial ones redone).",
    )
    p.add_argument(
        "--algorithms",
        type=csv_list,
        default=ALGORITHMS,
        help=(
            f"comma-separated, from {','.join(KNOWN_ALGORITHMS)} "
            f"(default: {','.join(ALGORITHMS)}, the thesis pair)"
        ),
    )
    p.add_argument(
        "--scenarios",
        type=csv_list,
        default=SCENARIOS,
        help=(
            f"comma-separated, from {','.join(KNOWN_SCENARIOS)} "
            f"(default: {','.join(SCENARIOS)}, the thesis' three)"
        ),
    )
    add_faults_option(p)
    p.add_argument("--runs", type=int, default=10, help="seeds per combination (default: 10)")
    p.add_argument("--seed-base", type=int, default=0, help="first seed (default: 0)")
    p.add_argument(
        "--world",
        action="append",
        default=None,
        metavar="FILE",
        nargs="+",
        help="world YAML file(s) (default: the built-in thesis world)",
    )
    p.add_argument(
        "--jobs",
        type=int,
        default=os.cpu_count() or 1,
        help="worker processes of the local pool or the local Dask cluster (default: CPU "
        "count; 1 runs inline with --engine local; ignored with --address)",
    )
    p.add_argument(
        "--engine",
        choices=ENGINES,
        default="local",
        help="local: a process pool on this machine (default); dask: Dask distributed, a "
        "local cluster or the scheduler at --address (docs/scale.md)",
    )
    p.add_argument(
        "--address",
        metavar="ADDR",
        default=None,
        help="with --engine dask: submit to this scheduler (tcp://host:8786) instead of "
        "starting a local cluster; results land in --out on this machine",
    )
    p.add_argument("--out", default="campaign", help="campaign directory (default: campaign)")
    p.add_argument("--record", action="store_true", help="record a rosbag2/MCAP bag per run")
    p.add_argument("--rows", type=int, default=None, help="rows to cover (default: the world's)")
    p.add_argument("--speed", type=float, default=None, help="in-row speed (m/s)")
    p.add_argument(
        "--retry-failed", action="store_true", help="redo finished runs that failed or raised"
    )
    p.add_argument(
        "--tree",
        metavar="FILE",
        help="main BT XML for every run (default: each algorithm's packaged tree)",
    )
    p.add_argument(
        "--fixed-layout",
        action="store_true",
        help="run every seed in the world file's own layout (default: each seed draws its "
        "own jitter, canopy and missing plants, layout seed = world seed + run seed)",
    )
    p.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    worlds: tuple[Path | None, ...] = (None,)
    if args.world:
        worlds = tuple(Path(f) for group in args.world for f in group)
    out = writable_dir(args.out)
    cfg = CampaignConfig(
        out_dir=out,
        algorithms=tuple(args.algorithms),
        scenarios=tuple(args.scenarios),
        runs=args.runs,
        seed_base=args.seed_base,
        world_files=worlds,
        jobs=args.jobs,
        engine=args.engine,
        address=args.address,
        record=args.record,
        rows=args.rows,
        speed_mps=args.speed,
        retry_failed=args.retry_failed,
        fixed_layout=args.fixed_layout,
        tree_file=None if args.tree is None else Path(args.tree),
        faults=tuple(args.faults),
    )
    sink: ProgressSink = RichProgress() if sys.stderr.isatty() else LineProgress(sys.stderr)
    start = time.perf_counter()  # wall time of the campaign, for the user only
    try:
        result = run_campaign(cfg, progress=sink)
    except KeyboardInterrupt:
        print(
            f"vinenav: campaign interrupted; finished runs are kept in {out}, "
            "run the same command again to resume",
            file=sys.stderr,
        )
        raise
    files = build_report(out)
    wall = time.perf_counter() - start
    print(
        f"{result.total} runs: {result.skipped} already finished, {result.done} run now, "
        f"{result.failed} failed; wall time {wall:.1f} s"
    )
    print(f"wrote {files.summary}, {files.runs}, {files.report} and {len(files.figures)} figures")
    return 0 if result.failed == 0 else 1
