"""``vinenav robot``: the simulator as a ROS 2 robot on DDS, to drive with ``vinenav drive``.

A thin layer over :class:`vinenav.bridge.robot.RobotSession`; with ``--out DIR`` it
writes the run as the robot saw it: ``metrics.json`` (the thesis metrics of the
ground truth and the announced mode), ``trajectory.csv`` and ``robot.json`` (its
command log). Exit codes: 0, 2 bad input.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from vinenav.cli.drive_cmd import add_dds_options, make_transport, on_signals

EXIT_OK = 0


def register(subparsers: Any) -> None:
    """Add ``vinenav robot``."""
    p = subparsers.add_parser(
        "robot",
        help="the simulator as a ROS 2 robot on DDS (for vinenav drive, docs/robot.md)",
        description="Simulate the Jackal in a world on wall time (x --time-scale): publish "
        "/scan, /odom, /imu/data, /gps/fix, /tf_static and /clock, obey /cmd_vel (stop "
        "when it is older than 0.25 s), until Ctrl-C, SIGTERM or --duration-s.",
    )
    p.add_argument("--world", metavar="FILE", help="world YAML file (default: the thesis world)")
    p.add_argument("--seed", type=int, default=0, help="simulator seed (default 0)")
    p.add_argument("--rows", type=int, help="rows the mission covers, for the metrics")
    p.add_argument(
        "--time-scale",
        type=float,
        default=1.0,
        metavar="K",
        help="sim seconds per wall second (default 1); other than 1, run drive --use-sim-time",
    )
    p.add_argument("--duration-s", type=float, help="stop after this much sim time, s")
    p.add_argument("--out", metavar="DIR", help="write metrics.json, trajectory.csv, robot.json")
    add_dds_options(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run the robot until stopped; write its record."""
    from vinenav.bridge.config import RobotSpec
    from vinenav.bridge.robot import RobotSession
    from vinenav.evaluation.atomic import atomic_write_json, atomic_write_text
    from vinenav.evaluation.metrics import compute_metrics
    from vinenav.evaluation.output import trajectory_csv
    from vinenav.io.config import parse_config

    spec = parse_config(
        RobotSpec,
        {
            "world_file": args.world,
            "seed": args.seed,
            "rows": args.rows,
            "time_scale": args.time_scale,
            "duration_s": args.duration_s,
        },
        source="vinenav robot",
    )
    out = Path(args.out) if args.out else None
    transport = make_transport(args, "vinenav_robot")
    session = RobotSession(spec, transport, log=lambda line: print(line, flush=True))
    on_signals(session.request_stop)
    result = session.run()
    metrics = compute_metrics(result.record, result.world)
    print(
        f"robot: stopped at t {result.t_s:.1f} s: collisions {metrics['collisions']}, "
        f"rows completed {metrics['rows_completed']}/{metrics['rows_target']}, "
        f"commands {result.commands.count}",
        flush=True,
    )
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        atomic_write_text(out / "trajectory.csv", trajectory_csv(result.record, result.world))
        atomic_write_json(out / "robot.json", result.extras)
        atomic_write_json(out / "metrics.json", metrics)
        print(f"  metrics: {out / 'metrics.json'}", flush=True)
    return EXIT_OK
