"""``vinenav report``: regenerate a campaign's summary, report and figures, or a bag's metrics."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from vinenav.core.errors import VinenavError
from vinenav.evaluation.atomic import atomic_write_json, json_safe
from vinenav.evaluation.bag_reader import read_bag
from vinenav.evaluation.metrics import compute_metrics
from vinenav.evaluation.report import WORLDS_DIR, build_report, resolve_world
from vinenav.world import World, load_world


class ReportUsageError(VinenavError):
    """``vinenav report`` called with neither a directory nor a bag, or with both."""


def register(subparsers: Any) -> None:
    """Add ``vinenav report``."""
    p = subparsers.add_parser(
        "report",
        help="regenerate summary.json, report.md and figures; or metrics from a bag",
        description="vinenav report DIR: rebuild DIR/summary.json, DIR/report.md and "
        "DIR/figures from the run directories. vinenav report --from-bag BAG: recompute "
        "a recorded run's metrics from its bag alone (thesis §4.2.2 metrics node).",
    )
    p.add_argument("dir", nargs="?", default=None, help="campaign (or runs) directory")
    p.add_argument("--from-bag", default=None, metavar="BAG", help="rosbag2 directory of a run")
    p.add_argument(
        "--world",
        action="append",
        default=None,
        metavar="FILE",
        help="world YAML the runs used (default: the campaign's copy or the built-in)",
    )
    p.add_argument("--out", default=None, help="with --from-bag: also write the metrics JSON here")
    p.set_defaults(func=_run)


def _worlds(files: list[str] | None) -> list[World]:
    return [load_world(f) for f in files or []]


def _run(args: argparse.Namespace) -> int:
    worlds = _worlds(args.world)
    if (args.dir is None) == (args.from_bag is None):
        raise ReportUsageError("give a campaign directory or --from-bag BAG (not both)")
    if args.from_bag is not None:
        return _from_bag(Path(args.from_bag), worlds, args.out)
    files = build_report(Path(args.dir), worlds=worlds)
    print(f"wrote {files.summary}, {files.runs}, {files.report} and {len(files.figures)} figures")
    return 0


def _find_world(bag: Path, name: str, overrides: dict[str, World]) -> World | None:
    """``--world``, else a campaign's copy above the bag (DIR/worlds/), else a built-in."""
    if name in overrides:
        return overrides[name]
    for root in bag.resolve().parents:
        if (root / WORLDS_DIR / f"{name}.yaml").is_file():
            return resolve_world(root, name, {})
    return resolve_world(bag, name, {})


def _from_bag(bag: Path, worlds: list[World], out: str | None) -> int:
    record = read_bag(bag)
    overrides = {w.name: w for w in worlds}
    if len(worlds) == 1:
        overrides.setdefault(record.world, worlds[0])
    world = _find_world(bag, record.world, overrides)
    if world is None:
        raise ReportUsageError(
            f"the bag was recorded in world {record.world!r}: pass its file with --world"
        )
    metrics = compute_metrics(record, world.with_layout_seed(record.layout_seed))
    print(json.dumps(json_safe(metrics), indent=2))
    if out is not None:
        atomic_write_json(Path(out), metrics)
    return 0 if metrics.get("success") is True else 1
