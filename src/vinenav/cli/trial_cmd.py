"""``vinenav trial``: random vineyards until each algorithm drove K km; MDBI (issue 13)."""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path
from typing import Any

from vinenav.cli.options import add_faults_option, csv_list
from vinenav.evaluation.atomic import writable_dir
from vinenav.evaluation.engine import ENGINES
from vinenav.evaluation.trial import TrialSpec, read_manifest, run_trial, spec_from_manifest
from vinenav.evaluation.trial_progress import (
    LineTrialProgress,
    RichTrialProgress,
    TrialProgress,
)
from vinenav.evaluation.trial_report import build_trial_report
from vinenav.mission.spec import ALGORITHMS
from vinenav.world.generator_config import PROFILES


def register(subparsers: Any) -> None:
    """Add ``vinenav trial``."""
    p = subparsers.add_parser(
        "trial",
        help="field trial: random worlds until each algorithm drove --km; interventions, MDBI",
        description="Draw worlds with `vinenav world generate` and run missions until every "
        "algorithm has driven --km km; each failed run is one intervention. Re-running the "
        "same command (or --resume --out DIR) resumes a killed trial.",
    )
    p.add_argument("--profile", choices=PROFILES, default="typical", help="(default: typical)")
    p.add_argument("--km", type=float, default=5.0, help="km per algorithm (default: 5)")
    p.add_argument(
        "--algorithms",
        type=csv_list,
        default=ALGORITHMS,
        help=f"comma-separated, from {','.join(ALGORITHMS)} (default: all three)",
    )
    add_faults_option(p)
    p.add_argument("--seed", type=int, default=0, help="first world's seed (default: 0)")
    p.add_argument(
        "--jobs", type=int, default=os.cpu_count() or 1, help="worker processes (default: CPUs)"
    )
    p.add_argument("--out", default="trial", help="trial directory (default: trial)")
    p.add_argument(
        "--resume", action="store_true", help="resume DIR with the settings in its trial.json"
    )
    p.add_argument("--max-rows", type=int, default=None, help="clip every world's rows")
    p.add_argument(
        "--max-row-length", type=float, default=None, help="clip every world's row length (m)"
    )
    p.add_argument(
        "--engine",
        choices=ENGINES,
        default="local",
        help="local process pool (default) or dask (a local cluster, or --address's)",
    )
    p.add_argument(
        "--address", default=None, help="Dask scheduler, tcp://host:8786 (with --engine dask)"
    )
    p.set_defaults(func=_run)


def _spec(args: argparse.Namespace, out: Path) -> TrialSpec:
    if args.resume:
        return spec_from_manifest(
            out, read_manifest(out), jobs=args.jobs, engine=args.engine, address=args.address
        )
    return TrialSpec(
        out_dir=out,
        profile=args.profile,
        km=args.km,
        algorithms=tuple(args.algorithms),
        seed=args.seed,
        jobs=args.jobs,
        max_rows=args.max_rows,
        max_row_length_m=args.max_row_length,
        faults=tuple(args.faults),
        engine=args.engine,
        address=args.address,
    )


def _run(args: argparse.Namespace) -> int:
    out = writable_dir(args.out)
    spec = _spec(args, out)
    spec.validate()
    progress: TrialProgress
    if sys.stderr.isatty():
        progress = RichTrialProgress(spec.algorithms, spec.km)
    else:
        progress = LineTrialProgress(spec.algorithms, spec.km, sys.stderr)
    start = time.perf_counter()  # wall time of the trial, for the user only
    try:
        run_trial(spec, on_run=progress.run_done, on_start=progress.start)
    except KeyboardInterrupt:
        print(
            f"vinenav: trial interrupted; finished runs are kept in {out}, run the same"
            " command again (or --resume --out DIR) to resume",
            file=sys.stderr,
        )
        raise
    finally:
        progress.stop()
    files = build_trial_report(out)
    wall = time.perf_counter() - start
    for a in files.data["algorithms"]:
        m = a["mdbi_m"]
        est = "–" if m["estimate"] is None else f"{m['estimate']:.0f} m"
        high = "∞" if m["ci_high"] is None else f"{m['ci_high']:.0f}"
        print(
            f"{a['algorithm']}: {a['km_autonomous']:.3f} km in {a['runs']} runs,"
            f" {a['interventions']['total']} interventions, MDBI {est}"
            f" [{m['ci_low']:.0f}, {high}] m"
        )
    print(f"wall time {wall:.1f} s; wrote {files.summary}, {files.runs}, {files.report}")
    return 0
