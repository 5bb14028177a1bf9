"""``vinenav run``: one thesis mission, with a live progress line and the run's files.

A thin layer over :func:`vinenav.evaluation.output.run_timed` and
:func:`~vinenav.evaluation.output.write_run`. Exit codes: 0 mission succeeded,
1 mission failed, 2 bad input (one line on stderr).
"""

from __future__ import annotations

import argparse
import sys
from contextlib import ExitStack
from pathlib import Path
from typing import Any

from vinenav.cli.live_cmd import add_live_arguments, live_config
from vinenav.io.config import parse_config
from vinenav.mission.runner import Progress
from vinenav.mission.spec import ALGORITHMS, SCENARIOS, MissionSpec

EXIT_OK = 0
EXIT_MISSION_FAILED = 1


def register(subparsers: Any) -> None:
    """Add ``vinenav run``."""
    p = subparsers.add_parser(
        "run",
        help="run one mission (thesis §4.2) and write metrics, trajectory and figure",
        description="Run one vineyard mission: the GNSS baseline (gnss), the position "
        "agnostic algorithm (lidar) or the hybrid (position agnostic, GNSS end of row while "
        "the fix is trustworthy), in one scenario (gnss_degraded: canopy-degraded GNSS), "
        "and write DIR/metrics.json, DIR/trajectory.csv and DIR/trajectory.png.",
    )
    p.add_argument("--algorithm", choices=ALGORITHMS, default="lidar", help="default: lidar")
    p.add_argument("--scenario", choices=SCENARIOS, default="standard", help="default: standard")
    p.add_argument("--world", metavar="FILE", help="world YAML file (default: the thesis world)")
    p.add_argument("--seed", type=int, default=0, help="simulator and scenario seed (default 0)")
    p.add_argument(
        "--layout-seed",
        type=int,
        metavar="N",
        help="draw the world's jitter, canopy and missing plants from N (its parameters "
        "unchanged; default: the world file's seed)",
    )
    p.add_argument(
        "--faults",
        metavar="LIST",
        default="",
        help="comma-separated faults injected in the simulator, or all: lidar_dropout, "
        "lidar_clutter, gnss_outage, gnss_multipath, wheel_slip, imu_bias, person, teleop "
        "(docs/faults.md; default: none)",
    )
    p.add_argument("--rows", type=int, help="rows to cover (default: every row of the world)")
    p.add_argument("--speed", type=float, metavar="M_S", help="desired speed, m/s (default 0.5)")
    p.add_argument("--tree", metavar="FILE", help="main BT XML (default: packaged main tree)")
    p.add_argument(
        "--waypoints",
        metavar="FILE",
        help="the plan (YAML of vinenav world waypoints) the stack reads: GNSS row ends, "
        "geofence, max row length (default: the world's own)",
    )
    p.add_argument(
        "--max-row-length-m",
        type=float,
        metavar="M",
        help="stop as lost_row when no end of row came this far from the row's entry "
        "(default: the plan's longest row + 1 m)",
    )
    p.add_argument(
        "--out",
        metavar="DIR",
        help="output directory (default: runs/<algorithm>-<scenario>-<seed>)",
    )
    p.add_argument(
        "--timeout-s",
        type=float,
        help="sim-time budget, s (default 600, or 10 s per metre of row when more)",
    )
    p.add_argument("--record", action="store_true", help="also write a rosbag2 (MCAP) to DIR/bag")
    p.add_argument(
        "--profile",
        action="store_true",
        help="time each executor task in CPU time; print the table, write DIR/profile.json",
    )
    add_live_arguments(p, what="mission")
    p.set_defaults(func=run)


def _spec(args: argparse.Namespace, out_dir: Path) -> MissionSpec:
    data: dict[str, Any] = {
        "algorithm": args.algorithm,
        "scenario": args.scenario,
        "faults": args.faults,
        "world_file": args.world,
        "seed": args.seed,
        "layout_seed": args.layout_seed,
        "rows": args.rows,
        "speed_mps": args.speed,
        "tree_file": args.tree,
        "timeout_s": args.timeout_s,
        "record_dir": str(out_dir / "bag") if args.record else None,
        "waypoints_file": args.waypoints,
    }
    if args.max_row_length_m is not None:
        data["config"] = {"max_row_length_m": args.max_row_length_m}
    return parse_config(MissionSpec, data, source="vinenav run")


class _ProgressLine:
    """One live line (row, mode, sim time) rewritten in place on a terminal."""

    def __init__(self, enabled: bool) -> None:
        self.enabled = enabled
        self.shown = False

    def __call__(self, p: Progress) -> None:
        if not self.enabled:
            return
        sys.stdout.write(
            f"\r  row {p.row}/{p.rows_target}  {p.mode:<6}  sim {p.t_s:7.1f} s  "
            f"row ends {p.row_ends}   "
        )
        sys.stdout.flush()
        self.shown = True

    def finish(self) -> None:
        if self.shown:
            sys.stdout.write("\n")


def run(args: argparse.Namespace) -> int:
    """Run the mission; print the outcome and where its files are."""
    from vinenav.evaluation.atomic import writable_dir
    from vinenav.evaluation.output import run_timed

    live = live_config(args, "vinenav run")
    spec = _spec(args, Path(args.out or "."))
    label = spec.label
    out_dir = Path(args.out) if args.out else Path("runs") / label
    spec = _spec(args, out_dir)
    if spec.record_dir is not None and Path(spec.record_dir).exists():
        from vinenav.core.errors import VinenavError

        raise VinenavError(f"{spec.record_dir} exists already; choose another --out")
    writable_dir(out_dir)
    with ExitStack() as stack:
        session = None if live is None else stack.enter_context(_serve(spec, live))
        line = _ProgressLine(sys.stdout.isatty())
        try:
            if session is None:
                result = run_timed(spec, progress=line, profile=args.profile)
            else:
                result = session.run(progress=line, profile=args.profile)
        finally:
            line.finish()
        code = _report(result, spec, out_dir, label)
        if session is not None:
            if args.hold:
                print(f"live: still serving {session.server.url} until Ctrl-C", flush=True)
            session.finish(hold=args.hold)
        return code


def _serve(spec: MissionSpec, live: Any) -> Any:
    """The live session of ``vinenav run --live``, announced on stdout."""
    from vinenav.live.session import LiveSession

    session = LiveSession(spec, live)
    pace = "max" if live.pace is None else f"{live.pace:g}x"
    print(
        f"live: serving {session.server.url} (pace {pace}): in Foxglove, Open connection "
        "> Foxglove WebSocket; layout: vinenav live layout",
        flush=True,
    )
    return session


def _report(result: Any, spec: MissionSpec, out_dir: Path, label: str) -> int:
    """Write the run's files and print its summary; the exit code of the mission."""
    from vinenav.evaluation.output import write_run

    metrics = write_run(result, out_dir)
    dev = metrics["center_deviation_m"]
    verdict = "succeeded" if metrics["success"] else f"FAILED ({metrics['failure_reason']})"
    print(
        f"{label}: mission {verdict}: rows {metrics['rows_completed']}/{metrics['rows_target']}, "
        f"collisions {metrics['collisions']}, time {metrics['mission_time_s']:.1f} s, "
        f"path {metrics['path_length_m']:.1f} m, centre deviation mean "
        f"{_fmt(dev['mean'])} m max {_fmt(dev['max'])} m, real-time factor "
        f"{_fmt(metrics['real_time_factor'], 0)}x"
    )
    if result.record.error:
        print(f"  error: {result.record.error}")
    if spec.faults:
        events = metrics["faults"]["events"]
        kinds = ", ".join(f"{k} {n}" for k, n in metrics["faults"]["happened"].items())
        print(f"  faults: {len(events)} happened ({kinds or 'none reached'})")
    print(f"  metrics: {out_dir / 'metrics.json'}")
    print(f"  figure:  {out_dir / 'trajectory.png'}")
    print(f"  trajectory: {out_dir / 'trajectory.csv'}")
    if spec.record_dir is not None:
        print(f"  recording: {spec.record_dir}")
    if result.task_times:
        from vinenav.evaluation.output import PROFILE_FILE
        from vinenav.evaluation.task_profile import profile_rows, profile_table

        print(f"  profile: {out_dir / PROFILE_FILE}")
        print(profile_table(profile_rows(result.task_times, result.record.mission_time_s)))
    return EXIT_OK if metrics["success"] else EXIT_MISSION_FAILED


def _fmt(value: float | None, digits: int = 3) -> str:
    return "n/a" if value is None else f"{value:.{digits}f}"
